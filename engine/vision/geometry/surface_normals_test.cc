#include "engine/vision/geometry/surface_normals.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rir {
namespace {

Camera SmallCamera() {
  Camera c;
  c.width = 320, c.height = 240;
  c.fx = c.fy = 285.15, c.cx = 159.5, c.cy = 119.5;
  return c;
}

// Depth of the plane n . X = offset along each pixel's ray, rounded to whole
// millimetres as depth PNGs store it.
cv::Mat PlaneDepth(const Camera& c, const Eigen::Vector3d& n, double offset) {
  cv::Mat depth(c.height, c.width, CV_32FC1, cv::Scalar(0.0f));
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3d ray((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
      const double z = offset / n.dot(ray);
      if (z > 0.0) depth.at<float>(v, u) = std::round(z * 1000.0) / 1000.0;
    }
  }
  return depth;
}

double AngleDeg(const cv::Vec3f& a, const Eigen::Vector3d& b) {
  const double c = (a[0] * b.x() + a[1] * b.y() + a[2] * b.z()) / b.norm();
  return std::acos(std::min(1.0, std::max(-1.0, c))) * 180.0 / M_PI;
}

// A wall half a metre away, turned 40 degrees, in millimetre depth: every
// pixel's normal within 8 degrees of the truth, 2 on average, and facing
// the camera (a two-pixel difference of the raw depth is off by about 15
// degrees there).
TEST(SurfaceNormals, NearPlaneInMillimetreDepthFacesTheCamera) {
  const Camera c = SmallCamera();
  const double a = 40.0 * M_PI / 180.0;
  const Eigen::Vector3d n(std::sin(a), 0.0, -std::cos(a));  // towards camera
  const cv::Mat depth = PlaneDepth(c, n, -0.5);
  const cv::Mat normals = SurfaceNormals(c, depth);
  ASSERT_EQ(normals.type(), CV_32FC3);
  ASSERT_EQ(normals.size(), depth.size());
  double worst = 0.0, sum = 0.0;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const cv::Vec3f m = normals.at<cv::Vec3f>(v, u);
      ASSERT_GT(cv::norm(m), 0.99) << u << "," << v;
      worst = std::max(worst, AngleDeg(m, n));
      sum += AngleDeg(m, n);
    }
  }
  EXPECT_LT(worst, 8.0);
  EXPECT_LT(sum / (c.width * c.height), 2.0);
}

// Two planes meeting at a step (a box in front of a wall): no pixel gets a
// normal tilted towards the other surface's, and pixels without depth get
// none.
TEST(SurfaceNormals, EdgesAndHolesNeverMixSurfaces) {
  const Camera c = SmallCamera();
  const Eigen::Vector3d front(0.0, 0.0, -1.0);
  cv::Mat depth = PlaneDepth(c, front, -2.0);
  depth.colRange(160, 320).setTo(1.2f);  // the box's face, 0.8 m nearer
  depth(cv::Rect(40, 40, 10, 10)).setTo(0.0f);
  const cv::Mat normals = SurfaceNormals(c, depth);
  int with_normal = 0;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const cv::Vec3f m = normals.at<cv::Vec3f>(v, u);
      if (depth.at<float>(v, u) == 0.0f) {
        EXPECT_EQ(cv::norm(m), 0.0) << u << "," << v;
        continue;
      }
      if (cv::norm(m) == 0.0) continue;
      ++with_normal;
      EXPECT_LT(AngleDeg(m, front), 2.0) << u << "," << v;
    }
  }
  // Everything but the hole, its rim and the pixels whose box straddles
  // the step has a normal (one-sided next to them).
  EXPECT_GE(with_normal, c.width * c.height - 100 - 4 * 44 - 4 * c.height);
}

}  // namespace
}  // namespace rir
