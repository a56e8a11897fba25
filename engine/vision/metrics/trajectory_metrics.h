#pragma once
// Trajectory error metrics with the definitions of the TUM RGB-D benchmark
// tools (Sturm et al. 2012, evaluate_ate.py and evaluate_rpe.py), so that
// our figures can be compared with published ones.
//
// ATE (absolute trajectory error): associate estimated and ground-truth
// poses by timestamp, align the estimated positions to the ground-truth
// positions with the least-squares rigid transform (Horn / Umeyama without
// scale, SE(3)), then the error of pair i is ||gt_i - aligned(est_i)|| and
// ATE = sqrt(mean(error_i^2)). Only positions enter ATE.
//
// RPE (relative pose error) over a fixed delta of `delta_frames` frames of
// the estimate: for estimated frames i and j = i + delta, with ground-truth
// poses at the closest timestamps (within max_time_difference_s, else the
// pair is skipped), the error is, exactly as evaluate_rpe.py computes it
// (ominus(ominus(est_j, est_i), ominus(gt_j, gt_i)), ominus(a, b) = a^-1 b):
//   E = (est_i^-1 est_j) (gt_i^-1 gt_j)^-1
// translation error = ||t(E)||, rotation error = angle(R(E)); RPE reports
// the RMSE (and mean, median) of each. No alignment is needed. One
// difference from the script: it derives the timestamp tolerance from the
// ground-truth rate (2 x median interval); here it is an explicit option.

#include <cstddef>
#include <utility>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

// evaluate_ate.py's associate(): every pair (a, b) with
// |t_a - (t_b + offset_s)| < max_difference_s is a candidate; candidates are
// taken greedily, closest first, each entry used at most once. Returns
// (index into first, index into second) sorted by the first index.
std::vector<std::pair<size_t, size_t>> AssociateByTimestamp(
    const Trajectory& first, const Trajectory& second, double max_difference_s,
    double offset_s = 0.0);

struct AteOptions {
  // Largest timestamp difference of an associated pair (> 0 s); TUM's
  // default is 0.02 s.
  double max_time_difference_s = 0.02;
  // Added to the estimate's timestamps before association (s).
  double time_offset_s = 0.0;

  Status Check() const;
};

struct AteResult {
  size_t num_pairs = 0;  // associated pose pairs
  double rmse_m = 0, mean_m = 0, median_m = 0, std_m = 0, min_m = 0,
         max_m = 0;                   // statistics of the errors
  Rigid3d groundtruth_from_estimate;  // the alignment applied
  std::vector<double> errors_m;       // per pair, in association order
};

// Errors: invalid options, fewer than 3 associated pairs (the alignment is
// undetermined), or associated positions all on one line.
StatusOr<AteResult> ComputeAte(const Trajectory& groundtruth,
                               const Trajectory& estimate,
                               const AteOptions& options = {});

struct RpeOptions {
  // Frame distance of each compared pair in the estimate (>= 1).
  int delta_frames = 1;
  // Largest difference between an estimated timestamp and the closest
  // ground-truth timestamp (> 0 s).
  double max_time_difference_s = 0.02;

  Status Check() const;
};

struct RpeResult {
  size_t num_pairs = 0;
  double translation_rmse_m = 0, translation_mean_m = 0,
         translation_median_m = 0;
  double rotation_rmse_deg = 0, rotation_mean_deg = 0, rotation_median_deg = 0;
};

// Errors: invalid options, or no pair of frames delta_frames apart with
// ground truth at both ends.
StatusOr<RpeResult> ComputeRpe(const Trajectory& groundtruth,
                               const Trajectory& estimate,
                               const RpeOptions& options = {});

}  // namespace rir
