#include "engine/vision/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rir {
namespace {

Camera TestCamera() {
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 585.0;
  camera.fy = 580.0;
  camera.cx = 320.0;
  camera.cy = 241.5;
  return camera;
}

// Depth (z) of the plane n . p + offset = 0 seen through pixel (u, v).
cv::Mat RenderPlane(const Camera& camera, const Eigen::Vector3d& n,
                    double offset) {
  cv::Mat depth(camera.height, camera.width, CV_32FC1);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d ray = BackProject(camera, u, v, 1.0);
      depth.at<float>(v, u) = static_cast<float>(-offset / n.dot(ray));
    }
  }
  return depth;
}

TEST(CameraModelTest, ProjectBackProjectRoundTrip) {
  const Camera camera = TestCamera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u_dist(0, camera.width - 1);
  std::uniform_real_distribution<double> v_dist(0, camera.height - 1);
  std::uniform_real_distribution<double> d_dist(0.3, 8.0);
  for (int i = 0; i < 1000; ++i) {
    const double u = u_dist(rng), v = v_dist(rng), d = d_dist(rng);
    const Eigen::Vector3d p = BackProject(camera, u, v, d);
    EXPECT_DOUBLE_EQ(p.z(), d);
    Eigen::Vector2d uv;
    ASSERT_TRUE(Project(camera, p, &uv));
    EXPECT_NEAR(uv.x(), u, 1e-9);
    EXPECT_NEAR(uv.y(), v, 1e-9);
    EXPECT_TRUE(IsInImage(camera, uv));
  }
}

TEST(CameraModelTest, HandComputedProjection) {
  const Camera camera = TestCamera();
  Eigen::Vector2d uv;
  // x = 1 m right, y = 0.5 m down at 2 m: u = 585 * 0.5 + 320.
  ASSERT_TRUE(Project(camera, Eigen::Vector3d(1.0, 0.5, 2.0), &uv));
  EXPECT_DOUBLE_EQ(uv.x(), 612.5);
  EXPECT_DOUBLE_EQ(uv.y(), 386.5);
  EXPECT_FALSE(Project(camera, Eigen::Vector3d(1.0, 0.5, 0.0), &uv));
  EXPECT_FALSE(Project(camera, Eigen::Vector3d(1.0, 0.5, -1.0), &uv));
  EXPECT_FALSE(IsInImage(camera, Eigen::Vector2d(639.6, 10)));
  EXPECT_TRUE(IsInImage(camera, Eigen::Vector2d(-0.4, 479.4)));
}

TEST(CameraModelTest, PointCloudMarksInvalidDepth) {
  const Camera camera = TestCamera();
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(2.0f));
  depth.at<float>(10, 20) = 0.0f;
  depth.at<float>(11, 20) = std::numeric_limits<float>::quiet_NaN();
  StatusOr<cv::Mat> cloud = DepthToPointCloud(camera, depth);
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  EXPECT_TRUE(std::isnan(cloud->at<cv::Vec3f>(10, 20)[2]));
  EXPECT_TRUE(std::isnan(cloud->at<cv::Vec3f>(11, 20)[0]));
  const cv::Vec3f p = cloud->at<cv::Vec3f>(100, 400);
  EXPECT_NEAR(p[0], (400 - 320.0) / 585.0 * 2.0, 1e-6);
  EXPECT_NEAR(p[1], (100 - 241.5) / 580.0 * 2.0, 1e-6);
  EXPECT_FLOAT_EQ(p[2], 2.0f);
}

TEST(CameraModelTest, RejectsWrongDepthImages) {
  const Camera camera = TestCamera();
  cv::Mat small(100, 100, CV_32FC1, cv::Scalar(1.0f));
  StatusOr<cv::Mat> r = DepthToPointCloud(camera, small);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("100x100"), std::string::npos);
  EXPECT_NE(r.status().message().find("640x480"), std::string::npos);
  cv::Mat mm(camera.height, camera.width, CV_16UC1, cv::Scalar(1000));
  r = DepthToPointCloud(camera, mm);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("CV_32FC1"), std::string::npos);
  EXPECT_FALSE(DepthToPointCloud(camera, cv::Mat()).ok());
  NormalOptions bad;
  bad.radius_px = 0;
  EXPECT_FALSE(NormalsFromDepth(camera, small, bad).ok());
}

TEST(CameraModelTest, NormalsOfATiltedPlane) {
  const Camera camera = TestCamera();
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, -1.0).normalized();
  const cv::Mat depth = RenderPlane(camera, n, 2.0);
  StatusOr<cv::Mat> normals = NormalsFromDepth(camera, depth);
  ASSERT_TRUE(normals.ok()) << normals.status();
  int checked = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const cv::Vec3f m = normals->at<cv::Vec3f>(v, u);
      const bool border =
          u < 2 || v < 2 || u >= camera.width - 2 || v >= camera.height - 2;
      if (border) {
        EXPECT_TRUE(std::isnan(m[0]));
        continue;
      }
      ASSERT_FALSE(std::isnan(m[0])) << u << "," << v;
      const double cos_angle = m[0] * n.x() + m[1] * n.y() + m[2] * n.z();
      ASSERT_GT(cos_angle, std::cos(0.5 * M_PI / 180.0)) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_EQ(checked, (camera.width - 4) * (camera.height - 4));
}

TEST(CameraModelTest, NoNormalsAcrossADepthStep) {
  const Camera camera = TestCamera();
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(3.0f));
  depth(cv::Rect(0, 0, 320, 480)).setTo(1.5f);  // a step at column 320
  StatusOr<cv::Mat> normals = NormalsFromDepth(camera, depth);
  ASSERT_TRUE(normals.ok());
  for (int u = 318; u <= 321; ++u) {
    EXPECT_TRUE(std::isnan(normals->at<cv::Vec3f>(200, u)[0])) << u;
  }
  const cv::Vec3f far = normals->at<cv::Vec3f>(200, 500);
  EXPECT_NEAR(far[2], -1.0f, 1e-5);
  const cv::Vec3f near = normals->at<cv::Vec3f>(200, 100);
  EXPECT_NEAR(near[2], -1.0f, 1e-5);
}

}  // namespace
}  // namespace rir
