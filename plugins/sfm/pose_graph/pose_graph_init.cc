#include "plugins/sfm/pose_graph/pose_graph_init.h"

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

// The error of loop `e` once `move` is applied to its end in the moving
// part (b if `moves_b`), and whether that is within tolerance_m /
// tolerance_deg.
PoseGraphError ErrorWithMove(const PoseGraphEdge& e, bool moves_b,
                             const Rigid3d& move, bool planar,
                             const std::vector<std::optional<Rigid3d>>& poses) {
  Rigid3d pa = *poses[e.frame_a], pb = *poses[e.frame_b];
  if (moves_b) {
    pb = move * pb;
  } else {
    pa = move * pa;
  }
  return EdgeError(e, planar, pa, pb);
}

bool AgreesWithMove(const PoseGraphEdge& e, bool moves_b, const Rigid3d& move,
                    const LoopGateOptions& go, bool planar,
                    const std::vector<std::optional<Rigid3d>>& poses) {
  const PoseGraphError err = ErrorWithMove(e, moves_b, move, planar, poses);
  return err.translation_m <= go.tolerance_m &&
         err.rotation_deg <= go.tolerance_deg;
}

// The moves a part's loops to the anchor's component propose, and their
// support (inliers of the loops that agree with each).
struct PartEvaluation {
  size_t loops = 0;
  double support = 0;        // of the best move
  double next_support = 0;   // of the best move that disagrees with it
  double next_offset_m = 0;  // its proposer's error under the best move
  Rigid3d move;              // the best, world_from_world
  int best_loop = -1;        // the loop that proposed it
};

PartEvaluation EvaluatePart(const Graph& g, const LoopGateOptions& go,
                            bool planar, Components* c, int root,
                            const std::vector<int>& loops,
                            const std::vector<std::optional<Rigid3d>>& poses) {
  // The strongest loops propose: a true revisit has more inliers than a
  // twin's loops, and 200 proposals bound the cost of a part with
  // thousands of loops.
  constexpr size_t kMaxProposals = 200;
  PartEvaluation out;
  out.loops = loops.size();
  std::vector<bool> moves_b(loops.size());
  for (size_t k = 0; k < loops.size(); ++k) {
    moves_b[k] = c->Find(g.edges[loops[k]].frame_b) == root;
  }
  auto weight = [&](size_t k) {
    return static_cast<double>(std::max(1, g.pairs[loops[k]]->inliers));
  };
  std::vector<size_t> proposers(loops.size());
  std::iota(proposers.begin(), proposers.end(), size_t{0});
  std::stable_sort(proposers.begin(), proposers.end(),
                   [&](size_t x, size_t y) { return weight(x) > weight(y); });
  proposers.resize(std::min(proposers.size(), kMaxProposals));
  std::vector<std::pair<size_t, Rigid3d>> moves;
  std::vector<double> supports;
  size_t best = 0;
  for (size_t k : proposers) {
    const PoseGraphEdge& e = g.edges[loops[k]];
    const Rigid3d& pa = *poses[e.frame_a];
    const Rigid3d& pb = *poses[e.frame_b];
    const Rigid3d move =
        OnPlane(moves_b[k] ? pa * e.base_a_from_base_b * pb.Inverse()
                           : pb * e.base_a_from_base_b.Inverse() * pa.Inverse(),
                planar);
    double support = 0;
    for (size_t j = 0; j < loops.size(); ++j) {
      if (AgreesWithMove(g.edges[loops[j]], moves_b[j], move, go, planar,
                         poses)) {
        support += weight(j);
      }
    }
    moves.push_back({k, move});
    supports.push_back(support);
    if (support > supports[best]) best = supports.size() - 1;
  }
  out.support = supports[best];
  out.move = moves[best].second;
  out.best_loop = loops[moves[best].first];
  for (size_t m = 0; m < moves.size(); ++m) {
    const size_t k = moves[m].first;
    if (!AgreesWithMove(g.edges[loops[k]], moves_b[k], out.move, go, planar,
                        poses) &&
        supports[m] > out.next_support) {
      out.next_support = supports[m];
      out.next_offset_m =
          ErrorWithMove(g.edges[loops[k]], moves_b[k], out.move, planar, poses)
              .translation_m;
    }
  }
  return out;
}

// The pending loops between the anchor's component and each other one,
// by the other's root; `between` (optional) receives every pending loop
// whose ends are in different components.
std::map<int, std::vector<int>> LoopsToAnchor(const Graph& g, Components* c,
                                              int anchor,
                                              const std::vector<int>& pending,
                                              std::set<int>* between) {
  const int root_anchor = c->Find(anchor);
  std::map<int, std::vector<int>> out;
  for (int i : pending) {
    const int ra = c->Find(g.edges[i].frame_a);
    const int rb = c->Find(g.edges[i].frame_b);
    if (ra == rb) continue;
    if (between) between->insert(i);
    if (ra == root_anchor) out[rb].push_back(i);
    if (rb == root_anchor) out[ra].push_back(i);
  }
  return out;
}

// The frame range and count of component `root` into `d`.
void DescribePart(Components* c, int root,
                  const std::vector<std::optional<Rigid3d>>& poses,
                  BridgeDecision* d) {
  const int num_frames = static_cast<int>(poses.size());
  d->first_frame = num_frames;
  for (int f = 0; f < num_frames; ++f) {
    if (!poses[f] || c->Find(f) != root) continue;
    d->first_frame = std::min(d->first_frame, f);
    d->last_frame = f;
    ++d->num_frames;
  }
}

// Loops between two components of the admitted graph cannot be judged by
// the solution: the components' relative placement is the chain's guess
// (through whichever loop placed the frames after a break in the
// sequential pairs). A part is only ever joined to the anchor's component
// A, never to another unplaced part: two such parts can match each other
// through a twin alone (neighbouring stations of furniture repeated every
// 1.6 m), and a merged pair would then be placed by the bigger one's loops.
// Each loop between part X and A proposes the rigid move of X that makes it
// exact; a move's support is the inliers of X's loops to A that agree with
// it to within tolerance_m / tolerance_deg (every loop counts, whatever its
// gap; no allowance for drift, which would let a 1.6 m shift agree).
// Inliers, not loops: a twin gives many weak loops per wrong shift, true
// revisits fewer, stronger ones (README.md, "Components"). X is decided
// when its best move has bridge_margin times the support of the best move
// that disagrees with it; of the decided parts the best supported is moved
// first, its agreeing loops admitted, and the rest grouped again (A grew).
// Undecided parts wait for a later stage or call. Returns the number of
// loops admitted; `log` receives one decision per part moved.
int BridgeComponents(const Graph& g, const LoopGateOptions& go, bool planar,
                     int anchor, int stage, std::vector<int>* pending,
                     std::vector<bool>* in,
                     std::vector<std::optional<Rigid3d>>* poses,
                     std::vector<BridgeDecision>* log) {
  const int num_frames = static_cast<int>(poses->size());
  int admitted = 0;
  std::map<int, PartEvaluation> cache;  // by X's root; valid for this call
  for (;;) {
    Components c(g, *in, num_frames);
    std::map<int, std::vector<int>> to_anchor =  // X's root -> loops to A
        LoopsToAnchor(g, &c, anchor, *pending, nullptr);
    int chosen = -1;
    for (const auto& [root, loops] : to_anchor) {
      auto it = cache.find(root);
      if (it == cache.end() || it->second.loops != loops.size()) {
        it = cache
                 .insert_or_assign(
                     root, EvaluatePart(g, go, planar, &c, root, loops, *poses))
                 .first;
      }
      const PartEvaluation& e = it->second;
      if (e.support < go.bridge_margin * e.next_support) continue;
      if (chosen < 0 || e.support > cache[chosen].support) chosen = root;
    }
    if (chosen < 0) return admitted;
    const PartEvaluation e = cache[chosen];
    cache.erase(chosen);
    BridgeDecision d;
    d.stage = stage;
    DescribePart(&c, chosen, *poses, &d);
    for (int f = d.first_frame; f <= d.last_frame; ++f) {
      if ((*poses)[f] && c.Find(f) == chosen) {
        (*poses)[f] = e.move * *(*poses)[f];
      }
    }
    // After the move: the loops of X to A that agree are admitted (at least
    // the proposing one), the rest wait for the normal judgement.
    std::set<int> taken{e.best_loop};
    for (int j : to_anchor[chosen]) {
      if (AgreesWithMove(g.edges[j], false, Rigid3d(), go, planar, *poses))
        taken.insert(j);
    }
    for (int j : taken) (*in)[j] = true;
    admitted += static_cast<int>(taken.size());
    pending->erase(std::remove_if(pending->begin(), pending->end(),
                                  [&](int j) { return taken.count(j) > 0; }),
                   pending->end());
    d.loops = static_cast<int>(e.loops);
    d.admitted = static_cast<int>(taken.size());
    d.support = e.support;
    d.next_support = e.next_support;
    d.next_offset_m = e.next_offset_m;
    d.move_x_m = e.move.translation.x();
    d.move_y_m = e.move.translation.y();
    d.move_yaw_deg = YawOf(e.move.rotation) * 180.0 / M_PI;
    log->push_back(d);
  }
}

// After the last stage: the loops still between two components are
// dropped (their parts stay apart, and the ones without the anchor become
// unplaced), each part without a clear move logged as such. Returns them.
std::set<int> RejectUnbridged(const Graph& g, const LoopGateOptions& go,
                              bool planar, int anchor,
                              const std::vector<int>& pending,
                              const std::vector<bool>& in,
                              const std::vector<std::optional<Rigid3d>>& poses,
                              PoseGraphInitResult* result) {
  const int num_frames = static_cast<int>(poses.size());
  Components c(g, in, num_frames);
  std::set<int> between;
  const std::map<int, std::vector<int>> to_anchor =
      LoopsToAnchor(g, &c, anchor, pending, &between);
  const int root_anchor = c.Find(anchor);
  for (int i : between) {
    if (c.Find(g.edges[i].frame_a) == root_anchor ||
        c.Find(g.edges[i].frame_b) == root_anchor) {
      continue;  // weighed below
    }
    g.pairs[i]->Reject(PairStage::kLoopGate,
                       "loop gate: joins two parts of the scan that no "
                       "admitted pair joins to the anchor frame's part");
  }
  for (const auto& [root, loops] : to_anchor) {
    const PartEvaluation e =
        EvaluatePart(g, go, planar, &c, root, loops, poses);
    BridgeDecision d;
    d.stage = result->gate_stages;
    d.moved = false;
    DescribePart(&c, root, poses, &d);
    d.loops = static_cast<int>(loops.size());
    d.support = e.support;
    d.next_support = e.next_support;
    d.next_offset_m = e.next_offset_m;
    result->bridges.push_back(d);
    for (int i : loops) {
      g.pairs[i]->Reject(
          PairStage::kLoopGate,
          "loop gate: joins frames " + std::to_string(d.first_frame) + "-" +
              std::to_string(d.last_frame) +
              " (a part of the scan no admitted pair joins) to the anchor's "
              "part, and no move of it has bridge_margin times the support "
              "of another (inliers " +
              Format(e.support) + " against " + Format(e.next_support) + ")");
    }
  }
  result->gate_rejected += static_cast<int>(between.size());
  return between;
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
    int newly = BridgeComponents(g, go, options.graph.planar, anchor,
                                 result->gate_stages, &pending, &in, poses,
                                 &result->bridges);
    const std::vector<double> path = PathLengthsM(*poses);
    // Loops still between components are the bridging's to decide: their
    // error against the chain's guess of the parts' placement says nothing.
    Components parts(g, in, static_cast<int>(poses->size()));
    std::vector<int> still;
    for (int i : pending) {
      const PoseGraphEdge& e = g.edges[i];
      if (gap(i) > limit || parts.Find(e.frame_a) != parts.Find(e.frame_b)) {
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
  std::set<int> between = RejectUnbridged(g, go, options.graph.planar, anchor,
                                          pending, in, *poses, result);
  for (int i : pending) {
    if (between.count(i)) continue;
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
