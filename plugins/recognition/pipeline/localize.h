#pragma once
// Test-time localisation (paper §5.1): refine a predicted base pose of a
// rig frame against the place's keyframes.
//
// Per camera of the rig, from the predicted pose:
//  1. the keyframe images overlapping the view (KeyframeIndex), the
//     `max_keyframes` most overlapping;
//  2. the areas of the test image that agree with them: pixels whose 3D
//     point (predicted pose) a keyframe sees on a labelled pixel
//     (unmovable_only: on unmovable structure) within `agree_depth_m` in
//     depth (LookUpSourcePixels, label_lookup.h); connected areas smaller than
//     `min_area_px` (at 640x480, scaled with the image area) are dropped. A new
//     or moved object in front of the structure is not part of them;
//  3. the test image's lifted SIFT keypoints inside those areas, matched
//     with the keyframe's keypoints of the same kind by guided matching
//     (guided_match.h): only pairs whose two world points (predicted pose)
//     lie within `search_radius_m` are compared, and the ratio test and
//     mutual check run among them (spatial continuity bounds the
//     prediction's error).
// Then one RANSAC over the correspondences of all cameras, refined on the
// inliers: planar (planar_pose.h: x, y, yaw at the place's base height, as
// training; the paper's robot) or, with `motion` kRigid, 6 DoF (a
// hand-held or arm-mounted camera). The result is flagged, and the prediction
// kept, when it has fewer than `min_inliers` inliers, an inlier RMS above
// `max_rmse_m`, a correction larger than `max_correction_m` /
// `max_correction_deg`, or when less than `min_agreement` of the view above the
// floor lies where the keyframes saw a surface (a few look-alike objects of
// another room can give a consistent RANSAC fit; the walls and furniture around
// them then disagree; the floor agrees in any room under planar motion, so
// planar motion leaves it out).
// A pass that corrects the pose by much is repeated from the corrected
// pose (`passes`), matching within `refine_radius_m`.

#include <string>
#include <vector>

#include "engine/vision/features/sift.h"
#include "engine/vision/geometry/ransac.h"
#include "plugins/recognition/pipeline/planar_pose.h"
#include "plugins/recognition/pipeline/test_place.h"

namespace rir::recognition {

struct LocalizeOptions {
  BaseMotion motion = BaseMotion::kPlanar;
  int max_keyframes = 3;  // keyframe images matched per test camera
  // References: keypoints on unmovable structure only (the paper), or on
  // every labelled pixel. Off by default: on the demo place the unmovable
  // structure (floor, walls) in view is mostly plain, and the paper's
  // restriction left about 20 candidate keypoints per rig frame and no
  // trusted pose; objects that stayed carry most of the texture, and the
  // depth agreement and RANSAC reject the ones that moved.
  bool unmovable_only = false;
  double agree_depth_m = 0.1;  // the paper's depth agreement
  int min_area_px = 50;        // the paper's area, at 640x480
  // The agreeing areas and the view agreement are found on every
  // sample_step-th pixel in each direction (1 / step^2 of the lookups): an
  // area of 50 px is still 12 samples, and a share of the view does not
  // need every pixel. A keypoint is in an area when its sample is.
  int sample_step = 2;
  double search_radius_m = 0.3;
  // The radius of the passes after the first: they start from a refined
  // pose, whose error is the fit's residual (max_rmse_m), not the motion
  // since the last frame. Fewer pairs are compared, and a look-alike
  // within the first radius no longer makes a keypoint ambiguous.
  double refine_radius_m = 0.1;
  MatchOptions match;
  RansacOptions ransac = DefaultRansac();
  int min_inliers = 20;
  double max_rmse_m = 0.02;
  double max_correction_m = 0.5;
  double max_correction_deg = 20.0;
  // The refined pose must explain the view: at least this share of the
  // valid depth pixels (planar motion: those more than floor_margin_m
  // above the floor) must lie
  // where the keyframes saw a surface (within agree_depth_m).
  double min_agreement = 0.5;
  double floor_margin_m = 0.1;
  // Up to `passes` passes: while a pass corrects the pose by more than
  // repeat_above_m or repeat_above_deg, the areas and guided matches are
  // found again from the corrected pose (a 5 cm / 3 deg prediction error
  // shifts them by more than the depth noise).
  int passes = 3;
  double repeat_above_m = 0.005;
  double repeat_above_deg = 0.2;
  static RansacOptions DefaultRansac() {
    RansacOptions r;
    r.max_error = 0.03;  // as pairwise alignment: Kinect-class depth noise
    r.min_inlier_ratio = 0.05;
    r.max_num_trials = 2000;
    return r;
  }
};

struct LocalizeResult {
  bool flagged = true;      // the pose is not to be trusted
  std::string failure;      // why flagged ("12 inliers < 20"), else ""
  Rigid3d world_from_base;  // refined (flagged: the prediction)
  int keypoints = 0;        // test keypoints inside agreeing areas
  int matches = 0;          // guided matches over all cameras
  int inliers = 0;
  double rmse_m = 0;
  // Inliers / matches: how much of the evidence agrees with the pose.
  double confidence = 0;
  double correction_m = 0, correction_deg = 0;  // refined vs predicted
  double agreement = 0;  // share of the view that agrees (min_agreement)
  std::vector<int> inliers_per_camera;
  bool relocalized = false;  // found without the prediction (relocalize.h)
};

// Lifted SIFT of every camera image of a frame, the cameras in parallel
// (the test images' features, shared by localisation and object
// recognition; `sift` should be the place's, TestPlace::sift).
StatusOr<std::vector<LiftedFeatures>> ExtractFrameFeatures(
    const Rig& rig, const std::vector<RgbdImage>& images,
    const SiftOptions& sift);

// Localises the frame whose images are `images` (rig order, the place's
// rig) with features `features` from `predicted`. Errors only for inputs
// that do not fit the rig.
StatusOr<LocalizeResult> LocalizeFrame(
    const TestPlace& place, const std::vector<RgbdImage>& images,
    const std::vector<LiftedFeatures>& features, const Rigid3d& predicted,
    const LocalizeOptions& options);

}  // namespace rir::recognition
