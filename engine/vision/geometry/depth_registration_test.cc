#include "engine/vision/geometry/depth_registration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/vision/camera_model.h"

namespace rir {
namespace {

// Kinect v1 style pair: depth camera 585 px, colour camera 525 px, 2.5 cm
// apart along x (as the frame-folder reader assumes for raw 7-Scenes).
struct Pair {
  Camera depth, color;
  Rigid3d color_from_depth;
};

Pair KinectPair() {
  Pair p;
  p.depth.fx = p.depth.fy = 585;
  p.depth.cx = 320;
  p.depth.cy = 240;
  p.color.fx = p.color.fy = 525;
  p.color.cx = 320;
  p.color.cy = 240;
  p.color_from_depth = Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(-0.025, 0.003, 0));
  return p;
}

// Depth (z along each pixel's ray) of the plane n . x = d in a camera.
float PlaneDepth(const Camera& c, double u, double v, const Eigen::Vector3d& n,
                 double d) {
  const Eigen::Vector3d ray = BackProject(c, u, v, 1.0);
  return static_cast<float>(d / n.dot(ray));
}

TEST(DepthRegistrationTest, SlantedPlaneLandsOnTheColourRays) {
  const Pair p = KinectPair();
  // A plane slanted by ~30 degrees, 1.5 m in front of the depth camera.
  const Eigen::Vector3d n_d = Eigen::Vector3d(0.5, 0.1, 1.0).normalized();
  const double d_d = 1.5 * n_d.z();
  cv::Mat depth(480, 640, CV_32FC1);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u)
      depth.at<float>(v, u) = PlaneDepth(p.depth, u, v, n_d, d_d);
  auto reg = RegisterDepthToColor(p.depth, depth, p.color, p.color_from_depth);
  ASSERT_TRUE(reg.ok()) << reg.status();
  // The same plane in the colour frame: n_c = R n_d, d_c = d_d + n_c . t.
  const Eigen::Vector3d n_c = p.color_from_depth.rotation * n_d;
  const double d_c = d_d + n_c.dot(p.color_from_depth.translation);
  int checked = 0, valid = 0;
  double max_err_m = 0;
  // Inside the part of the colour view that the depth camera also sees.
  for (int v = 40; v < 440; v += 7) {
    for (int u = 70; u < 570; u += 7) {
      ++checked;
      const float z = reg->at<float>(v, u);
      if (z <= 0) continue;
      ++valid;
      max_err_m = std::max(
          max_err_m, static_cast<double>(
                         std::abs(z - PlaneDepth(p.color, u, v, n_c, d_c))));
    }
  }
  // The colour camera's wider view is fully covered by depth in the middle;
  // splatting to 2x2 leaves no holes on a smooth surface.
  EXPECT_EQ(valid, checked);
  // A pixel takes the depth of a splat up to one colour pixel away: on this
  // plane that is at most ~1.5 m * tan(30 deg) / 525 px ~ 2 mm of depth.
  EXPECT_LT(max_err_m, 0.004);
  // Reading the same pixel without registration is off by centimetres.
  double unregistered_err_m = 0;
  for (int u = 40; u < 600; u += 7) {
    unregistered_err_m = std::max(
        unregistered_err_m,
        static_cast<double>(std::abs(depth.at<float>(240, u) -
                                     PlaneDepth(p.color, u, 240, n_c, d_c))));
  }
  EXPECT_GT(unregistered_err_m, 0.05);
}

TEST(DepthRegistrationTest, NearerSurfaceWinsAndInvalidStaysInvalid) {
  Pair p = KinectPair();
  p.color_from_depth =
      Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-0.025, 0, 0));
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(2.0f));
  // A box at 0.6 m in the middle, and a hole at the top left.
  depth(cv::Rect(280, 200, 80, 80)).setTo(0.6f);
  depth(cv::Rect(0, 0, 100, 100)).setTo(0.0f);
  auto reg = RegisterDepthToColor(p.depth, depth, p.color, p.color_from_depth);
  ASSERT_TRUE(reg.ok()) << reg.status();
  // The box's centre ray in the colour camera: x = -0.025 m at z = 0.6 m.
  const int u_box = static_cast<int>(std::lround(525 * -0.025 / 0.6 + 320));
  EXPECT_FLOAT_EQ(reg->at<float>(240, u_box), 0.6f);
  // The background beside the box (occluded part shifted less) is 2 m.
  EXPECT_FLOAT_EQ(reg->at<float>(240, u_box + 60), 2.0f);
  // No depth pixel maps to the colour image's top-left corner region.
  EXPECT_EQ(reg->at<float>(30, 30), 0.0f);
}

TEST(DepthRegistrationTest, WrongSizeIsAnErrorNamingTheCamera) {
  const Pair p = KinectPair();
  cv::Mat small(240, 320, CV_32FC1, cv::Scalar(1.0f));
  auto reg = RegisterDepthToColor(p.depth, small, p.color, p.color_from_depth);
  ASSERT_FALSE(reg.ok());
  EXPECT_NE(reg.status().message().find("320x240"), std::string::npos);
  EXPECT_NE(reg.status().message().find("640x480"), std::string::npos);
}

}  // namespace
}  // namespace rir
