#include "plugins/sfm/pose_graph_init.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

namespace rir::sfm {
namespace {

// The accepted pairs between placed frames, as graph edges (same order).
struct Graph {
  std::vector<PoseGraphEdge> edges;
  std::vector<PairRecord*> pairs;
};

Graph BuildGraph(const BasePredictor& predict,
                 const std::vector<PairRecord*>& pairs,
                 const std::vector<std::optional<Rigid3d>>& poses) {
  Graph g;
  const int num_frames = static_cast<int>(poses.size());
  for (PairRecord* r : pairs) {
    if (!r->accepted || r->frame_a < 0 || r->frame_b < 0 ||
        r->frame_a >= num_frames || r->frame_b >= num_frames ||
        !poses[r->frame_a] || !poses[r->frame_b]) {
      continue;
    }
    g.edges.push_back({r->frame_a, r->frame_b, predict.Relative(*r), r->loop});
    g.pairs.push_back(r);
  }
  return g;
}

std::string Format(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Frames not connected to the anchor by accepted pairs become unplaced.
void UnplaceDisconnected(const std::vector<PairRecord*>& pairs, int anchor,
                         std::vector<std::optional<Rigid3d>>* poses) {
  const int num_frames = static_cast<int>(poses->size());
  std::vector<std::vector<int>> next(num_frames);
  for (const PairRecord* r : pairs) {
    if (!r->accepted || r->frame_a < 0 || r->frame_b < 0 ||
        r->frame_a >= num_frames || r->frame_b >= num_frames) {
      continue;
    }
    next[r->frame_a].push_back(r->frame_b);
    next[r->frame_b].push_back(r->frame_a);
  }
  std::vector<bool> reached(num_frames, false);
  std::vector<int> stack{anchor};
  reached[anchor] = true;
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    for (int m : next[n]) {
      if (!reached[m] && (*poses)[m]) {
        reached[m] = true;
        stack.push_back(m);
      }
    }
  }
  for (int n = 0; n < num_frames; ++n) {
    if (!reached[n]) (*poses)[n].reset();
  }
}

// The loop gate of the header: stages of growing frame gap.
Status GateLoops(const BasePredictor& predict,
                 const PoseGraphInitOptions& options, int anchor,
                 const std::vector<PairRecord*>& pairs,
                 std::vector<std::optional<Rigid3d>>* poses,
                 PoseGraphInitResult* result) {
  const LoopGateOptions& go = options.gate;
  Graph g = BuildGraph(predict, pairs, *poses);
  auto gap = [&](int i) {
    return std::abs(g.edges[i].frame_b - g.edges[i].frame_a);
  };
  std::vector<int> pending;  // loops not admitted yet, by growing gap
  std::vector<bool> in(g.edges.size(), false);
  for (size_t i = 0; i < g.edges.size(); ++i) {
    if (g.edges[i].loop) {
      pending.push_back(static_cast<int>(i));
    } else {
      in[i] = true;
    }
  }
  if (pending.empty()) return Status::Ok();
  std::stable_sort(pending.begin(), pending.end(),
                   [&](int x, int y) { return gap(x) < gap(y); });
  const int max_gap = gap(pending.back());
  double limit = go.first_gap_frames;
  int extra_rounds = 0;
  std::vector<PoseGraphError> last_error(g.edges.size());
  std::vector<double> last_allowed_m(g.edges.size(), 0.0);
  for (;;) {
    std::vector<PoseGraphEdge> admitted;
    for (size_t i = 0; i < g.edges.size(); ++i) {
      if (in[i]) admitted.push_back(g.edges[i]);
    }
    RIR_ASSIGN_OR_RETURN(
        PoseGraphSummary summary,
        OptimizePoseGraph(options.graph, admitted, {anchor}, poses));
    result->summaries.push_back(summary);
    ++result->gate_stages;
    const std::vector<double> path = PathLengthsM(*poses);
    int newly = 0;
    std::vector<int> still;
    for (int i : pending) {
      const PoseGraphEdge& e = g.edges[i];
      if (gap(i) > limit) {
        still.push_back(i);
        continue;
      }
      last_error[i] = EdgeError(e, options.graph.planar, *(*poses)[e.frame_a],
                                *(*poses)[e.frame_b]);
      last_allowed_m[i] =
          go.tolerance_m +
          go.tolerance_per_m * std::abs(path[e.frame_b] - path[e.frame_a]);
      if (last_error[i].translation_m <= last_allowed_m[i] &&
          last_error[i].rotation_deg <= go.tolerance_deg) {
        in[i] = true;
        ++newly;
      } else {
        still.push_back(i);
      }
    }
    pending.swap(still);
    if (pending.empty()) break;
    if (limit >= max_gap) {
      // Every loop has been judged; loops admitted in this stage may bring
      // refused ones into agreement, so judge again (at most twice).
      if (newly == 0 || ++extra_rounds > 2) break;
    }
    limit = std::min<double>(std::ceil(limit * go.gap_step), max_gap);
  }
  for (int i : pending) {
    PairRecord& r = *g.pairs[i];
    r.accepted = false;
    r.failure = "loop gate: " + Format(last_error[i].translation_m) + " m / " +
                Format(last_error[i].rotation_deg) +
                " deg from the pose graph of the shorter loops > " +
                Format(last_allowed_m[i]) + " m / " + Format(go.tolerance_deg) +
                " deg allowed";
    ++result->gate_rejected;
  }
  if (!pending.empty()) UnplaceDisconnected(pairs, anchor, poses);
  return Status::Ok();
}

}  // namespace

StatusOr<PoseGraphInitResult> InitialiseByPoseGraph(
    const BasePredictor& predict, const PoseGraphInitOptions& options,
    bool gate, int anchor, const std::vector<PairRecord*>& pairs,
    std::vector<std::optional<Rigid3d>>* world_from_base) {
  RIR_RETURN_IF_ERROR(options.graph.Check());
  RIR_RETURN_IF_ERROR(options.gate.Check());
  if (!(options.max_error_m > 0) || !(options.max_error_deg > 0)) {
    return InvalidArgumentError(
        "InitialiseByPoseGraph: max_error_m and max_error_deg must be > 0");
  }
  std::vector<std::optional<Rigid3d>>& poses = *world_from_base;
  if (anchor < 0 || anchor >= static_cast<int>(poses.size()) ||
      !poses[anchor]) {
    return InvalidArgumentError("InitialiseByPoseGraph: anchor frame " +
                                std::to_string(anchor) + " is not placed");
  }
  PoseGraphInitResult result;
  if (gate && options.gate.enabled) {
    RIR_RETURN_IF_ERROR(
        GateLoops(predict, options, anchor, pairs, &poses, &result));
  }
  Graph g = BuildGraph(predict, pairs, poses);
  RIR_ASSIGN_OR_RETURN(
      PoseGraphSummary summary,
      OptimizePoseGraph(options.graph, g.edges, {anchor}, &poses));
  result.summaries.push_back(summary);
  // Pairs the adjusted graph contradicts grossly are false alignments; the
  // rest is left to bundle adjustment and its rejection rounds.
  for (size_t i = 0; i < g.edges.size(); ++i) {
    const PoseGraphEdge& e = g.edges[i];
    const PoseGraphError err = EdgeError(e, options.graph.planar,
                                         *poses[e.frame_a], *poses[e.frame_b]);
    if (err.translation_m <= options.max_error_m &&
        err.rotation_deg <= options.max_error_deg) {
      continue;
    }
    PairRecord& r = *g.pairs[i];
    r.accepted = false;
    r.failure = "pose graph error " + Format(err.translation_m) + " m / " +
                Format(err.rotation_deg) + " deg > pose_graph_max_error";
    ++result.rejected;
  }
  if (result.rejected == 0) return result;
  // Dropping pairs may disconnect frames; the rest start from the solution.
  UnplaceDisconnected(pairs, anchor, &poses);
  g = BuildGraph(predict, pairs, poses);
  RIR_ASSIGN_OR_RETURN(
      summary, OptimizePoseGraph(options.graph, g.edges, {anchor}, &poses));
  result.summaries.push_back(summary);
  return result;
}

}  // namespace rir::sfm
