#include "engine/vision/features/pairwise_alignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <random>

#include "engine/vision/io/dataset.h"

namespace rir {
namespace {

Rigid3d KnownTransform() {
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(
                     0.4, Eigen::Vector3d(0.2, 1.0, -0.3).normalized())),
                 Eigen::Vector3d(0.3, -0.1, 0.25));
}

// Features of two views of one scene: b sees the points of a through
// b_from_a with 2 mm noise; `outlier_fraction` of b's points are replaced by
// random ones (wrong depth / wrong match), descriptors still match.
void MakeSyntheticPair(double outlier_fraction, LiftedFeatures* a,
                       LiftedFeatures* b, std::vector<bool>* is_outlier) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.002);
  const int n = 300;
  const Rigid3d b_from_a = KnownTransform().Inverse();
  a->descriptors = cv::Mat(n, 128, CV_32F);
  cv::randu(a->descriptors, 0.0f, 100.0f);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  b->descriptors = cv::Mat(n, 128, CV_32F);
  b->points_camera.resize(n);
  is_outlier->assign(n, false);
  for (int i = 0; i < n; ++i) {
    a->points_camera.emplace_back(u(rng), u(rng), 2.0 + u(rng));
  }
  for (int i = 0; i < n; ++i) {
    const int j = order[i];  // a's point i is b's point j
    a->descriptors.row(i).copyTo(b->descriptors.row(j));
    b->descriptors.at<float>(j, 0) += 0.5f;
    Eigen::Vector3d p = b_from_a * a->points_camera[i] +
                        Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i < outlier_fraction * n) {
      p = Eigen::Vector3d(u(rng), u(rng), 2.0 + u(rng));
      (*is_outlier)[i] = true;
    }
    b->points_camera[j] = p;
  }
}

TEST(PairwiseAlignmentTest, DefaultOptionsAreValid) {
  EXPECT_TRUE(PairwiseOptions().Check().ok());
}

TEST(PairwiseAlignmentTest, RecoversKnownTransformWithHalfOutliers) {
  LiftedFeatures a, b;
  std::vector<bool> is_outlier;
  MakeSyntheticPair(0.5, &a, &b, &is_outlier);
  auto result = AlignPair(a, b);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_TRUE(result->success) << result->failure;
  EXPECT_EQ(result->num_matches, 300);
  const Rigid3d truth = KnownTransform();
  EXPECT_LT((result->a_from_b.translation - truth.translation).norm(), 0.002);
  EXPECT_LT(RotationDistanceDeg(result->a_from_b, truth), 0.1);
  EXPECT_LT(result->rmse_m, 0.006);
  // The inliers are the true correspondences (an outlier may by chance land
  // within 3 cm of its match; allow a couple).
  int wrong = 0;
  for (const auto& [ia, ib] : result->inliers) wrong += is_outlier[ia];
  EXPECT_LE(wrong, 2);
  EXPECT_GE(result->num_inliers(), 145);
}

TEST(PairwiseAlignmentTest, AllOutliersIsRejectedNotAnError) {
  LiftedFeatures a, b;
  std::vector<bool> is_outlier;
  MakeSyntheticPair(1.0, &a, &b, &is_outlier);
  auto result = AlignPair(a, b);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_FALSE(result->success);
  EXPECT_FALSE(result->failure.empty());
}

TEST(PairwiseAlignmentTest, CollinearInliersAreDegenerate) {
  std::vector<Eigen::Vector3d> pa, pb;
  for (int i = 0; i < 50; ++i) {
    pa.emplace_back(0.02 * i, 0.0, 2.0);
    pb.push_back(KnownTransform().Inverse() * pa.back());
  }
  const PairwiseAlignment r = AlignCorrespondences(pa, pb, PairwiseOptions());
  EXPECT_FALSE(r.success);
}

TEST(PairwiseAlignmentTest, MalformedFeaturesAreAnError) {
  LiftedFeatures a, b;
  a.descriptors = cv::Mat::zeros(5, 128, CV_32F);
  a.points_camera.resize(4);
  b = a;
  auto result = AlignPair(a, b);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("descriptor rows"),
            std::string::npos);
  PairwiseOptions bad;
  bad.min_inliers = 2;
  EXPECT_FALSE(bad.Check().ok());
}

// Correspondences with a depth camera's noise: along each viewing ray the
// Kinect-class sigma (1.2 mm at 0.4 m, growing with z^2), across it 1 px at
// 585 px. Points 0.5-4 m away, so the near ones are far more precise.
void MakeRayNoisePairs(int seed, std::vector<Eigen::Vector3d>* pa,
                       std::vector<Eigen::Vector3d>* pb) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.6, 0.6), z(0.5, 4.0);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Rigid3d b_from_a = KnownTransform().Inverse();
  auto noisy = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d ray = p.normalized();
    const double axial = 0.0012 + 0.0019 * (p.z() - 0.4) * (p.z() - 0.4);
    Eigen::Vector3d across(unit(rng), unit(rng), unit(rng));
    across -= across.dot(ray) * ray;
    return p + axial * unit(rng) * ray + p.norm() / 585.0 * across;
  };
  for (int i = 0; i < 200; ++i) {
    const double depth = z(rng);
    const Eigen::Vector3d p_a(u(rng) * depth, u(rng) * depth, depth);
    const Eigen::Vector3d p_b = b_from_a * p_a;
    if (p_b.z() < 0.3) continue;
    pa->push_back(noisy(p_a));
    pb->push_back(noisy(p_b));
  }
}

TEST(PairwiseAlignmentTest, AnisotropicRefinementBeatsIsotropicOnRayNoise) {
  // Over 20 random scenes the refinement that knows the noise is along the
  // rays gives the smaller total error of the recovered transform.
  const Rigid3d truth = KnownTransform();
  PairwiseOptions isotropic, anisotropic;
  isotropic.anisotropic_refine = false;
  double error_iso_m = 0, error_aniso_m = 0;
  for (int seed = 0; seed < 20; ++seed) {
    std::vector<Eigen::Vector3d> pa, pb;
    MakeRayNoisePairs(seed, &pa, &pb);
    const PairwiseAlignment iso = AlignCorrespondences(pa, pb, isotropic);
    const PairwiseAlignment aniso = AlignCorrespondences(pa, pb, anisotropic);
    ASSERT_TRUE(iso.success) << iso.failure;
    ASSERT_TRUE(aniso.success) << aniso.failure;
    // Translation error plus the rotation error's effect at 2 m.
    auto error = [&](const Rigid3d& x) {
      return (x.translation - truth.translation).norm() +
             2.0 * RotationDistanceDeg(x, truth) * M_PI / 180.0;
    };
    error_iso_m += error(iso.a_from_b);
    error_aniso_m += error(aniso.a_from_b);
  }
  RecordProperty("mean_error_isotropic_mm", std::to_string(error_iso_m * 50));
  RecordProperty("mean_error_anisotropic_mm",
                 std::to_string(error_aniso_m * 50));
  EXPECT_LT(error_aniso_m, 0.8 * error_iso_m);
}

TEST(PairwiseAlignmentTest, RealSevenScenesPairsAgreeWithGroundTruth) {
  const char* data = std::getenv("RIR_DATA_DIR");
  const std::string path =
      std::string(data ? data : "") + "/7scenes-redkitchen-a";
  if (!data || !std::filesystem::exists(path)) {
    GTEST_SKIP() << "real data not found at " << path << " (set RIR_DATA_DIR)";
  }
  auto reader = OpenDataset(path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  const Camera& camera = (*reader)->rig().cameras[0];
  auto features = [&](int64_t i, Rigid3d* world_from_camera) {
    auto frame = (*reader)->ReadFrame(i);
    EXPECT_TRUE(frame.ok()) << frame.status();
    *world_from_camera = *frame->world_from_base;
    const RgbdImage& im = frame->images[0];
    auto f = ExtractLiftedSift(camera, im.color, im.depth);
    EXPECT_TRUE(f.ok()) << f.status();
    return *f;
  };
  for (auto [i, j] : std::vector<std::pair<int, int>>{
           {0, 1}, {10, 11}, {20, 23}, {30, 35}, {40, 49}}) {
    Rigid3d world_from_a, world_from_b;
    const LiftedFeatures fa = features(i, &world_from_a);
    const LiftedFeatures fb = features(j, &world_from_b);
    auto result = AlignPair(fa, fb);
    ASSERT_TRUE(result.ok()) << result.status();
    ASSERT_TRUE(result->success)
        << "pair " << i << "-" << j << ": " << result->failure;
    const Rigid3d truth = world_from_a.Inverse() * world_from_b;
    EXPECT_LT((result->a_from_b.translation - truth.translation).norm(), 0.01)
        << "pair " << i << "-" << j;
    EXPECT_LT(RotationDistanceDeg(result->a_from_b, truth), 0.5)
        << "pair " << i << "-" << j;
  }
}

}  // namespace
}  // namespace rir
