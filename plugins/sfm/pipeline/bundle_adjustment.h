#pragma once
// Bundle adjustment of a (panoramic) RGB-D sequence over 3D keypoint
// correspondences, paper §4.3. Ceres stays in the .cc file.
//
// Variables
//  - planar (the robot): per frame the base pose (x, y, yaw); the base height
//    is not a variable at all — world_from_base.translation.z() equals
//    `base_height_m` exactly and roll = pitch = 0 — plus each camera's
//    extrinsics base_from_camera (6 DoF: angle-axis + translation).
//  - free (`planar = false`): per frame a 6-DoF world_from_base; the
//    reference camera's extrinsics are held constant (hand-held: the only
//    camera, normally identity) and the other cameras' are adjusted when
//    `optimize_extrinsics` (a rig without the height constraint).
// Intrinsics are constants (the correspondences are already lifted to 3D).
//
// Residual (point-to-point, expressed in camera a's frame): for a
// correspondence between point p_a seen by camera ca at frame fa and p_b
// seen by camera cb at fb, with world_from_a = world_from_base[fa] *
// base_from_camera[ca],
//   r = weight * whitening * world_from_a.rotation^T *
//       (world_from_a * p_a - world_from_base[fb] * base_from_camera[cb] * p_b)
// in metres, under a robust loss (whitening = identity: plain distance). Why
// not reprojection + depth: the inputs are keypoints lifted by depth,
// pairwise-verified; point-to-point needs no per-track 3D point variables (no
// track building, a problem of only 3·frames + 6·cameras variables), and with
// depth-dependent weights it is the same error model as reprojection + depth to
// first order.
//
// Gauge
//  - frame 0 (or the frames in `fixed_frames`) is held constant;
//  - planar with extrinsics free: visual data cannot tell where the whole rig
//    sits on the base (x, y, z and yaw of the rig as one body, because the
//    base only moves in the plane and turns about z). The reference camera's
//    position and heading (yaw of its optical axis in the base frame) are
//    therefore held at their initial values by a stiff residual; its tilt and
//    every other camera's 6 DoF stay free. A weak prior pulls each camera
//    towards its initial extrinsics, so a camera without cross-camera
//    correspondences keeps the nominal calibration instead of drifting.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir::sfm {

// One 3D-3D correspondence between two observations, points in the optical
// frames of their cameras (metres).
struct PointMatch {
  int frame_a = 0, camera_a = 0;
  int frame_b = 0, camera_b = 0;
  Eigen::Vector3d point_a_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_b_m = Eigen::Vector3d::Zero();
  double weight = 1.0;  // multiplies the residual; e.g. 1 / sigma (1/m * m)
  // Multiplies the residual expressed in camera a's optical frame (after
  // `weight`): the square root of the information of the point difference.
  // Identity = isotropic; MatchWhitening() gives the sensor's anisotropic
  // model (depth noise along the ray, pixel noise across it).
  Eigen::Matrix3d whitening = Eigen::Matrix3d::Identity();
};

// Standard deviation of a structured-light depth measurement at depth z
// (Kinect / Xtion axial noise model of Nguyen et al. 2012), metres.
double DepthSigmaM(double depth_m);
// Weight for a match: 1 / sqrt(sigma_a^2 + sigma_b^2) * `reference_sigma_m`,
// so that a pair of points at about 1 m has weight ~1 and residuals keep
// metre-like units for the robust loss scale.
double MatchWeight(double depth_a_m, double depth_b_m,
                   double reference_sigma_m = 0.0025);

// Covariance of a keypoint lifted by depth, in its camera's optical frame:
// DepthSigmaM(z) along the viewing ray and `pixel_sigma_px` of image noise
// (keypoint localisation, colour/depth misregistration) across it.
Eigen::Matrix3d LiftedPointCovariance(const Eigen::Vector3d& point_m,
                                      double focal_px, double pixel_sigma_px);
// Whitening of the difference p_a - a_from_b_rotation * p_b, in camera a's
// frame: `reference_sigma_m` * L^T with L L^T = (S_a + R S_b R^T)^-1, so
// that |r|^2 = reference_sigma^2 * Mahalanobis^2 and residuals keep
// metre-like units for the robust loss scale. Weighting each axis by its own
// noise matters most for far points, whose depth is 5-10 times noisier
// than their image position.
Eigen::Matrix3d MatchWhitening(const Eigen::Matrix3d& covariance_a,
                               const Eigen::Matrix3d& covariance_b,
                               const Eigen::Matrix3d& a_from_b_rotation,
                               double reference_sigma_m = 0.0025);

struct BundleOptions {
  // Planar base (x, y, yaw at a fixed height); false: 6-DoF base poses.
  bool planar = true;
  // Planar only: the fixed base height (world z of the base origin).
  double base_height_m = 0.0;
  // Adjust base_from_camera (the paper: always better). Planar: every
  // camera but the reference camera's position and heading; free: every
  // camera but the reference camera.
  bool optimize_extrinsics = true;
  // Camera whose extrinsics (planar: position and heading) fix the gauge.
  int reference_camera = 0;
  // Weak prior of every camera's extrinsics towards their initial values.
  // It must stay weak: a camera's height and yaw on the base are seen only
  // through cross-camera matches, and a 0.1 m / 5 deg prior was measured to
  // bias them by ~4 mm / 0.08 deg on the synthetic rig scene.
  double extrinsic_prior_sigma_m = 1.0;
  double extrinsic_prior_sigma_deg = 30.0;
  // Robust loss on point-to-point residuals: "huber", "cauchy" or "none".
  std::string loss = "huber";
  double loss_scale_m = 0.02;  // where the loss stops being quadratic
  int max_iterations = 100;
  int num_threads = 2;
  // Frames held constant besides frame 0 (gauge); empty = only frame 0.
  std::vector<int> fixed_frames;
  bool fix_first_frame = true;

  // OK, or "Invalid BundleOptions: loss_scale_m = -1 violates > 0".
  Status Check() const;
};

// The variables, initial values in, adjusted values out.
struct BundleState {
  std::vector<Rigid3d> world_from_base;   // per frame
  std::vector<Rigid3d> base_from_camera;  // per camera
};

struct BundleSummary {
  double initial_cost = 0, final_cost = 0;  // Ceres cost (0.5 * sum r^2)
  int iterations = 0;
  std::string termination;  // "CONVERGENCE", "NO_CONVERGENCE", ...
  double time_s = 0;
  int num_frames = 0, num_variable_frames = 0, num_matches = 0;
  // RMS of the unweighted point-to-point distance after adjustment (m), over
  // all matches and over those within 3 * loss_scale_m (inliers).
  double final_rmse_m = 0, inlier_rmse_m = 0;
  int num_inliers = 0;
  std::string brief;  // Ceres' one-line report
};

// Adjusts `state` in place. In planar mode every world_from_base is first
// projected onto the plane (x, y, yaw of the given pose, z = base_height_m)
// — also those of frames no match touches. Frames without matches keep their
// (projected) pose. Errors: options invalid; a match naming a frame or
// camera out of range, or one observation twice, or a non-finite point.
StatusOr<BundleSummary> BundleAdjust(const BundleOptions& options,
                                     const std::vector<PointMatch>& matches,
                                     BundleState* state);

// The per-match distance |world_a - world_b| in metres under `state`.
std::vector<double> MatchDistancesM(const std::vector<PointMatch>& matches,
                                    const BundleState& state);

// A pose as the 6-DoF parameter block of the adjustments (angle-axis
// radians, then translation metres), and back.
std::array<double, 6> ToAngleAxis(const Rigid3d& pose);
Rigid3d FromAngleAxis(const double* angle_axis_translation);

// Yaw (about world z) of a pose's rotation, radians: the heading of its
// x axis projected on the floor.
double YawOf(const Eigen::Quaterniond& rotation);

}  // namespace rir::sfm
