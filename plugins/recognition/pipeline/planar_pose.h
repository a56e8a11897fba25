#pragma once
// Pose estimation for the rig's base from 3D correspondences, under the
// motion the rig allows (BaseMotion).
//
// Planar (paper §5.1: the robot's base moves on the floor, as in training):
// world_from_base with translation
// (x, y, height_m) and a rotation about z only, from correspondences
// base-frame point b_i <-> world point w_i.
//
// Minimal sample: 2 correspondences (x, y, yaw from their ground-plane
// projections). Least squares on many: the 2D Procrustes solution on the
// xy-coordinates (closed form), z fixed. Residual: squared 3D distance
// ||w_i - world_from_base * b_i||^2 (m^2), so a correspondence whose
// heights disagree is an outlier too.

#include <vector>

#include "engine/vision/geometry/ransac.h"
#include "engine/vision/types.h"

namespace rir::recognition {

// Least-squares planar fit of w_i ~ world_from_base * b_i over xy; false
// when fewer than 2 points or all xy coincide. `height_m` is the base's z.
bool FitPlanarPose(const std::vector<Eigen::Vector3d>& base_points,
                   const std::vector<Eigen::Vector3d>& world_points,
                   double height_m, Rigid3d* world_from_base);

// Estimator concept of ransac.h (Model: world_from_base).
class PlanarPoseEstimator {
 public:
  using X_t = Eigen::Vector3d;  // point in the base frame
  using Y_t = Eigen::Vector3d;  // its match in the world
  using M_t = Rigid3d;
  static constexpr int kMinNumSamples = 2;
  explicit PlanarPoseEstimator(double height_m = 0.0) : height_m_(height_m) {}
  void Estimate(const std::vector<X_t>& x, const std::vector<Y_t>& y,
                std::vector<M_t>* models) const;
  void Residuals(const std::vector<X_t>& x, const std::vector<Y_t>& y,
                 const M_t& model, std::vector<double>* residuals) const;

 private:
  double height_m_ = 0.0;
};

// How the rig's base moves between frames: on the floor (x, y and yaw at
// the place's base height: the paper's robot) or freely in 6 DoF (a
// hand-held or arm-mounted camera, as in the real datasets; the 3-point
// estimator of rigid3_estimator.h).
enum class BaseMotion { kPlanar, kRigid };

struct BasePoseRansacResult {
  bool success = false;
  Rigid3d world_from_base;
  std::vector<char> inlier_mask;  // per correspondence
  int num_inliers = 0;
  int num_trials = 0;
  double rmse_m = 0;  // inlier RMS 3D distance after refinement
};

// RANSAC over 2-point samples, then least squares on the inliers, repeated
// while the inlier set grows (at most 5 rounds).
BasePoseRansacResult EstimatePlanarPoseRansac(
    const std::vector<Eigen::Vector3d>& base_points,
    const std::vector<Eigen::Vector3d>& world_points, double height_m,
    const RansacOptions& options);

// The RANSAC fit under `motion`: EstimatePlanarPoseRansac at height_m, or
// EstimateRigid3dRansac (height_m unused). Same result either way.
BasePoseRansacResult EstimateBasePoseRansac(
    BaseMotion motion, const std::vector<Eigen::Vector3d>& base_points,
    const std::vector<Eigen::Vector3d>& world_points, double height_m,
    const RansacOptions& options);

// The part of `pose` that `motion` allows: PlanarPart at height_m, or the
// pose itself.
Rigid3d AllowedPart(BaseMotion motion, const Rigid3d& pose, double height_m);

// The planar part of a pose: yaw about z of its rotation (the rotation's
// x axis projected on the ground plane).
double YawOf(const Rigid3d& pose);

// The planar pose at (x, y, height_m) with yaw `yaw_rad` about z.
Rigid3d PlanarPose(double x_m, double y_m, double yaw_rad, double height_m);
// `pose` projected on the plane: its x, y and yaw at height_m.
Rigid3d PlanarPart(const Rigid3d& pose, double height_m);

}  // namespace rir::recognition
