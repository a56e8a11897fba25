#include "plugins/recognition/pipeline/guided_match.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace rir::recognition
