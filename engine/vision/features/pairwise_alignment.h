#pragma once
// Pairwise RGB-D alignment (paper §4.3): match the lifted SIFT keypoints of
// two images (ratio test + mutual check), estimate the rigid transform with
// 3-point RANSAC, refine it by least squares on the inliers, and report the
// inlier correspondences with a quality figure. Used by SfM for consecutive
// frames, loop pairs and segment links, and by test-time localisation.
//
//   RIR_ASSIGN_OR_RETURN(LiftedFeatures a, ExtractLiftedSift(cam, ca, da));
//   RIR_ASSIGN_OR_RETURN(LiftedFeatures b, ExtractLiftedSift(cam, cb, db));
//   RIR_ASSIGN_OR_RETURN(PairwiseAlignment p, AlignPair(a, b, {}));
//   if (p.success) { x_a = p.a_from_b * x_b; }

#include <string>
#include <utility>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/geometry/ransac.h"
#include "engine/vision/features/sift.h"
#include "engine/vision/types.h"

namespace rir {

struct PairwiseOptions {
  MatchOptions match;  // descriptor matching (ratio test, mutual check)
  // RANSAC over 3-point samples; max_error is the inlier distance in metres.
  // 3 cm covers Kinect-class depth noise up to ~3 m and the colour/depth
  // misregistration of unregistered sensors (7-Scenes).
  RansacOptions ransac = DefaultRansac();
  // Acceptance: at least this many inliers (>= 3) ...
  int min_inliers = 20;
  // ... forming at least this fraction of the descriptor matches (0..1) ...
  double min_inlier_ratio = 0.1;
  // ... with an inlier RMSE after refinement below this (metres, > 0).
  double max_rmse_m = 0.02;
  // Inliers must span at least this extent (metres) along their second
  // principal axis: matches on a line or a tiny patch fix no rotation.
  double min_spread_m = 0.05;

  // Refine the RANSAC model by iteratively reweighted least squares with
  // depth-noise weights (false: keep RANSAC's least squares on inliers).
  bool refine = true;
  // Then (with refine) Gauss-Newton on the Mahalanobis distance with each
  // point's anisotropic covariance: depth noise along its viewing ray, an
  // angular error of lateral_sigma_rad across it (1 px at 585 px focal:
  // keypoint localisation and colour/depth registration).
  bool anisotropic_refine = true;
  double lateral_sigma_rad = 1.0 / 585.0;

  static RansacOptions DefaultRansac() {
    RansacOptions r;
    r.max_error = 0.03;
    r.min_inlier_ratio = 0.05;
    r.max_num_trials = 2000;
    return r;
  }
  // OK, or "Invalid PairwiseOptions. min_inliers = 2. Violated ...".
  Status Check() const;
};

// The result of aligning image b to image a.
struct PairwiseAlignment {
  bool success = false;
  // Why the pair was rejected ("12 inliers < min_inliers 20"), "" on success.
  std::string failure;
  // a_from_b: x_a = a_from_b * x_b, camera frames of the two images.
  Rigid3d a_from_b;
  // Inlier correspondences as (index into a's features, index into b's):
  // the matches within ransac.max_error of the refined transform.
  std::vector<std::pair<int, int>> inliers;
  int num_features_a = 0, num_features_b = 0;
  int num_matches = 0;  // descriptor matches after ratio and mutual checks
  int num_trials = 0;   // RANSAC sampling trials
  int num_inliers() const { return static_cast<int>(inliers.size()); }
  double rmse_m = 0;  // inlier RMS distance after refinement
};

// Aligns b to a. Errors only for invalid options or malformed features
// (descriptor rows != points); a pair that does not align is a result with
// success = false and the reason, never an error: unmatched pairs are normal
// in SfM. The result is deterministic for given inputs and options.
StatusOr<PairwiseAlignment> AlignPair(const LiftedFeatures& a,
                                      const LiftedFeatures& b,
                                      const PairwiseOptions& options = {});

// The geometric part alone, on given correspondences points_a[i] <->
// points_b[i] (for callers with their own matching, and for tests).
// `index_pairs[i]` is reported for inlier i; empty = (i, i).
PairwiseAlignment AlignCorrespondences(
    const std::vector<Eigen::Vector3d>& points_a,
    const std::vector<Eigen::Vector3d>& points_b,
    const PairwiseOptions& options,
    const std::vector<std::pair<int, int>>& index_pairs = {});

}  // namespace rir
