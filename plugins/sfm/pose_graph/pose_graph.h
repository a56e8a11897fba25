#pragma once
// Pose-graph initialisation of the base trajectory, before bundle adjustment
// (paper §4.3 gives no initialisation; this is our choice, see README).
//
// Why: the initial poses chain sequential pairs through the nominal rig and
// drift; on a large place (the tea area) a loop then joins two frames whose
// chained poses are a metre apart. Bundle adjustment under a robust loss,
// started there, closes such a loop by tearing the chain at its weakest
// link (the few matches of one sequential step take the whole error) rather
// than by bending it evenly, and pair rejection then cuts every pair across
// the tear. Adjusting the relative poses of the pairs first — a few
// variables per frame, one residual per pair — spreads the loop error along
// the chain, so that bundle adjustment starts near its optimum. The same
// graph exposes false loops: after it converges their relative poses
// contradict the rest by far more than any true pair.
//
// Robustness: false pairs are mostly loops (on the 2,500-frame tea slice 8 %
// of the aligned loops against 1 % of the sequential pairs), and a few
// mutually consistent false loops (a twin) can outvote the one or two
// sequential pairs a robust loss would have to give up to fit them. So the
// two kinds are treated differently:
//  - sequential pairs (odometry) under a Huber loss at `odometry_loss_scale`
//    sigmas: quadratic for any true error, and a chain is never torn to fit
//    a loop;
//  - loops under a Cauchy loss whose scale shrinks from round to round
//    (graduated non-convexity): the first rounds are nearly least squares,
//    so true loops with large initial errors (drift) are not discounted as
//    outliers; the last round, at `loss_scale`, discounts loops that
//    contradict the rest.
//
// Ceres stays in the .cc file.

#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir::sfm {

// One relative pose measurement between two frames' bases.
struct PoseGraphEdge {
  int frame_a = 0, frame_b = 0;
  Rigid3d base_a_from_base_b;
  bool loop = false;    // a loop (Cauchy, shrinking) or odometry (Huber)
  double weight = 1.0;  // multiplies the whitened residual (> 0)
};

struct PoseGraphOptions {
  // Planar: per frame (x, y, yaw) at base_height_m, and each measurement is
  // projected onto the plane (x, y of its translation, yaw of its rotation).
  // Free: per frame 6 DoF.
  bool planar = true;
  double base_height_m = 0.0;
  // Residual whitening: the expected error of one pair's relative pose
  // through the nominal rig (mounting errors of ~1 deg per camera).
  double translation_sigma_m = 0.01;
  double rotation_sigma_deg = 0.5;
  // Final Cauchy scale of loops on the whitened residual norm (in sigmas),
  // reached
  // after `rounds` solves whose scales grow by `scale_step` each back
  // towards the first: rounds = 4, step = 8 -> 512, 64, 8, 1 times
  // loss_scale.
  double loss_scale = 3.0;
  // Huber scale of sequential pairs (sigmas).
  double odometry_loss_scale = 10.0;
  int rounds = 4;
  double scale_step = 8.0;
  int max_iterations = 50;  // per round
  int num_threads = 2;
  Status Check() const;
};

// The loop gate of InitialiseByPoseGraph (pose_graph_init.h): loops are
// admitted in stages of growing frame gap (first_gap_frames, then times
// gap_step) when within tolerance_m + tolerance_per_m * (path between their
// frames) and tolerance_deg of the graph solved with the shorter ones.
// A part of the scan only loops join to the anchor's is moved by the move
// its loops' inliers support most, once that has bridge_margin times the
// support of any move that disagrees with it (pose_graph_init.h).
struct LoopGateOptions {
  bool enabled = true;
  int first_gap_frames = 50;
  double gap_step = 2.0;
  double tolerance_m = 0.25;
  double tolerance_per_m = 0.1;
  double tolerance_deg = 8.0;
  double bridge_margin = 2.0;
  Status Check() const;
};

// One decision of the loop gate on a part of the scan that only loops join
// to the anchor's part (pose_graph_init.h;
// report.json `loop_gate.bridges`).
struct BridgeDecision {
  int stage = 0;      // the gate stage (solve) after which it was taken
  bool moved = true;  // false: never decided, the part is left unplaced
  int first_frame = 0, last_frame = 0, num_frames = 0;  // the part
  int loops = 0;            // its loops to the anchor's part when weighed
  int admitted = 0;         // of them, admitted with the move
  double support = 0;       // inliers of the loops the best move makes exact
  double next_support = 0;  // the same for the best move disagreeing
  // How far that rival is: its proposing loop's error under the best move.
  double next_offset_m = 0;
  double move_x_m = 0, move_y_m = 0, move_yaw_deg = 0;  // applied (world)
};

struct PoseGraphSummary {
  int num_edges = 0, num_variable_frames = 0, rounds = 0, iterations = 0;
  double initial_cost = 0, final_cost = 0;  // first and last round (Ceres)
  std::string termination;                  // of the last round
  double time_s = 0;
};

// Adjusts `world_from_base` in place: frames that are set (not nullopt) are
// the variables, edges touching an unset frame are ignored, `fixed_frames`
// (and frames no edge touches) keep their poses. Planar: every adjusted
// pose is on the plane (z = base_height_m, roll = pitch = 0). Errors:
// options invalid, an edge naming a frame out of range, a non-finite
// measurement, Ceres failure.
StatusOr<PoseGraphSummary> OptimizePoseGraph(
    const PoseGraphOptions& options, const std::vector<PoseGraphEdge>& edges,
    const std::vector<int>& fixed_frames,
    std::vector<std::optional<Rigid3d>>* world_from_base);

// How far an edge's measurement is from the poses: the translation (m) and
// rotation (deg) of measured^-1 * (world_from_base_a^-1 * world_from_base_b).
// Planar: on the plane (x, y and yaw only). Both frames must be set.
struct PoseGraphError {
  double translation_m = 0, rotation_deg = 0;
};
PoseGraphError EdgeError(const PoseGraphEdge& edge, bool planar,
                         const Rigid3d& world_from_base_a,
                         const Rigid3d& world_from_base_b);

}  // namespace rir::sfm
