#pragma once
// Synthetic SfM scenes with known ground truth, for tests and benchmarks:
// a box-shaped room of random 3D landmarks, a rig, a base trajectory, and the
// 3D-3D keypoint correspondences (in camera frames) that the rig would see.

#include <cstdint>
#include <random>
#include <vector>

#include "engine/vision/types.h"
#include "plugins/sfm/pipeline/bundle_adjustment.h"

namespace rir::sfm::testing {

// The paper's rig (§4.1): four cameras at yaw 0, 90, 180, 270 deg, tilted
// +5 (up), -10, -25, -40 deg, 1.4 m above the base origin, Xtion intrinsics.
Rig PaperRig();

// base_from_camera of a camera looking along base yaw `yaw_deg`, tilted down
// by `down_deg`, at `translation_m` (optical frame: z forward, y down).
Rigid3d CameraOnBase(double yaw_deg, double down_deg,
                     const Eigen::Vector3d& translation_m);

// The paper's scanning path: move `step_m` along x, turn two full circles in
// `frames_per_turn`-frame circles, repeat. Planar, at height 0.
std::vector<Rigid3d> RotateAndMovePath(int stops, int frames_per_turn,
                                       double step_m = 0.3);

struct SceneOptions {
  int landmarks = 4000;
  double room_half_size_m = 3.0, room_height_m = 2.8;
  double point_noise_m = 0.001;   // Gaussian, per axis, per observation
  int matches_per_pair = 12;      // common landmarks used per image pair
  double outlier_fraction = 0.0;  // matches replaced by random points
  uint32_t seed = 7;
};

// Landmarks on the walls, floor and ceiling of a box room centred at the
// origin.
std::vector<Eigen::Vector3d> RoomLandmarks(const SceneOptions& options,
                                           std::mt19937* rng);

// Correspondences between every pair of images (frame, camera) that see at
// least `matches_per_pair` common landmarks (in front, on the image, within
// the depth range), with noise and outliers as in `options`.
std::vector<PointMatch> SimulateMatches(
    const Rig& rig, const std::vector<Rigid3d>& world_from_base,
    const std::vector<Eigen::Vector3d>& landmarks, const SceneOptions& options,
    std::mt19937* rng);

// A random rotation of `angle_deg` about a random axis and a random
// translation of length `translation_m`.
Rigid3d RandomPerturbation(double angle_deg, double translation_m,
                           std::mt19937* rng);

}  // namespace rir::sfm::testing
