#include "plugins/recognition/pipeline/guided_match.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace rir::recognition {
namespace {

cv::Mat RandomDescriptors(int rows, std::mt19937* rng) {
  cv::Mat d(rows, 128, CV_8U);
  std::uniform_int_distribution<int> u(0, 255);
  for (int i = 0; i < rows; ++i) {
    for (int k = 0; k < 128; ++k) d.at<uint8_t>(i, k) = u(*rng);
  }
  return d;
}

// A keypoint whose twin (the same descriptor) stands 2 m away: a global
// ratio test finds it ambiguous; guided by the prediction it matches the
// near one. A reference point outside the radius is never matched, nor
// one that is not allowed.
TEST(GuidedMatch, MatchesTheNearTwinAndNothingOutsideTheRadius) {
  std::mt19937 rng(7);
  const cv::Mat train = RandomDescriptors(20, &rng);
  std::vector<Eigen::Vector3d> train_world;
  for (int j = 0; j < 20; ++j) train_world.emplace_back(0.5 * j, 0, 1);
  cv::Mat twin_train = train.clone();
  train.row(0).copyTo(twin_train.row(4));  // row 4 (2 m away) = row 0
  cv::Mat query(3, 128, CV_8U);
  train.row(0).copyTo(query.row(0));   // near train 0
  train.row(10).copyTo(query.row(1));  // train 10, predicted 1 m off it
  train.row(12).copyTo(query.row(2));
  const std::vector<Eigen::Vector3d> query_world = {
      {0.02, 0, 1}, {5.0, 1.0, 1}, {6.0, 0, 1}};
  GuidedMatchOptions o;
  o.radius_m = 0.3;
  const std::vector<cv::DMatch> m =
      GuidedMatch(query, query_world, twin_train, train_world, {}, o);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].queryIdx, 0);
  EXPECT_EQ(m[0].trainIdx, 0);
  EXPECT_FLOAT_EQ(m[0].distance, 0.0f);
  EXPECT_EQ(m[1].queryIdx, 2);
  EXPECT_EQ(m[1].trainIdx, 12);

  std::vector<uint8_t> allowed(20, 1);
  allowed[12] = 0;
  EXPECT_EQ(GuidedMatch(query, query_world, twin_train, train_world, allowed, o)
                .size(),
            1u);
}

// The definition, by brute force over every pair: nearest and second
// nearest reference within the radius (first index on ties), ratio test,
// mutual check.
std::vector<cv::DMatch> Reference(const cv::Mat& query,
                                  const std::vector<Eigen::Vector3d>& qw,
                                  const cv::Mat& train,
                                  const std::vector<Eigen::Vector3d>& tw,
                                  const std::vector<uint8_t>& allowed,
                                  const GuidedMatchOptions& o) {
  const float inf = std::numeric_limits<float>::infinity();
  const auto dist = [&](int i, int j) {
    return static_cast<float>(
        cv::norm(query.row(i), train.row(j), cv::NORM_L2));
  };
  const auto near = [&](int i, int j) {
    return (allowed.empty() || allowed[static_cast<size_t>(j)]) &&
           (tw[static_cast<size_t>(j)] - qw[static_cast<size_t>(i)])
                   .squaredNorm() <= o.radius_m * o.radius_m;
  };
  std::vector<cv::DMatch> out;
  for (int i = 0; i < query.rows; ++i) {
    float d0 = inf, d1 = inf;
    int j0 = -1;
    for (int j = 0; j < train.rows; ++j) {
      if (!near(i, j)) continue;
      const float d = dist(i, j);
      if (d < d0) {
        d1 = d0, d0 = d, j0 = j;
      } else if (d < d1) {
        d1 = d;
      }
    }
    if (j0 < 0) continue;
    if (std::isfinite(d1) && d0 >= o.max_ratio * d1) continue;
    float best = inf;
    int back = -1;
    for (int k = 0; k < query.rows; ++k) {
      if (!near(k, j0)) continue;
      const float d = dist(k, j0);
      if (d < best) best = d, back = k;
    }
    if (o.cross_check && back != i) continue;
    out.emplace_back(i, j0, d0);
  }
  return out;
}

// Random clouds around the origin (negative coordinates: cells below zero),
// descriptors drawn from a few prototypes with small noise (near-ties and
// exact duplicates): the guided match equals the definition exactly.
TEST(GuidedMatch, EqualsTheBruteForceDefinition) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-2.0, 2.0), jitter(-0.2, 0.2);
  const cv::Mat prototypes = RandomDescriptors(30, &rng);
  const auto draw = [&](int rows, std::vector<Eigen::Vector3d>* world) {
    cv::Mat d(rows, 128, CV_8U);
    std::uniform_int_distribution<int> proto(0, prototypes.rows - 1),
        noise(-2, 2), clean(0, 3);
    for (int i = 0; i < rows; ++i) {
      prototypes.row(proto(rng)).copyTo(d.row(i));
      if (clean(rng) != 0) {
        for (int k = 0; k < 128; ++k) {
          d.at<uint8_t>(i, k) =
              cv::saturate_cast<uint8_t>(d.at<uint8_t>(i, k) + noise(rng));
        }
      }
      world->emplace_back(pos(rng), pos(rng), pos(rng) * 0.5);
    }
    return d;
  };
  std::vector<Eigen::Vector3d> tw, qw;
  const cv::Mat train = draw(400, &tw);
  const cv::Mat query = draw(300, &qw);
  for (size_t i = 0; i < qw.size(); i += 2) {  // half predicted near a point
    qw[i] = tw[i] + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
  }
  std::vector<uint8_t> allowed(tw.size(), 1);
  for (size_t j = 0; j < allowed.size(); j += 7) allowed[j] = 0;
  for (const double radius : {0.05, 0.3, 1.0, 10.0}) {
    for (const bool use_allowed : {false, true}) {
      GuidedMatchOptions o;
      o.radius_m = radius;
      const std::vector<uint8_t>& a =
          use_allowed ? allowed : std::vector<uint8_t>{};
      const std::vector<cv::DMatch> got =
          GuidedMatch(query, qw, train, tw, a, o);
      const std::vector<cv::DMatch> want =
          Reference(query, qw, train, tw, a, o);
      ASSERT_EQ(got.size(), want.size()) << "radius " << radius;
      for (size_t k = 0; k < got.size(); ++k) {
        EXPECT_EQ(got[k].queryIdx, want[k].queryIdx);
        EXPECT_EQ(got[k].trainIdx, want[k].trainIdx);
        EXPECT_NEAR(got[k].distance, want[k].distance, 1e-3);
      }
      if (radius == 0.3 && !use_allowed) EXPECT_GT(got.size(), 20u);
    }
  }
}

}  // namespace
}  // namespace rir::recognition
