#include "plugins/sfm/pose_graph/pose_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "plugins/sfm/pipeline/bundle_adjustment.h"

namespace rir::sfm {
namespace {

constexpr double kHeight = 0.3;

// A closed loop on the floor: `n` frames around a 4 m x 3 m rectangle.
std::vector<Rigid3d> LoopPath(int n) {
  std::vector<Rigid3d> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    out.push_back(
        Pose2d{2.0 * std::cos(a), 1.5 * std::sin(a), a + M_PI / 2}.ToRigid3d(
            kHeight));
  }
  return out;
}

PoseGraphEdge Measure(const std::vector<Rigid3d>& truth, int a, int b,
                      double yaw_bias_rad, std::mt19937* rng) {
  std::normal_distribution<double> t_noise(0, 0.003), r_noise(0, 0.002);
  Rigid3d rel = truth[a].Inverse() * truth[b];
  const Rigid3d noise =
      Pose2d{t_noise(*rng), t_noise(*rng), r_noise(*rng) + yaw_bias_rad}
          .ToRigid3d(0.0);
  return {a, b, rel * noise};
}

double PlanarAteM(const std::vector<Rigid3d>& truth,
                  const std::vector<std::optional<Rigid3d>>& poses) {
  double sum = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    sum += (truth[i].translation - poses[i]->translation).squaredNorm();
  }
  return std::sqrt(sum / truth.size());
}

// Two laps of a loop, as a robot revisits a room: sequential pairs with a
// yaw bias (a miscalibrated rig: the chain curls), a true loop from every
// frame of the second lap to the first, and a cluster of three mutually
// consistent false loops (a twin 1.5 m away); the chain is the initial
// guess.
struct Scene {
  std::vector<Rigid3d> truth;
  std::vector<PoseGraphEdge> edges;
  std::vector<bool> is_false;
  std::vector<std::optional<Rigid3d>> chain;
};

Scene MakeScene(bool planar) {
  Scene s;
  const int lap = 120, n = 2 * lap;
  s.truth = LoopPath(lap);
  s.truth.insert(s.truth.end(), s.truth.begin(), s.truth.end());
  std::mt19937 rng(7);
  for (int i = 1; i < n; ++i) {
    s.edges.push_back(Measure(s.truth, i - 1, i, 0.004, &rng));
    s.is_false.push_back(false);
  }
  for (int i = lap; i < n; ++i) {
    s.edges.push_back(Measure(s.truth, i - lap, i, 0, &rng));
    s.edges.back().loop = true;
    s.is_false.push_back(false);
  }
  for (int i = 0; i < 3; ++i) {
    PoseGraphEdge e = Measure(s.truth, 30 + i, 90 + i, 0, &rng);
    e.base_a_from_base_b =
        e.base_a_from_base_b * Pose2d{1.5, 0.0, 0.3}.ToRigid3d(0.0);
    e.loop = true;
    s.edges.push_back(e);
    s.is_false.push_back(true);
  }
  s.chain.assign(n, std::nullopt);
  s.chain[0] = s.truth[0];
  for (int i = 1; i < n; ++i) {
    s.chain[i] = *s.chain[i - 1] * s.edges[i - 1].base_a_from_base_b;
  }
  if (!planar) {
    // Free mode: lift every pose off the plane a little (tilt + height).
    for (auto& p : s.chain) {
      p = Rigid3d(Eigen::Quaterniond(
                      Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX())),
                  Eigen::Vector3d(0, 0, 0.02)) *
          *p;
    }
  }
  return s;
}

TEST(PoseGraphTest, PlanarClosesTheLoopAndExposesFalseLoops) {
  Scene s = MakeScene(true);
  const double chain_ate = PlanarAteM(s.truth, s.chain);
  ASSERT_GT(chain_ate, 0.5);  // the biased chain has drifted
  PoseGraphOptions o;
  o.base_height_m = kHeight;
  std::vector<std::optional<Rigid3d>> poses = s.chain;
  auto summary = OptimizePoseGraph(o, s.edges, {0}, &poses);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->num_edges, static_cast<int>(s.edges.size()));
  EXPECT_EQ(summary->num_variable_frames, 239);
  EXPECT_EQ(summary->rounds, o.rounds);
  const double ate = PlanarAteM(s.truth, poses);
  EXPECT_LT(ate, 0.05) << "chain " << chain_ate;
  for (const auto& p : poses) {
    EXPECT_EQ(p->translation.z(), kHeight);  // on the plane by construction
  }
  for (size_t i = 0; i < s.edges.size(); ++i) {
    const PoseGraphError e =
        EdgeError(s.edges[i], true, *poses[s.edges[i].frame_a],
                  *poses[s.edges[i].frame_b]);
    if (s.is_false[i]) {
      EXPECT_GT(e.translation_m, 1.0) << "false edge " << i;
    } else {
      EXPECT_LT(e.translation_m, 0.1) << "true edge " << i;
      EXPECT_LT(e.rotation_deg, 3.0) << "true edge " << i;
    }
  }
}

TEST(PoseGraphTest, OdometryAloneIsSolvedOnce) {
  // The rounds only change the loops' loss: without a loop edge (the
  // loop gate's first stage) one solve; the graph with loops gets them all.
  Scene s = MakeScene(true);
  std::vector<PoseGraphEdge> odometry;
  for (const PoseGraphEdge& e : s.edges) {
    if (!e.loop) odometry.push_back(e);
  }
  ASSERT_EQ(odometry.size(), 239u);
  PoseGraphOptions o;
  o.base_height_m = kHeight;
  ASSERT_GT(o.rounds, 1);
  std::vector<std::optional<Rigid3d>> poses = s.chain;
  auto summary = OptimizePoseGraph(o, odometry, {0}, &poses);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->rounds, 1);
  // Odometry alone is consistent: the solve keeps the chain.
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_LT((poses[i]->translation - s.chain[i]->translation).norm(), 1e-3)
        << i;
  }
}

TEST(PoseGraphTest, WithoutRobustRoundsFalseLoopsBendTheGraph) {
  // Negative control: a single near-least-squares round lets the three
  // false loops pull the path (what the Cauchy rounds prevent).
  Scene s = MakeScene(true);
  PoseGraphOptions o;
  o.base_height_m = kHeight;
  o.rounds = 1;
  o.loss_scale = 1e4;
  std::vector<std::optional<Rigid3d>> poses = s.chain;
  ASSERT_TRUE(OptimizePoseGraph(o, s.edges, {0}, &poses).ok());
  EXPECT_GT(PlanarAteM(s.truth, poses), 0.1);
}

TEST(PoseGraphTest, FreeModeAdjustsSixDof) {
  Scene s = MakeScene(false);
  PoseGraphOptions o;
  o.planar = false;
  std::vector<std::optional<Rigid3d>> poses = s.chain;
  poses[0] = s.truth[0];
  auto summary = OptimizePoseGraph(o, s.edges, {0}, &poses);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_LT(PlanarAteM(s.truth, poses), 0.05);
  double max_tilt_deg = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    max_tilt_deg =
        std::max(max_tilt_deg, RotationDistanceDeg(*poses[i], s.truth[i]));
  }
  EXPECT_LT(max_tilt_deg, 2.0);
}

TEST(PoseGraphTest, UnsetFramesAndFixedFramesAreLeftAlone) {
  Scene s = MakeScene(true);
  PoseGraphOptions o;
  o.base_height_m = kHeight;
  std::vector<std::optional<Rigid3d>> poses = s.chain;
  poses[60].reset();  // its two sequential edges and loop are ignored
  const Rigid3d fixed = *poses[100];
  auto summary = OptimizePoseGraph(o, s.edges, {0, 100}, &poses);
  ASSERT_TRUE(summary.ok());
  EXPECT_FALSE(poses[60].has_value());
  EXPECT_EQ(summary->num_edges, static_cast<int>(s.edges.size()) - 3);
  EXPECT_EQ(poses[100]->translation, fixed.translation);
}

TEST(PoseGraphTest, BadInputIsAnError) {
  Scene s = MakeScene(true);
  std::vector<std::optional<Rigid3d>> poses = s.chain;
  PoseGraphOptions o;
  o.translation_sigma_m = 0;
  auto r = OptimizePoseGraph(o, s.edges, {0}, &poses);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("translation_sigma_m"),
            std::string::npos);
  o = PoseGraphOptions();
  std::vector<PoseGraphEdge> bad = {{0, 500, Rigid3d()}};
  r = OptimizePoseGraph(o, bad, {0}, &poses);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("edge 0 joins frames 0 and 500"),
            std::string::npos)
      << r.status().ToString();
  bad = {{0, 1,
          Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(NAN, 0, 0))}};
  r = OptimizePoseGraph(o, bad, {0}, &poses);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("non-finite"), std::string::npos);
}

}  // namespace

}  // namespace rir::sfm
