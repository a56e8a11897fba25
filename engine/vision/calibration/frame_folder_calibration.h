#pragma once
// Sensor calibration of a frame folder (7-Scenes / 3DMatch / SUN3D layout)
// beyond the one 3x3 `camera-intrinsics.txt`: a depth camera that is not
// registered to the colour camera, the colour lens' distortion, and which
// camera the `frame-NNNNNN.pose.txt` files describe.
//
// It comes from an optional `rgbd-calibration.yaml` in the folder (or its
// parent, like camera-intrinsics.txt), every key optional:
//
//   color_intrinsics: [fx, fy, cx, cy]   # default: camera-intrinsics.txt
//   color_distortion: [k1, k2, p1, p2, k3]  # OpenCV order; default none
//   depth_intrinsics: [fx, fy, cx, cy]   # present: depth is its own camera
//   depth_distortion: [k1, k2, p1, p2, k3]  # of that camera; default none
//   color_from_depth_m: [x, y, z]        # depth -> colour translation
//   poses: color                         # or depth: whose poses the files hold
//
// Without the file, a folder whose camera-intrinsics.txt is exactly the
// 7-Scenes one (585/585/320/240 at 640x480) gets KinectV1RawCalibration();
// any other folder is taken as registered, undistorted colour + depth.
//
// The reader serves every such folder as the undistorted (pinhole) colour
// camera: colour remapped through `color_distortion`, depth registered to
// it (separate depth camera) or remapped with it (registered depth), poses
// moved to it.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

struct FrameFolderCalibration {
  Eigen::Matrix3d color_k = Eigen::Matrix3d::Identity();
  // OpenCV distortion of the colour lens (k1, k2, p1, p2, k3); empty = none.
  std::vector<double> color_distortion;
  // Set when depth comes from its own camera (not registered to colour).
  std::optional<Eigen::Matrix3d> depth_k;
  // OpenCV distortion of the depth camera's lens; empty = none.
  std::vector<double> depth_distortion;
  Rigid3d color_from_depth;            // x_color = color_from_depth * x_depth
  bool poses_of_depth_camera = false;  // else the colour camera's

  bool has_distortion() const;
};

// The raw Kinect v1 model used for 7-Scenes: depth camera `depth_k` (the
// file's 585 px), colour camera fx = fy = 525, centred, 2.5 cm along the
// depth camera's +x, poses of the depth camera, and the same radial
// distortion k1 = kKinectV1LensK1 on both lenses (reader_frame_folder.cc
// and plugins/sfm/MEASUREMENTS.md say how each figure was measured: the edge
// chamfer of depth to colour wants the two lenses alike, the plumb line of
// straight edges wants little distortion, the 7-Scenes goal needs -0.1).
inline constexpr double kKinectV1LensK1 = -0.1;
FrameFolderCalibration KinectV1RawCalibration(const Eigen::Matrix3d& depth_k);

// Reads `path` (rgbd-calibration.yaml); keys the file lacks keep their value
// in `defaults` (color_k: camera-intrinsics.txt). Errors name the file, the
// line and the key.
StatusOr<FrameFolderCalibration> ReadFrameFolderCalibration(
    const std::string& path, const FrameFolderCalibration& defaults);

}  // namespace rir
