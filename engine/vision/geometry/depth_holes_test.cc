#include "engine/vision/geometry/depth_holes.h"

#include <gtest/gtest.h>

namespace rir {
namespace {

// A plane sampled one pixel in four (APC's registered depth) becomes dense
// inside, with the depth of the plane.
TEST(FillOnePixelDepthHoles, MakesAGridSampledPlaneDense) {
  cv::Mat depth = cv::Mat::zeros(40, 60, CV_32FC1);
  for (int v = 0; v < depth.rows; v += 2) {
    for (int u = 0; u < depth.cols; u += 2) {
      depth.at<float>(v, u) = 1.0f + 0.001f * u;  // a slanted plane
    }
  }
  int filled = 0;
  const cv::Mat out = FillOnePixelDepthHoles(depth, 0.03, &filled);
  EXPECT_GT(filled, 0);
  for (int v = 1; v + 1 < depth.rows - 1; ++v) {
    for (int u = 1; u + 1 < depth.cols - 1; ++u) {
      ASSERT_GT(out.at<float>(v, u), 0.0f) << u << "," << v;
      EXPECT_NEAR(out.at<float>(v, u), 1.0f + 0.001f * u, 1e-5f);
    }
  }
  // Valid pixels keep their depth exactly.
  EXPECT_EQ(out.at<float>(10, 10), depth.at<float>(10, 10));
}

// A hole between two surfaces at different depths, a two-pixel hole and a
// pixel at a silhouette stay open.
TEST(FillOnePixelDepthHoles, NeverBridgesADepthEdgeOrAWideHole) {
  cv::Mat depth(5, 8, CV_32FC1, cv::Scalar(1.0f));
  depth.col(4).setTo(0.0f);
  depth.colRange(5, 8).setTo(2.0f);  // far surface right of the hole
  cv::Mat out = FillOnePixelDepthHoles(depth);
  for (int v = 0; v < 5; ++v) EXPECT_EQ(out.at<float>(v, 4), 0.0f) << v;

  cv::Mat wide(5, 8, CV_32FC1, cv::Scalar(1.0f));
  wide.colRange(3, 5).setTo(0.0f);
  out = FillOnePixelDepthHoles(wide);
  for (int v = 0; v < 5; ++v) {
    EXPECT_EQ(out.at<float>(v, 3), 0.0f);
    EXPECT_EQ(out.at<float>(v, 4), 0.0f);
  }

  cv::Mat edge = cv::Mat::zeros(5, 8, CV_32FC1);
  edge.colRange(0, 4).setTo(1.0f);  // the surface ends at column 3
  out = FillOnePixelDepthHoles(edge);
  EXPECT_EQ(cv::countNonZero(out), cv::countNonZero(edge));
}

}  // namespace
}  // namespace rir
