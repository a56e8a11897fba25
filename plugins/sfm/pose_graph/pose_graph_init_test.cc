// The pose-graph stage with its loop gate (pose_graph_init.h) on pair
// records built from a known trajectory: a robot drives two laps of a room
// with a miscalibrated rig (the chain curls), every frame of the second lap
// sees its first-lap twin (true loops), and on the first lap a stretch of
// repeated furniture gives a coherent false twin: many loops that all
// claim the frames 40 steps on stand beside the ones they see, in the same
// way, as on the 5,000-frame tea slice without the gate.
#include "plugins/sfm/pose_graph/pose_graph_init.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rir::sfm {
namespace {

constexpr double kHeight = 0.2;
constexpr int kLap = 120;

Rig OneCameraRig() {
  Rig rig;
  Camera cam;
  cam.name = "cam0";
  cam.base_from_camera = Pose2d{0.1, 0.0, 0.0}.ToRigid3d(1.0);
  rig.cameras.push_back(cam);
  return rig;
}

struct Scene {
  Rig rig = OneCameraRig();
  std::vector<Rigid3d> truth;
  std::vector<PairRecord> records;
  std::vector<bool> is_false;
  std::vector<PairRecord*> Pointers() {
    std::vector<PairRecord*> out;
    for (PairRecord& r : records) out.push_back(&r);
    return out;
  }
};

// A pair whose camera transform is the true one times a yaw bias and
// noise, or (false twin) the one that puts frame b at `twin * truth[b]`.
PairRecord Pair(const Scene& s, int a, int b, bool loop, double yaw_bias,
                const Rigid3d& twin, std::mt19937* rng) {
  std::normal_distribution<double> t_noise(0, 0.002), r_noise(0, 0.001);
  const Rigid3d& mount = s.rig.cameras[0].base_from_camera;
  const Rigid3d base_a_from_base_b =
      s.truth[a].Inverse() * twin * s.truth[b] *
      Pose2d{t_noise(*rng), t_noise(*rng), r_noise(*rng) + yaw_bias}.ToRigid3d(
          0.0);
  PairRecord r{a, 0, b, 0, loop, true, 60, 0.01, 0, ""};
  r.aligned = true;
  r.a_from_b = mount.Inverse() * base_a_from_base_b * mount;
  return r;
}

Scene MakeScene(int twin_loops_per_frame) {
  Scene s;
  for (int lap = 0; lap < 2; ++lap) {
    for (int i = 0; i < kLap; ++i) {
      const double a = 2 * M_PI * i / kLap;
      s.truth.push_back(
          Pose2d{2.5 * std::cos(a), 2.0 * std::sin(a), a + M_PI / 2}.ToRigid3d(
              kHeight));
    }
  }
  std::mt19937 rng(11);
  const Rigid3d none;
  for (int i = 1; i < 2 * kLap; ++i) {
    s.records.push_back(Pair(s, i - 1, i, false, 0.001, none, &rng));
    s.is_false.push_back(false);
  }
  for (int i = kLap; i < 2 * kLap; i += 2) {
    s.records.push_back(Pair(s, i - kLap, i, true, 0, none, &rng));
    s.is_false.push_back(false);
  }
  // The twin: frames 40 + a + k (k < twin_loops_per_frame) look as if
  // they stood 0.3 m from frame a, for a < 30; one world transform for all.
  const Rigid3d twin =
      s.truth[0] * Pose2d{0.3, 0.0, 0.0}.ToRigid3d(0.0) * s.truth[40].Inverse();
  for (int a = 0; a < 30; ++a) {
    for (int k = 0; k < twin_loops_per_frame; ++k) {
      s.records.push_back(Pair(s, a, a + 40 + k, true, 0, twin, &rng));
      s.is_false.push_back(true);
    }
  }
  return s;
}

std::vector<std::optional<Rigid3d>> Chain(Scene* s, const BasePredictor& p) {
  std::vector<std::optional<Rigid3d>> poses(s->truth.size());
  poses[0] = s->truth[0];
  PlaceFramesByPairs(p, s->Pointers(), &poses);
  return poses;
}

double AteM(const Scene& s, const std::vector<std::optional<Rigid3d>>& p) {
  double sum = 0;
  for (size_t i = 0; i < s.truth.size(); ++i) {
    sum += (s.truth[i].translation - p[i]->translation).squaredNorm();
  }
  return std::sqrt(sum / s.truth.size());
}

struct Outcome {
  double ate_m = 0;
  int false_kept = 0, true_dropped = 0;
  PoseGraphInitResult result;
};

Outcome Initialise(Scene* s, bool gate) {
  const BasePredictor predict{s->rig, true, kHeight};
  std::vector<std::optional<Rigid3d>> poses = Chain(s, predict);
  PoseGraphInitOptions o;
  o.graph.base_height_m = kHeight;
  o.gate.enabled = gate;
  auto r = InitialiseByPoseGraph(predict, o, true, 0, s->Pointers(), &poses);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  Outcome out;
  if (!r.ok()) return out;
  out.result = *r;
  out.ate_m = AteM(*s, poses);
  for (size_t i = 0; i < s->records.size(); ++i) {
    if (s->is_false[i] && s->records[i].accepted) ++out.false_kept;
    if (!s->is_false[i] && !s->records[i].accepted) ++out.true_dropped;
  }
  return out;
}

TEST(PoseGraphInitTest, ChainDriftsAndTheTwinIsCoherent) {
  Scene s = MakeScene(3);
  const BasePredictor predict{s.rig, true, kHeight};
  EXPECT_GT(AteM(s, Chain(&s, predict)), 0.2);
  EXPECT_EQ(s.records.size(), 239u + 60u + 90u);
}

TEST(PoseGraphInitTest, WithoutTheGateTheTwinSurvives) {
  // Negative control: the robust loss alone keeps false loops and bends
  // the trajectory.
  Scene s = MakeScene(3);
  const Outcome o = Initialise(&s, false);
  EXPECT_GT(o.false_kept, 0);
  EXPECT_GT(o.ate_m, 0.1);
  EXPECT_EQ(o.result.gate_stages, 0);
}

TEST(PoseGraphInitTest, TheGateRefusesTheTwinAndKeepsTheTrueLoops) {
  Scene s = MakeScene(3);
  const Outcome o = Initialise(&s, true);
  EXPECT_EQ(o.false_kept, 0);
  EXPECT_EQ(o.true_dropped, 0);
  EXPECT_LT(o.ate_m, 0.05);
  // Gaps 40..42 (twin) and 120 (true): stages 50, 100, 120, then one
  // more to re-judge after the last admissions.
  EXPECT_GE(o.result.gate_stages, 3);
  EXPECT_EQ(o.result.gate_rejected, 90);
  for (size_t i = 0; i < s.records.size(); ++i) {
    if (!s.is_false[i]) continue;
    EXPECT_EQ(s.records[i].failure.rfind("loop gate: ", 0), 0u)
        << s.records[i].failure;
    EXPECT_EQ(s.records[i].rejected_by, PairStage::kLoopGate);
  }
}

TEST(PoseGraphInitTest, AnIslandAfterABreakIsPlacedByTheLoopsMostAgreeOn) {
  // No sequential pair joins frames 149 and 150, so the rest of the second
  // lap hangs on loops only, and the chain places it through a false loop
  // (more inliers than the true ones) 3 m off. Its loops cannot be judged
  // against that placement; the gate moves the island by the move most of
  // them agree on, refuses the false one and the twin, and keeps the rest.
  Scene s = MakeScene(3);
  const int brk = 150;
  for (size_t i = 0; i < s.records.size(); ++i) {
    if (!s.records[i].loop && s.records[i].frame_b == brk) {
      s.records.erase(s.records.begin() + i);
      s.is_false.erase(s.is_false.begin() + i);
      break;
    }
  }
  std::mt19937 rng(5);
  PairRecord wrong = Pair(s, brk - kLap, brk, true, 0,
                          Pose2d{3.0, 0.0, 0.0}.ToRigid3d(0.0), &rng);
  wrong.inliers = 80;
  s.records.insert(s.records.begin(), wrong);  // the chain meets it first
  s.is_false.insert(s.is_false.begin(), true);
  const BasePredictor predict{s.rig, true, kHeight};
  std::vector<std::optional<Rigid3d>> poses = Chain(&s, predict);
  ASSERT_TRUE(poses.back().has_value());
  EXPECT_GT((poses[brk]->translation - s.truth[brk].translation).norm(), 2.5);
  const Outcome o = Initialise(&s, true);
  EXPECT_EQ(o.false_kept, 0);
  EXPECT_EQ(o.true_dropped, 0);
  EXPECT_LT(o.ate_m, 0.05);
  EXPECT_FALSE(s.records.front().accepted);
}

// Parts of the second lap cut off by breaks in the sequential pairs (no
// pair joins frames b - 1 and b for b in `breaks`), the chain of the rest.
struct Islands {
  Scene scene = MakeScene(0);
  std::vector<std::optional<Rigid3d>> chain;
  void Break(int b) {
    for (size_t i = 0; i < scene.records.size(); ++i) {
      if (!scene.records[i].loop && scene.records[i].frame_b == b) {
        scene.records.erase(scene.records.begin() + i);
        scene.is_false.erase(scene.is_false.begin() + i);
        return;
      }
    }
  }
  // Twin loops: frames b in [first, last) seen from frames b - back (each
  // of `backs`) as if they stood 1.6 m on (furniture repeated every 1.6 m),
  // each with `inliers`. Inserted first, so that the chain meets them.
  void Twin(int first, int last, std::vector<int> backs, int inliers) {
    std::mt19937 rng(7);
    const Rigid3d shift = Pose2d{1.6, 0.0, 0.0}.ToRigid3d(0.0);
    std::vector<PairRecord> twin;
    for (int b = first; b < last; ++b) {
      for (int back : backs) {
        twin.push_back(Pair(scene, b - back, b, true, 0, shift, &rng));
        twin.back().inliers = inliers;
      }
    }
    scene.records.insert(scene.records.begin(), twin.begin(), twin.end());
    scene.is_false.insert(scene.is_false.begin(), twin.size(), true);
  }
  void MakeChain() {
    const BasePredictor predict{scene.rig, true, kHeight};
    chain = Chain(&scene, predict);
  }
  // Gate and graph from the chain, with `margin`.
  StatusOr<PoseGraphInitResult> Run(double margin,
                                    std::vector<std::optional<Rigid3d>>* p) {
    *p = chain;
    const BasePredictor predict{scene.rig, true, kHeight};
    PoseGraphInitOptions o;
    o.graph.base_height_m = kHeight;
    o.gate.bridge_margin = margin;
    return InitialiseByPoseGraph(predict, o, true, 0, scene.Pointers(), p);
  }
  // Frames placed more than 0.5 m from the truth.
  int Misplaced(const std::vector<std::optional<Rigid3d>>& p) const {
    int n = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      if (p[i] &&
          (p[i]->translation - scene.truth[i].translation).norm() > 0.5) {
        ++n;
      }
    }
    return n;
  }
};

// The island of AnIslandAfterABreak... also joined to the frames just
// before the break by a twin: island frames b look 1.6 m on from where
// frames b - 40 and b - 41 see them (80 loops, more than the island's 45
// true ones, and gaps of 40, under the true loops' 120). One strong twin
// loop (more inliers than any true one) places the island in the chain.
Islands TwinnedIsland(int twin_inliers) {
  Islands is;
  is.Break(150);
  is.Twin(150, 190, {40, 41}, twin_inliers);
  is.scene.records.front().inliers = 80;
  is.MakeChain();
  return is;
}

TEST(PoseGraphInitTest, AnIslandJoinedByAWeakTwinIsPlacedByItsStrongLoops) {
  // The twin's loops outnumber the true ones and are shorter, but carry
  // 1,028 inliers against 2,700: the island is moved by the true loops.
  Islands is = TwinnedIsland(12);
  ASSERT_TRUE(is.chain[150].has_value());
  EXPECT_GT(
      (is.chain[150]->translation - is.scene.truth[150].translation).norm(),
      1.0);
  std::vector<std::optional<Rigid3d>> poses;
  auto r = is.Run(2.0, &poses);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_LT(AteM(is.scene, poses), 0.05);
  for (size_t i = 0; i < is.scene.records.size(); ++i) {
    EXPECT_EQ(is.scene.records[i].accepted, !is.scene.is_false[i]) << i;
  }
  ASSERT_EQ(r->bridges.size(), 1u);
  const BridgeDecision& d = r->bridges.front();
  EXPECT_TRUE(d.moved);
  EXPECT_EQ(d.first_frame, 150);
  EXPECT_EQ(d.last_frame, 239);
  EXPECT_EQ(d.num_frames, 90);
  EXPECT_EQ(d.loops, 80 + 45);
  EXPECT_EQ(d.admitted, 45);
  EXPECT_DOUBLE_EQ(d.support, 45 * 60);
  EXPECT_DOUBLE_EQ(d.next_support, 79 * 12 + 80);
}

TEST(PoseGraphInitTest, AnIslandWithoutAClearMoveIsLeftUnplaced) {
  // Twin loops as strong as the true ones (4,820 inliers against 2,700:
  // under bridge_margin 2): no move is clear, so the island's frames are
  // unplaced (the run flags them), never placed by the twin.
  Islands is = TwinnedIsland(60);
  std::vector<std::optional<Rigid3d>> poses;
  auto r = is.Run(2.0, &poses);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  for (int f = 0; f < 150; ++f) EXPECT_TRUE(poses[f].has_value()) << f;
  for (int f = 150; f < 2 * kLap; ++f) EXPECT_FALSE(poses[f]) << f;
  int refused = 0;
  for (const PairRecord& p : is.scene.records) {
    if (p.accepted || p.failure.find("bridge_margin") == std::string::npos) {
      continue;
    }
    EXPECT_EQ(p.rejected_by, PairStage::kLoopGate);
    EXPECT_NE(p.failure.find("frames 150-239"), std::string::npos) << p.failure;
    ++refused;
  }
  EXPECT_EQ(refused, 80 + 45);
  ASSERT_EQ(r->bridges.size(), 1u);
  EXPECT_FALSE(r->bridges.front().moved);
  EXPECT_DOUBLE_EQ(r->bridges.front().support, 79 * 60 + 80);
  EXPECT_DOUBLE_EQ(r->bridges.front().next_support, 45 * 60);
  // Negative control: a margin of 1 takes the strongest move, the twin.
  r = is.Run(1.0, &poses);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(poses[150].has_value());
  EXPECT_GT((poses[150]->translation - is.scene.truth[150].translation).norm(),
            1.0);
}

TEST(PoseGraphInitTest, TwoIslandsATwinJoinsAreNeverPlacedByIt) {
  // Breaks before frames 150 and 190 cut the second lap into islands X
  // (150-189: 20 true loops to the first lap) and Y (190-239: 25), and a
  // twin joins them: frames 190-229 of Y look 1.6 m on from the frames 40
  // and 41 back (80 loops, 79 of them to X, 1,580 inliers: more than
  // either island's true 1,200 and 1,500). Islands are only joined to the
  // anchor's part: Y by its true loops, then X weighs its true loops against
  // the twin through Y, finds no clear move, and is left unplaced. Merging X
  // and Y first (the twin is all that joins them, so nothing contradicts it)
  // would have placed one of them 1.6 m off.
  Islands is;
  is.Break(150);
  is.Break(190);
  is.Twin(190, 230, {40, 41}, 20);
  is.MakeChain();
  std::vector<std::optional<Rigid3d>> poses;
  auto r = is.Run(2.0, &poses);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(is.Misplaced(poses), 0);
  for (int f = 190; f < 2 * kLap; ++f) {
    ASSERT_TRUE(poses[f].has_value()) << f;
    EXPECT_LT((poses[f]->translation - is.scene.truth[f].translation).norm(),
              0.05)
        << f;
  }
  for (int f = 150; f < 190; ++f) EXPECT_FALSE(poses[f]) << f;
  ASSERT_EQ(r->bridges.size(), 2u);
  EXPECT_TRUE(r->bridges[0].moved);
  EXPECT_EQ(r->bridges[0].first_frame, 190);
  EXPECT_DOUBLE_EQ(r->bridges[0].support, 25 * 60);
  EXPECT_FALSE(r->bridges[1].moved);
  EXPECT_EQ(r->bridges[1].first_frame, 150);
  EXPECT_DOUBLE_EQ(r->bridges[1].support, 79 * 20);  // 149-190 is to A
  EXPECT_DOUBLE_EQ(r->bridges[1].next_support, 20 * 60);
}

TEST(PoseGraphInitTest, PairsTheGraphContradictsAreDropped) {
  // One more frame, joined by a true sequential pair and by one that puts
  // it 2 m away: the stiff odometry keeps the frame near the first (the
  // chain placed it there: equal inliers, first pair wins), the final
  // check drops the second, and the graph is solved again without it.
  Scene s = MakeScene(0);
  std::mt19937 rng(3);
  const int last = 2 * kLap;
  s.truth.push_back(s.truth.back() * Pose2d{0.1, 0.0, 0.0}.ToRigid3d(0.0));
  s.records.push_back(Pair(s, last - 1, last, false, 0, Rigid3d(), &rng));
  s.records.push_back(Pair(s, last - 2, last, false, 0,
                           Pose2d{2.0, 0.0, 0.0}.ToRigid3d(0.0), &rng));
  const BasePredictor predict{s.rig, true, kHeight};
  std::vector<std::optional<Rigid3d>> poses = Chain(&s, predict);
  PoseGraphInitOptions o;
  o.graph.base_height_m = kHeight;
  o.gate.enabled = false;
  auto r = InitialiseByPoseGraph(predict, o, true, 0, s.Pointers(), &poses);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->rejected, 1);
  EXPECT_TRUE(s.records[s.records.size() - 2].accepted);
  EXPECT_FALSE(s.records.back().accepted);
  EXPECT_EQ(s.records.back().failure.rfind("pose graph error ", 0), 0u)
      << s.records.back().failure;
  EXPECT_EQ(s.records.back().rejected_by, PairStage::kPoseGraph);
  EXPECT_EQ(r->summaries.size(), 2u);  // solved again without it
  ASSERT_TRUE(poses[last].has_value());
  // Relative to its neighbour (the whole chain still curls: no gate, and
  // the loops are left to the robust loss here).
  const Rigid3d rel = poses[last - 1]->Inverse() * *poses[last];
  EXPECT_LT((rel.translation - Eigen::Vector3d(0.1, 0, 0)).norm(), 0.02);
}

TEST(PoseGraphInitTest, BadInputIsAnError) {
  Scene s = MakeScene(0);
  const BasePredictor predict{s.rig, true, kHeight};
  std::vector<std::optional<Rigid3d>> poses = Chain(&s, predict);
  PoseGraphInitOptions o;
  o.gate.gap_step = 1.0;
  auto r = InitialiseByPoseGraph(predict, o, true, 0, s.Pointers(), &poses);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("gap_step"), std::string::npos);
  o = PoseGraphInitOptions();
  poses[5].reset();
  r = InitialiseByPoseGraph(predict, o, true, 5, s.Pointers(), &poses);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("anchor frame 5 is not placed"),
            std::string::npos);
}

}  // namespace
}  // namespace rir::sfm
