#include "engine/vision/geometry/ransac.h"

#include <gtest/gtest.h>

#include <random>

namespace rir {
namespace {

// A 2D line y = a x + b through two samples: a minimal toy estimator with a
// hand-checkable model, to test the template independently of geometry.
class LineEstimator {
 public:
  using X_t = double;
  using Y_t = double;
  struct M_t {
    double a = 0, b = 0;
  };
  static constexpr int kMinNumSamples = 2;

  void Estimate(const std::vector<X_t>& x, const std::vector<Y_t>& y,
                std::vector<M_t>* models) const {
    if (x[1] == x[0]) return;
    const double a = (y[1] - y[0]) / (x[1] - x[0]);
    models->push_back({a, y[0] - a * x[0]});
  }
  void Residuals(const std::vector<X_t>& x, const std::vector<Y_t>& y,
                 const M_t& m, std::vector<double>* residuals) const {
    residuals->resize(x.size());
    for (size_t i = 0; i < x.size(); ++i) {
      const double r = y[i] - (m.a * x[i] + m.b);
      (*residuals)[i] = r * r;
    }
  }
};

struct LineData {
  std::vector<double> x, y;
  std::vector<char> is_inlier;
};

// Points on y = 2x - 1 for x in [0, 10); outliers uniform in [-50, 50].
LineData MakeLine(int num_inliers, int num_outliers, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x_dist(0, 10), y_dist(-50, 50);
  LineData data;
  for (int i = 0; i < num_inliers + num_outliers; ++i) {
    const double x = x_dist(rng);
    const bool inlier = i % (num_inliers + num_outliers) < num_inliers;
    data.x.push_back(x);
    data.y.push_back(inlier ? 2 * x - 1 : y_dist(rng));
    data.is_inlier.push_back(inlier ? 1 : 0);
  }
  return data;
}

TEST(RansacOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(RansacOptions().Check().ok());
}

TEST(RansacOptionsTest, EachViolationIsNamed) {
  RansacOptions o;
  o.max_error = -1;
  Status s = o.Check();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(),
            "Invalid RansacOptions. max_error = -1. Violated constraint: "
            "max_error > 0");
  o = RansacOptions();
  o.confidence = 1.0;
  EXPECT_NE(o.Check().message().find("confidence"), std::string::npos);
  o = RansacOptions();
  o.min_inlier_ratio = 0;
  EXPECT_NE(o.Check().message().find("min_inlier_ratio"), std::string::npos);
  o = RansacOptions();
  o.min_num_trials = 50;
  o.max_num_trials = 10;
  EXPECT_NE(o.Check().message().find("max_num_trials"), std::string::npos);
  o = RansacOptions();
  o.dyn_num_trials_multiplier = 0.5;
  EXPECT_FALSE(o.Check().ok());
}

TEST(RansacTest, NumTrialsMatchesTheFormula) {
  // log(0.01) / log(1 - 0.5^3) = 34.48 -> 35.
  EXPECT_EQ(RansacNumTrials(3, 0.5, 0.99, 1.0), 35);
  EXPECT_EQ(RansacNumTrials(3, 0.5, 0.99, 3.0), 104);
  EXPECT_EQ(RansacNumTrials(3, 1.0, 0.99, 1.0), 1);
  EXPECT_EQ(RansacNumTrials(3, 0.0, 0.99, 1.0),
            std::numeric_limits<int>::max());
}

TEST(RansacTest, FindsTheLineAndItsInliers) {
  const LineData data = MakeLine(100, 300, 1);
  RansacOptions options;
  options.max_error = 1e-6;
  options.min_inlier_ratio = 0.2;
  const Ransac<LineEstimator> ransac(options);
  const auto report = ransac.Estimate(data.x, data.y);
  ASSERT_TRUE(report.success);
  EXPECT_NEAR(report.model.a, 2.0, 1e-9);
  EXPECT_NEAR(report.model.b, -1.0, 1e-9);
  EXPECT_EQ(report.support.num_inliers, 100u);
  EXPECT_EQ(report.inlier_mask, data.is_inlier);
  // 25 % inliers: ~6.9k trials for 0.999 x 3 at worst; adaptive stops once
  // the true ratio is seen, so fewer than the cap for min_inlier_ratio.
  EXPECT_LE(report.num_trials,
            RansacNumTrials(2, 0.25, options.confidence, 3.0));
  EXPECT_LT(report.num_trials, options.max_num_trials);
}

TEST(RansacTest, DeterministicGivenASeed) {
  const LineData data = MakeLine(30, 70, 2);
  RansacOptions options;
  options.max_error = 1e-6;
  options.random_seed = 42;
  const auto a = Ransac<LineEstimator>(options).Estimate(data.x, data.y);
  const auto b = Ransac<LineEstimator>(options).Estimate(data.x, data.y);
  EXPECT_EQ(a.num_trials, b.num_trials);
  EXPECT_EQ(a.model.a, b.model.a);
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
}

TEST(RansacTest, RespectsTrialBounds) {
  const LineData data = MakeLine(50, 50, 3);
  RansacOptions options;
  options.max_error = 1e-6;
  options.min_num_trials = 500;
  options.max_num_trials = 500;
  const auto report = Ransac<LineEstimator>(options).Estimate(data.x, data.y);
  EXPECT_EQ(report.num_trials, 500);
  options.min_num_trials = 0;
  options.max_num_trials = 1;
  EXPECT_EQ(Ransac<LineEstimator>(options).Estimate(data.x, data.y).num_trials,
            1);
}

TEST(RansacTest, FailsCleanlyOnTooFewOrMismatchedData) {
  RansacOptions options;
  const Ransac<LineEstimator> ransac(options);
  EXPECT_FALSE(ransac.Estimate({1.0}, {1.0}).success);
  EXPECT_FALSE(ransac.Estimate({1.0, 2.0, 3.0}, {1.0, 2.0}).success);
  options.max_error = 0;  // invalid
  EXPECT_FALSE(
      Ransac<LineEstimator>(options).Estimate({1, 2, 3}, {1, 2, 3}).success);
}

}  // namespace
}  // namespace rir
