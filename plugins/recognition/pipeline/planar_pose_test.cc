#include "plugins/recognition/pipeline/planar_pose.h"

#include <gtest/gtest.h>

#include <random>

namespace rir::recognition {
namespace {

Rigid3d Planar(double x, double y, double yaw, double z) {
  return Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(x, y, z));
}

TEST(PlanarPose, RecoversPoseFromNoisyCorrespondencesWithOutliers) {
  const Rigid3d truth = Planar(1.3, -0.7, 0.9, 0.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<Eigen::Vector3d> b, w;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.5 + 0.3 * u(rng));
    b.push_back(p);
    Eigen::Vector3d q = truth * p;
    if (i % 3 == 0) {
      q += Eigen::Vector3d(u(rng), u(rng), u(rng));  // a third are outliers
    } else {
      q += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    w.push_back(q);
  }
  RansacOptions o;
  o.max_error = 0.02;
  o.min_inlier_ratio = 0.2;
  const BasePoseRansacResult r = EstimatePlanarPoseRansac(b, w, 0.0, o);
  ASSERT_TRUE(r.success);
  EXPECT_NEAR((r.world_from_base.translation - truth.translation).norm(), 0.0,
              0.002);
  EXPECT_NEAR(YawOf(r.world_from_base), 0.9, 0.002);
  EXPECT_GE(r.num_inliers, 125);
  EXPECT_LE(r.num_inliers, 140);
  EXPECT_LT(r.rmse_m, 0.01);
}

TEST(PlanarPose, HeightIsFixedAndDegenerateSamplesGiveNoModel) {
  std::vector<Eigen::Vector3d> b = {{0, 0, 1}, {0.01, 0, 1}};
  std::vector<Eigen::Vector3d> w = {{0, 0, 1}, {0.01, 0, 1}};
  std::vector<Rigid3d> models;
  PlanarPoseEstimator(0.0).Estimate(b, w, &models);
  EXPECT_TRUE(models.empty());  // 1 cm apart: no yaw
  Rigid3d fit;
  ASSERT_TRUE(FitPlanarPose({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
                            {{2, 0, 5}, {2, 1, 5}, {1, 0, 5}}, 0.25, &fit));
  EXPECT_NEAR(fit.translation.z(), 0.25, 1e-12);
  EXPECT_NEAR(YawOf(fit), M_PI / 2, 1e-9);
  EXPECT_NEAR(fit.translation.x(), 2.0, 1e-9);
}

// motion: rigid recovers a full 6-DoF pose (a tilted, lifted camera) that
// the planar fit cannot, and AllowedPart keeps it whole.
TEST(BasePose, RigidMotionRecoversASixDofPose) {
  const Rigid3d truth(Eigen::Quaterniond(Eigen::AngleAxisd(
                          0.4, Eigen::Vector3d(1, 2, 3).normalized())),
                      Eigen::Vector3d(0.3, -1.2, 1.15));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<Eigen::Vector3d> b, w;
  for (int i = 0; i < 150; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), 1.0 + 0.5 * u(rng));
    b.push_back(p);
    Eigen::Vector3d q = truth * p;
    q += i % 4 == 0 ? Eigen::Vector3d(u(rng), u(rng), u(rng))
                    : Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    w.push_back(q);
  }
  RansacOptions o;
  o.max_error = 0.02;
  o.min_inlier_ratio = 0.2;
  const BasePoseRansacResult rigid =
      EstimateBasePoseRansac(BaseMotion::kRigid, b, w, 0.0, o);
  ASSERT_TRUE(rigid.success);
  EXPECT_LT((rigid.world_from_base.translation - truth.translation).norm(),
            0.003);
  EXPECT_LT(RotationDistanceDeg(rigid.world_from_base, truth), 0.3);
  EXPECT_GE(rigid.num_inliers, 105);
  EXPECT_LT(rigid.rmse_m, 0.01);
  const BasePoseRansacResult planar =
      EstimateBasePoseRansac(BaseMotion::kPlanar, b, w, 1.15, o);
  EXPECT_LT(planar.num_inliers, rigid.num_inliers / 2);
  const Rigid3d kept = AllowedPart(BaseMotion::kRigid, truth, 0.0);
  EXPECT_EQ(kept.translation, truth.translation);
  EXPECT_NEAR(AllowedPart(BaseMotion::kPlanar, truth, 0.5).translation.z(), 0.5,
              1e-12);
}

}  // namespace
}  // namespace rir::recognition
