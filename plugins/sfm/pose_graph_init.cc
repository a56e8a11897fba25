#include "plugins/sfm/pose_graph_init.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numeric>
#include <set>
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

// Union-find over the frames joined by the admitted edges.
class Components {
 public:
  Components(const Graph& g, const std::vector<bool>& in, int num_frames)
      : parent_(num_frames) {
    std::iota(parent_.begin(), parent_.end(), 0);
    for (size_t i = 0; i < g.edges.size(); ++i) {
      if (in[i]) parent_[Find(g.edges[i].frame_a)] = Find(g.edges[i].frame_b);
    }
  }
  int Find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }

 private:
  std::vector<int> parent_;
};

Rigid3d OnPlane(const Rigid3d& t, bool planar) {
  if (!planar) return t;
  return Pose2d{t.translation.x(), t.translation.y(), YawOf(t.rotation)}
      .ToRigid3d(0.0);
}

// Loops between two components of the admitted graph cannot be judged by
// the solution: the components' relative placement is the chain's guess
// (through whichever loop placed the frames after a break in the
// sequential pairs). Per component pair, each such loop proposes the rigid
// move of one component (the one without the anchor) that makes it exact;
// the move most of them agree with — each within the gate tolerance, the
// path counted from the proposing loop's two ends — is applied, and those
// loops are admitted. Returns the number admitted.
int BridgeComponents(const Graph& g, const LoopGateOptions& go, bool planar,
                     int anchor, const std::vector<double>& path, double limit,
                     std::vector<int>* pending, std::vector<bool>* in,
                     std::vector<std::optional<Rigid3d>>* poses) {
  constexpr size_t kMaxProposals = 200;
  const int num_frames = static_cast<int>(poses->size());
  int admitted = 0;
  for (;;) {
    Components c(g, *in, num_frames);
    std::map<std::pair<int, int>, std::vector<int>> groups;
    for (int i : *pending) {
      const PoseGraphEdge& e = g.edges[i];
      if (std::abs(e.frame_b - e.frame_a) > limit) continue;
      const int ra = c.Find(e.frame_a), rb = c.Find(e.frame_b);
      if (ra != rb) groups[std::minmax(ra, rb)].push_back(i);
    }
    if (groups.empty()) return admitted;
    auto group = groups.begin();
    for (auto it = groups.begin(); it != groups.end(); ++it) {
      if (it->second.size() > group->second.size()) group = it;
    }
    const int root_anchor = c.Find(anchor);
    const int moving = group->first.first == root_anchor ? group->first.second
                                                         : group->first.first;
    const std::vector<int>& loops = group->second;
    // The end of loop i in the moving component, and the move it proposes.
    auto moves_b = [&](int i) { return c.Find(g.edges[i].frame_b) == moving; };
    auto proposal = [&](int i) {
      const PoseGraphEdge& e = g.edges[i];
      const Rigid3d& pa = *(*poses)[e.frame_a];
      const Rigid3d& pb = *(*poses)[e.frame_b];
      return OnPlane(moves_b(i)
                         ? pa * e.base_a_from_base_b * pb.Inverse()
                         : pb * e.base_a_from_base_b.Inverse() * pa.Inverse(),
                     planar);
    };
    auto agrees = [&](int j, int by, const Rigid3d& move) {
      const PoseGraphEdge& e = g.edges[j];
      const bool mb = moves_b(j);
      const Rigid3d pa =
          mb ? *(*poses)[e.frame_a] : move * *(*poses)[e.frame_a];
      const Rigid3d pb =
          mb ? move * *(*poses)[e.frame_b] : *(*poses)[e.frame_b];
      const PoseGraphEdge& h = g.edges[by];
      const int fixed_j = mb ? e.frame_a : e.frame_b;
      const int moved_j = mb ? e.frame_b : e.frame_a;
      const int fixed_h = moves_b(by) ? h.frame_a : h.frame_b;
      const int moved_h = moves_b(by) ? h.frame_b : h.frame_a;
      const double allowed_m =
          go.tolerance_m +
          go.tolerance_per_m * (std::abs(path[fixed_j] - path[fixed_h]) +
                                std::abs(path[moved_j] - path[moved_h]));
      const PoseGraphError err = EdgeError(e, planar, pa, pb);
      return err.translation_m <= allowed_m &&
             err.rotation_deg <= go.tolerance_deg;
    };
    const size_t stride = std::max<size_t>(1, loops.size() / kMaxProposals);
    int best = loops.front(), best_count = -1;
    Rigid3d best_move;
    for (size_t k = 0; k < loops.size(); k += stride) {
      const Rigid3d move = proposal(loops[k]);
      int count = 0;
      for (int j : loops) count += agrees(j, loops[k], move) ? 1 : 0;
      if (count > best_count) {
        best_count = count;
        best = loops[k];
        best_move = move;
      }
    }
    for (int f = 0; f < num_frames; ++f) {
      if ((*poses)[f] && c.Find(f) == moving) {
        (*poses)[f] = best_move * *(*poses)[f];
      }
    }
    // After the move: the agreeing loops of the group are admitted (at
    // least the proposing one), the rest wait for the normal judgement.
    std::set<int> taken;
    for (int j : loops) {
      if (j == best || agrees(j, best, Rigid3d())) taken.insert(j);
    }
    for (int j : taken) (*in)[j] = true;
    admitted += static_cast<int>(taken.size());
    pending->erase(std::remove_if(pending->begin(), pending->end(),
                                  [&](int j) { return taken.count(j) > 0; }),
                   pending->end());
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
    std::vector<double> path = PathLengthsM(*poses);
    int newly = BridgeComponents(g, go, options.graph.planar, anchor, path,
                                 limit, &pending, &in, poses);
    if (newly > 0) path = PathLengthsM(*poses);  // components moved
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
    r.Reject(PairStage::kLoopGate,
             "loop gate: " + Format(last_error[i].translation_m) + " m / " +
                 Format(last_error[i].rotation_deg) +
                 " deg from the pose graph of the shorter loops > " +
                 Format(last_allowed_m[i]) + " m / " +
                 Format(go.tolerance_deg) + " deg allowed");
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
    r.Reject(PairStage::kPoseGraph,
             "pose graph error " + Format(err.translation_m) + " m / " +
                 Format(err.rotation_deg) + " deg > pose_graph_max_error");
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
