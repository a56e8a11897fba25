#pragma once
// Dense geometric verification of a pairwise alignment with the two depth
// maps. RANSAC only sees the matched keypoints: a false pair between two
// places that look alike (twin cabinets, a repeated texture) is consistent
// inside itself and can have many inliers. The rest of the two images is not:
// warped with the false transform, image b's surfaces land in front of what
// image a observed (free-space violations: a would have seen them) or
// nowhere near it. So each image keeps a coarse depth map (cells of about
// 1/40 of its width: a few kilobytes, the keypoint stage makes it while the
// image is in memory), and a pair is accepted only if, in both directions,
// the warped cells that land on observed cells mostly agree in depth and
// few violate free space.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

// Per cell of `cell_px` x `cell_px` pixels: (min, median, max) of the valid
// depths in metres, all 0 when fewer than half the cell's pixels are valid.
struct CoarseDepth {
  cv::Mat min_med_max;  // CV_32FC3, rows x cols cells
  int cell_px = 0;
  bool empty() const { return min_med_max.empty(); }
};

// Cells of round(width / target_cols) pixels (at least 1). `depth_m` is
// CV_32FC1 metres, 0 = invalid; an empty depth gives an empty result.
CoarseDepth MakeCoarseDepth(const cv::Mat& depth_m, int target_cols = 40);

struct DepthCheckOptions {
  bool enabled = true;
  // A warped cell agrees when its depth is within [min - tol, max + tol] of
  // the observed cell, tol = abs_tolerance_m + rel_tolerance * depth; it
  // violates free space when it is nearer than min - tol.
  double abs_tolerance_m = 0.03;
  double rel_tolerance = 0.03;
  // Accept when, in each direction with at least min_overlap_cells cells
  // landing on observed cells, agree / overlap >= min_agree_fraction and
  // violations / overlap <= max_violation_fraction. With fewer overlapping
  // cells the direction is not judged (tiny overlaps are decided by RANSAC).
  int min_overlap_cells = 30;
  double min_agree_fraction = 0.5;
  double max_violation_fraction = 0.1;

  Status Check() const;
};

// The counts of one direction: cells of the source image warped into the
// target image.
struct DepthCheckCounts {
  int overlap = 0;    // landed on a valid observed cell
  int agree = 0;      // within tolerance of the observed depths
  int violation = 0;  // in front of the observed surface (free space)
  double agree_fraction() const {
    return overlap ? static_cast<double>(agree) / overlap : 0;
  }
  double violation_fraction() const {
    return overlap ? static_cast<double>(violation) / overlap : 0;
  }
};

struct DepthCheckResult {
  DepthCheckCounts b_in_a, a_in_b;
  bool passed = true;
  std::string failure;  // "" when passed, else which direction and figures
};

// Warps b's cells into a with a_from_b and a's into b with its inverse.
// Empty coarse maps (no depth) pass: nothing contradicts the alignment.
DepthCheckResult CheckDepthConsistency(const Camera& camera_a,
                                       const CoarseDepth& a,
                                       const Camera& camera_b,
                                       const CoarseDepth& b,
                                       const Rigid3d& a_from_b,
                                       const DepthCheckOptions& options);

// Rig consistency: a pair (frame a camera i, frame b camera j) implies where
// the whole rig of frame b stands relative to frame a,
//   base_a_from_base_b = base_from_cam_i * a_from_b * base_from_cam_j^-1,
// so it also predicts how every OTHER camera image of frame b lies against
// every other camera image of frame a. A false alignment that slides along
// a periodic surface (a floor tile, a printed texture whose period equals
// the rig's step) agrees with the two images it was found on, but the
// other cameras see walls and furniture: one of them looks along the slide
// and sees its surfaces displaced by the slide. The check warps the coarse
// depth maps (depth_check.h) of every other camera pair (k, l) with the
// implied transform and judges the pooled cell counts of the pairs that
// overlap.

struct RigCheckOptions {
  bool enabled = true;
  // Cell tolerances and the per-direction minimum overlap of a camera pair
  // to count it; the same meaning as in DepthCheckOptions.
  double abs_tolerance_m = 0.03;
  double rel_tolerance = 0.03;
  int min_overlap_cells = 30;
  // Reject when the pooled counts of the other camera pairs have
  // agree / overlap below min_agree_fraction or violations / overlap above
  // max_violation_fraction, with at least min_pooled_cells cells pooled
  // (with fewer, nothing contradicts the pair). The free-space bound is
  // looser than the two-image check's: the other cameras are placed with
  // the nominal rig, whose 1-4 deg mounting errors put up to 19 % of a true
  // pair's cells in front of the observed surface (on the demo; its
  // one-period slides: 33-41 %, agreement 19-34 % against >= 62 % true).
  double min_agree_fraction = 0.5;
  double max_violation_fraction = 0.25;
  int min_pooled_cells = 60;

  Status Check() const;
};

struct RigCheckResult {
  int camera_pairs = 0;     // other camera pairs with enough overlap
  DepthCheckCounts pooled;  // both directions of those pairs, summed
  // The judged camera pair with the lowest agreement (-1 when none).
  int worst_camera_a = -1, worst_camera_b = -1;
  double worst_agree_fraction = 1;
  bool passed = true;
  std::string failure;  // "" when passed
};

// `coarse_a` / `coarse_b`: the coarse depth of every camera of frames a and
// b (one per rig camera; an empty map is skipped). `a_from_b` maps camera
// `camera_b` of frame b into camera `camera_a` of frame a.
RigCheckResult CheckRigConsistency(const Rig& rig,
                                   const std::vector<CoarseDepth>& coarse_a,
                                   const std::vector<CoarseDepth>& coarse_b,
                                   int camera_a, int camera_b,
                                   const Rigid3d& a_from_b,
                                   const RigCheckOptions& options);

}  // namespace rir
