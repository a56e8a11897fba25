#pragma once
// Pose-graph initialisation of the chained base poses from the accepted
// pairs (pose_graph.h), with the two ways it drops false pairs: the loop
// gate (below) and the final error check. Used by RunPanoramicSfm before
// every bundle adjustment, and by rir_sfm_pose_graph to replay the stage
// from a report.json.
//
// The loop gate. A robust loss alone does not reject a coherent twin: on
// the 5,000-frame tea slice repeated furniture gives hundreds of loops
// that all put frames 3.2 m off in the same way, and as a group they
// outvote the true loops. What the twin cannot fake is the odometry
// between its frames: the chain drifts slowly, so a loop between frames a
// few hundred frames apart must agree with it to a few tens of
// centimetres. The gate therefore admits loops in order of frame gap:
//  - the first stage solves the graph of the sequential pairs alone and
//    judges the loops whose gap is at most `first_gap_frames`;
//  - each further stage solves the graph of the sequential pairs and the
//    loops admitted so far, and judges the loops of up to `gap_step` times
//    the previous gap (again the ones refused before, whose frames may
//    have moved since);
//  - a loop is admitted when its relative pose is within `tolerance_m +
//    tolerance_per_m * path` (path: the distance travelled between its two
//    frames on the current solution) and `tolerance_deg` of the solution;
//  - a loop between two parts of the graph that no admitted pair joins
//    (frames after a break in the sequential pairs) cannot be judged so:
//    the parts' relative placement is the chain's guess. A part is only
//    joined to the anchor's part, never to another unplaced one. Each of
//    its loops to the anchor's part (whatever the gap) proposes the rigid
//    move of the part that makes it exact; a move's support is the inliers
//    of the loops it makes exact to within tolerance_m / tolerance_deg.
//    A part whose best move has `bridge_margin` times the support of the
//    best move that disagrees with it is decided; the best supported of
//    the decided parts is moved first and its agreeing loops admitted
//    (the others are judged as above), then the rest are weighed again.
//    A part never decided is left unplaced, its loops dropped: repeated
//    furniture gives many weak loops for each wrong shift, and a part
//    placed by them would be garbage the run does not flag.
// Long loops are thus judged against a trajectory already straightened by
// the shorter ones, not against the raw chain. Loops still refused after
// the stage that covers the longest gap are dropped (LoopGateOptions is in
// pose_graph.h).

#include <optional>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"
#include "plugins/sfm/pipeline/pair_checks.h"
#include "plugins/sfm/pose_graph/pose_graph.h"

namespace rir::sfm {

struct PoseGraphInitOptions {
  PoseGraphOptions graph;  // planar, height and threads included
  LoopGateOptions gate;
  // After the final solve, a pair further than this from the solution is
  // dropped, the frames re-placed from the rest and the graph solved again.
  double max_error_m = 0.25;
  double max_error_deg = 8.0;
};

struct PoseGraphInitResult {
  std::vector<PoseGraphSummary> summaries;  // every solve, gate stages first
  std::vector<BridgeDecision> bridges;      // in the order taken
  int gate_stages = 0;                      // solves of the gate
  int gate_rejected = 0;                    // loops the gate dropped
  int rejected = 0;                         // pairs the final check dropped
};

// Adjusts `world_from_base` (the chained poses; nullopt = unplaced) on the
// graph of the accepted pairs between placed frames, keeping `anchor`
// fixed. Pairs dropped get `accepted = false` and a `failure` saying why;
// frames the drops disconnect from the anchor become unplaced (nullopt).
// With `gate` false (or options.gate.enabled false) the loop gate is
// skipped: the caller gates once, the later solves keep what it admitted.
// Errors: invalid options, anchor not placed, pose-graph failure.
StatusOr<PoseGraphInitResult> InitialiseByPoseGraph(
    const BasePredictor& predict, const PoseGraphInitOptions& options,
    bool gate, int anchor, const std::vector<PairRecord*>& pairs,
    std::vector<std::optional<Rigid3d>>* world_from_base);

}  // namespace rir::sfm
