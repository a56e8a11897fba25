#include "engine/vision/geometry/rigid3_estimator.h"

#include <gtest/gtest.h>

#include <random>

namespace rir {
namespace {

const Rigid3d kDstFromSrc(Eigen::Quaterniond(Eigen::AngleAxisd(
                              0.7, Eigen::Vector3d(1, -2, 0.5).normalized())),
                          Eigen::Vector3d(0.4, -1.2, 2.5));

struct Correspondences {
  std::vector<Eigen::Vector3d> src, dst;
  std::vector<char> is_inlier;
};

// Points in a 4 m room; inliers map by kDstFromSrc (plus optional Gaussian
// noise), outliers are unrelated points of the same room. Inliers and
// outliers are interleaved so the mask check is not about order.
Correspondences MakeCorrespondences(int n, double outlier_ratio, double noise_m,
                                    uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(-2.0, 2.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_m > 0 ? noise_m : 1.0);
  Correspondences c;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(coord(rng), coord(rng), coord(rng));
    const bool inlier = unit(rng) >= outlier_ratio;
    Eigen::Vector3d q;
    if (inlier) {
      q = kDstFromSrc * p;
      if (noise_m > 0) q += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    } else {
      // Far from its true image, so that the mask is unambiguous.
      do {
        q = kDstFromSrc * Eigen::Vector3d(coord(rng), coord(rng), coord(rng));
      } while ((q - kDstFromSrc * p).norm() < 0.2);
    }
    c.src.push_back(p);
    c.dst.push_back(q);
    c.is_inlier.push_back(inlier ? 1 : 0);
  }
  return c;
}

TEST(FitRigid3dTest, ExactOnThreePoints) {
  const std::vector<Eigen::Vector3d> src = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0.5}};
  std::vector<Eigen::Vector3d> dst;
  for (const auto& p : src) dst.push_back(kDstFromSrc * p);
  Rigid3d fit;
  ASSERT_TRUE(FitRigid3d(src, dst, &fit));
  EXPECT_LT(RotationDistanceDeg(fit, kDstFromSrc), 1e-8);
  EXPECT_LT((fit.translation - kDstFromSrc.translation).norm(), 1e-12);
}

TEST(FitRigid3dTest, RejectsCollinearAndTooFewPoints) {
  Rigid3d fit;
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  EXPECT_FALSE(FitRigid3d(line, line, &fit));
  EXPECT_FALSE(
      FitRigid3d({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}, &fit));
  std::vector<Eigen::Vector3d> models_src = {
      {0, 0, 0}, {1e-4, 0, 0}, {0, 1e-4, 0}};
  std::vector<Rigid3d> models;
  Rigid3Estimator().Estimate(models_src, models_src, &models);
  EXPECT_TRUE(models.empty()) << "a 0.1 mm triangle is degenerate";
}

TEST(FitRigid3dTest, NeverReturnsAReflection) {
  // A mirrored point set: the best proper rotation, not a reflection.
  const std::vector<Eigen::Vector3d> src = {
      {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  std::vector<Eigen::Vector3d> dst;
  for (const auto& p : src) dst.emplace_back(-p.x(), p.y(), p.z());
  Rigid3d fit;
  ASSERT_TRUE(FitRigid3d(src, dst, &fit));
  EXPECT_NEAR(fit.rotation.toRotationMatrix().determinant(), 1.0, 1e-12);
}

TEST(EstimateRigid3dRansacTest, RecoversTransformWithHalfOutliers) {
  const Correspondences c = MakeCorrespondences(1000, 0.5, 0.0, 11);
  RansacOptions options;
  options.max_error = 0.01;
  const Rigid3dRansacResult result =
      EstimateRigid3dRansac(c.src, c.dst, options);
  ASSERT_TRUE(result.report.success);
  EXPECT_LT(RotationDistanceDeg(result.dst_from_src, kDstFromSrc), 0.1);
  EXPECT_LT((result.dst_from_src.translation - kDstFromSrc.translation).norm(),
            1e-3);
  EXPECT_EQ(result.report.inlier_mask, c.is_inlier);
  size_t expected_inliers = 0;
  for (char b : c.is_inlier) expected_inliers += b;
  EXPECT_EQ(result.report.support.num_inliers, expected_inliers);
  EXPECT_GT(result.report.num_trials, 0);
}

TEST(EstimateRigid3dRansacTest, RefinementAveragesNoise) {
  // 3 mm noise: a minimal sample is off by millimetres; least squares on
  // ~400 inliers brings the error far below the noise.
  const Correspondences c = MakeCorrespondences(800, 0.5, 0.003, 12);
  RansacOptions options;
  options.max_error = 0.015;
  const Rigid3dRansacResult result =
      EstimateRigid3dRansac(c.src, c.dst, options);
  ASSERT_TRUE(result.report.success);
  EXPECT_LT(RotationDistanceDeg(result.dst_from_src, kDstFromSrc), 0.05);
  EXPECT_LT((result.dst_from_src.translation - kDstFromSrc.translation).norm(),
            1e-3);
  size_t agree = 0;
  for (size_t i = 0; i < c.is_inlier.size(); ++i) {
    agree += result.report.inlier_mask[i] == c.is_inlier[i];
  }
  EXPECT_GE(agree, c.is_inlier.size() * 99 / 100);
}

TEST(EstimateRigid3dRansacTest, SameSeedSameResult) {
  const Correspondences c = MakeCorrespondences(300, 0.6, 0.002, 13);
  RansacOptions options;
  options.random_seed = 5;
  const auto a = EstimateRigid3dRansac(c.src, c.dst, options);
  const auto b = EstimateRigid3dRansac(c.src, c.dst, options);
  EXPECT_EQ(a.report.num_trials, b.report.num_trials);
  EXPECT_EQ(a.dst_from_src.translation, b.dst_from_src.translation);
  EXPECT_EQ(a.report.inlier_mask, b.report.inlier_mask);
}

TEST(EstimateRigid3dRansacTest, FailsOnBadInput) {
  RansacOptions options;
  EXPECT_FALSE(
      EstimateRigid3dRansac({{0, 0, 0}}, {{0, 0, 0}}, options).report.success);
  const Correspondences c = MakeCorrespondences(10, 0.0, 0.0, 14);
  std::vector<Eigen::Vector3d> shorter(c.dst.begin(), c.dst.end() - 1);
  EXPECT_FALSE(EstimateRigid3dRansac(c.src, shorter, options).report.success);
  options.max_error = -1;
  EXPECT_FALSE(EstimateRigid3dRansac(c.src, c.dst, options).report.success);
}

}  // namespace
}  // namespace rir
