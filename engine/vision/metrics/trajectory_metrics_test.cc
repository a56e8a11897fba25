#include "engine/vision/metrics/trajectory_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rir {
namespace {

Rigid3d Yaw(double yaw_rad, const Eigen::Vector3d& t) {
  return Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())),
      t);
}

// A robot driving a circle of radius 2 m at 1.2 m height, 30 Hz, facing
// along the circle, with some pitch so that rotations are fully 3D.
Trajectory Circle(int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    Rigid3d pose = Yaw(a + M_PI / 2, {2 * std::cos(a), 2 * std::sin(a), 1.2});
    pose = pose * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(
                              0.3 * std::sin(3 * a), Eigen::Vector3d::UnitY())),
                          Eigen::Vector3d::Zero());
    t.entries.push_back({i / 30.0, pose});
  }
  return t;
}

Trajectory Transformed(const Rigid3d& b_from_a, const Trajectory& t) {
  Trajectory out = t;
  for (auto& e : out.entries) e.pose = b_from_a * e.pose;
  return out;
}

TEST(AssociateTest, GreedyClosestFirstLikeEvaluateAte) {
  Trajectory first, second;
  for (double s : {0.0, 1.0, 2.0, 3.0}) first.entries.push_back({s, Rigid3d()});
  for (double s : {0.005, 1.5, 2.01, 2.015})
    second.entries.push_back({s, Rigid3d()});
  const auto m = AssociateByTimestamp(first, second, 0.02);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], (std::pair<size_t, size_t>{0, 0}));
  EXPECT_EQ(m[1], (std::pair<size_t, size_t>{2, 2}));  // 2.01 beats 2.015
  // An offset of +0.99 s: 0.995 -> 1.0, and 2.01 -> 3.0 beats 2.015 -> 3.005.
  const auto shifted = AssociateByTimestamp(first, second, 0.02, 0.99);
  ASSERT_EQ(shifted.size(), 2u);
  EXPECT_EQ(shifted[0], (std::pair<size_t, size_t>{1, 0}));
  EXPECT_EQ(shifted[1], (std::pair<size_t, size_t>{3, 2}));
}

TEST(AteTest, ZeroForTheSameTrajectoryAfterARigidMotion) {
  const Trajectory gt = Circle(120);
  const Rigid3d motion(Eigen::Quaterniond(Eigen::AngleAxisd(
                           1.1, Eigen::Vector3d(0.3, -1, 2).normalized())),
                       Eigen::Vector3d(5, -3, 0.7));
  StatusOr<AteResult> ate = ComputeAte(gt, Transformed(motion, gt));
  ASSERT_TRUE(ate.ok()) << ate.status();
  EXPECT_EQ(ate->num_pairs, 120u);
  EXPECT_LT(ate->rmse_m, 1e-9);
  EXPECT_LT(ate->max_m, 1e-9);
  // The alignment found is the inverse of the motion applied.
  const Rigid3d expected = motion.Inverse();
  EXPECT_LT(RotationDistanceDeg(ate->groundtruth_from_estimate, expected),
            1e-6);
  EXPECT_LT((ate->groundtruth_from_estimate.translation - expected.translation)
                .norm(),
            1e-9);
}

TEST(AteTest, KnownErrorThatNoAlignmentCanRemove) {
  // Positions on a flat circle, estimate displaced by +-d along z
  // alternately: the cross-covariance of displacement and position is 0,
  // so the best alignment is the identity and every error is exactly d.
  const double d = 0.05;
  const Trajectory gt = Circle(64);
  Trajectory est = gt;
  for (size_t i = 0; i < est.entries.size(); ++i) {
    est.entries[i].pose.translation.z() += (i % 2 ? d : -d);
  }
  StatusOr<AteResult> ate = ComputeAte(gt, est);
  ASSERT_TRUE(ate.ok()) << ate.status();
  EXPECT_NEAR(ate->rmse_m, d, 1e-9);
  EXPECT_NEAR(ate->mean_m, d, 1e-9);
  EXPECT_NEAR(ate->median_m, d, 1e-9);
  EXPECT_NEAR(ate->std_m, 0.0, 1e-6);
}

TEST(AteTest, UsesOnlyAssociatedPoses) {
  const Trajectory gt = Circle(90);
  Trajectory est = Transformed(Yaw(0.4, {1, 2, 0}), gt);
  // Shift the estimate by 10 ms (still associated), and add far-off poses
  // at times without ground truth: they must not count.
  for (auto& e : est.entries) e.timestamp_s += 0.01;
  est.entries.push_back({100.0, Yaw(0, {50, 50, 50})});
  StatusOr<AteResult> ate = ComputeAte(gt, est);
  ASSERT_TRUE(ate.ok());
  EXPECT_EQ(ate->num_pairs, 90u);
  EXPECT_LT(ate->rmse_m, 1e-9);
  AteOptions tight;
  tight.max_time_difference_s = 0.005;
  StatusOr<AteResult> none = ComputeAte(gt, est, tight);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("only 0 of 91"), std::string::npos)
      << none.status();
}

TEST(RpeTest, ConstantTranslationDriftPerFrame) {
  const Trajectory gt = Circle(100);
  // est_{i+1} = est_i * (gt_i^-1 gt_{i+1}) * drift: 1 cm extra per frame.
  const Rigid3d drift(Eigen::Quaterniond::Identity(), {0.01, 0.0, 0.0});
  Trajectory est = gt;
  for (size_t i = 1; i < est.entries.size(); ++i) {
    const Rigid3d step = gt.entries[i - 1].pose.Inverse() * gt.entries[i].pose;
    est.entries[i].pose = est.entries[i - 1].pose * step * drift;
  }
  StatusOr<RpeResult> rpe = ComputeRpe(gt, est);
  ASSERT_TRUE(rpe.ok()) << rpe.status();
  EXPECT_EQ(rpe->num_pairs, 99u);
  EXPECT_NEAR(rpe->translation_rmse_m, 0.01, 1e-9);
  EXPECT_NEAR(rpe->translation_median_m, 0.01, 1e-9);
  EXPECT_NEAR(rpe->rotation_rmse_deg, 0.0, 1e-5);
  // ATE sees the accumulated drift, far above the per-frame drift.
  EXPECT_GT(ComputeAte(gt, est)->rmse_m, 0.05);
}

TEST(RpeTest, RotationDriftAndDelta) {
  // Turning on the spot; the estimate turns 0.2 deg more per frame.
  Trajectory gt, est;
  const double extra_rad = 0.2 * M_PI / 180;
  for (int i = 0; i < 50; ++i) {
    gt.entries.push_back({i / 30.0, Yaw(0.05 * i, {1, 1, 1})});
    est.entries.push_back({i / 30.0, Yaw((0.05 + extra_rad) * i, {1, 1, 1})});
  }
  StatusOr<RpeResult> rpe = ComputeRpe(gt, est);
  ASSERT_TRUE(rpe.ok());
  EXPECT_NEAR(rpe->rotation_rmse_deg, 0.2, 1e-6);
  EXPECT_NEAR(rpe->translation_rmse_m, 0.0, 1e-9);
  RpeOptions five;
  five.delta_frames = 5;
  rpe = ComputeRpe(gt, est, five);
  ASSERT_TRUE(rpe.ok());
  EXPECT_EQ(rpe->num_pairs, 45u);
  EXPECT_NEAR(rpe->rotation_mean_deg, 1.0, 1e-6);
}

TEST(RpeTest, BadInputIsAnError) {
  const Trajectory gt = Circle(10);
  RpeOptions bad;
  bad.delta_frames = 0;
  EXPECT_FALSE(ComputeRpe(gt, gt, bad).ok());
  RpeOptions far;
  far.delta_frames = 10;  // no pair 10 frames apart in 10 frames
  StatusOr<RpeResult> r = ComputeRpe(gt, gt, far);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("10 frame(s) apart"), std::string::npos);
  EXPECT_FALSE(ComputeRpe(Trajectory(), gt).ok());
  AteOptions bad_ate;
  bad_ate.max_time_difference_s = 0;
  EXPECT_FALSE(ComputeAte(gt, gt, bad_ate).ok());
  // Collinear positions leave the rotation about the line free.
  Trajectory line;
  for (int i = 0; i < 5; ++i)
    line.entries.push_back({i * 1.0, Yaw(0, {1.0 * i, 0, 0})});
  EXPECT_FALSE(ComputeAte(line, line).ok());
}

}  // namespace
}  // namespace rir
