// The edge-chamfer registration check (edge_registration.h): a synthetic
// scene with planted edges and a known lens distortion, then the real
// 7-Scenes and SUN3D samples as a smoke check.
#include "engine/vision/calibration/edge_registration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/vision/io/io_test_util.h"

namespace rir {
namespace {

Camera TestCamera() {
  Camera c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 525;
  c.cx = 320;
  c.cy = 240;
  return c;
}

// Grey wall at 3 m with bright boxes at 1.5 m, spread over the centre and
// the periphery: every box outline is a colour edge and a depth edge at the
// same pixels.
RgbdImage PlantedScene(const Camera& camera) {
  RgbdImage image;
  image.color = cv::Mat(camera.height, camera.width, CV_8UC3,
                        cv::Scalar(60, 60, 60));
  image.depth = cv::Mat(camera.height, camera.width, CV_32FC1, 3.0f);
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 6; ++col) {
      const cv::Rect box(30 + col * 100, 30 + row * 110, 60, 70);
      image.color(box).setTo(cv::Scalar(200, 190, 180));
      image.depth(box).setTo(1.5f);
    }
  }
  return image;
}

// The image a lens with radial distortion k1 would record of `image`
// (nearest for depth, so that no depth is invented across an edge).
cv::Mat Distort(const Camera& camera, const cv::Mat& image, double k1,
                int interpolation) {
  // For every recorded (distorted) pixel, the undistorted pixel it shows.
  cv::Mat map_x(image.size(), CV_32FC1), map_y(image.size(), CV_32FC1);
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0,
                      1);
  std::vector<cv::Point2f> distorted, undistorted;
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) distorted.emplace_back(u, v);
  }
  cv::undistortPoints(distorted, undistorted, k,
                      std::vector<double>{k1, 0, 0, 0, 0}, cv::noArray(), k);
  for (int v = 0, i = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u, ++i) {
      map_x.at<float>(v, u) = undistorted[i].x;
      map_y.at<float>(v, u) = undistorted[i].y;
    }
  }
  cv::Mat out;
  cv::remap(image, out, map_x, map_y, interpolation, cv::BORDER_REPLICATE);
  return out;
}

TEST(EdgeRegistration, RegisteredEdgesAgreeEverywhere) {
  const Camera camera = TestCamera();
  auto e = MeasureEdgeRegistration(camera, PlantedScene(camera));
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->images, 1);
  EXPECT_GT(e->centre.matched, 500);
  EXPECT_GT(e->periphery.matched, 2000);
  EXPECT_LT(e->centre.mean_px(), 1.0);
  EXPECT_LT(e->periphery.mean_px(), 1.0);
  EXPECT_NEAR(e->periphery.mean_radial_px(), 0.0, 0.5);
  EXPECT_GT(e->periphery.matched_fraction(), 0.95);
}

TEST(EdgeRegistration, ColourLensDistortionShowsInThePeripheryOnly) {
  const Camera camera = TestCamera();
  const RgbdImage truth = PlantedScene(camera);
  // Only the colour lens distorts (barrel, k1 = -0.1: ~3 px at r = 0.4,
  // ~10 px at r = 0.6): the depth edges lie outward of their colour edges.
  RgbdImage recorded = truth;
  recorded.color = Distort(camera, truth.color, -0.1, cv::INTER_LINEAR);
  EdgeRegistrationOptions wide;
  wide.max_distance_px = 20;
  auto distorted = MeasureEdgeRegistration(camera, recorded, wide);
  ASSERT_TRUE(distorted.ok()) << distorted.status();
  EXPECT_LT(distorted->centre.mean_px(), 1.5);
  EXPECT_GT(distorted->periphery.mean_px(), 2.5);
  EXPECT_GT(distorted->periphery.mean_radial_px(), 2.0);

  // Undistorting the colour image with the same k1 restores the agreement.
  const cv::Mat k = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0,
                     camera.fy, camera.cy, 0, 0, 1);
  RgbdImage corrected = recorded;
  corrected.color = cv::Mat();
  cv::undistort(recorded.color, corrected.color, k,
                std::vector<double>{-0.1, 0, 0, 0, 0}, k);
  auto fixed = MeasureEdgeRegistration(camera, corrected, wide);
  ASSERT_TRUE(fixed.ok()) << fixed.status();
  EXPECT_LT(fixed->periphery.mean_px(), 1.2);
  EXPECT_NEAR(fixed->periphery.mean_radial_px(), 0.0, 0.7);

  // The same distortion of BOTH lenses is invisible to this check (it only
  // sees the relative distortion), and a depth-only distortion has the
  // opposite sign.
  RgbdImage both = recorded;
  both.depth = Distort(camera, truth.depth, -0.1, cv::INTER_NEAREST);
  auto same = MeasureEdgeRegistration(camera, both, wide);
  ASSERT_TRUE(same.ok()) << same.status();
  EXPECT_LT(same->periphery.mean_px(), 1.2);
  RgbdImage depth_only = truth;
  depth_only.depth = both.depth;
  auto inward = MeasureEdgeRegistration(camera, depth_only, wide);
  ASSERT_TRUE(inward.ok()) << inward.status();
  EXPECT_LT(inward->periphery.mean_radial_px(), -2.0);
}

TEST(EdgeRegistration, BadInputIsAnErrorNamingIt) {
  const Camera camera = TestCamera();
  RgbdImage image = PlantedScene(camera);
  image.depth.convertTo(image.depth, CV_16UC1);
  auto e = MeasureEdgeRegistration(camera, image);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find("want CV_32FC1"), std::string::npos)
      << e.status();
  EdgeRegistrationOptions bad;
  bad.max_distance_px = 0;
  auto o = MeasureEdgeRegistration(camera, PlantedScene(camera), bad);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.status().message().find("max_distance_px"), std::string::npos);
  auto missing = MeasureDatasetEdgeRegistration("/nonexistent/folder", 1);
  EXPECT_FALSE(missing.ok());
  auto stride = MeasureDatasetEdgeRegistration("/nonexistent/folder", 0);
  ASSERT_FALSE(stride.ok());
  EXPECT_NE(stride.status().message().find("stride 0"), std::string::npos);
}

// Real samples: the check runs on what the readers serve (7-Scenes: the
// Kinect v1 model with both lenses undistorted, depth registered; SUN3D:
// registered by the sensor), finds edges in both zones, and the served
// registration is within a few pixels, with no radial bias.
TEST(EdgeRegistration, RealSamplesAreRegisteredWithinAFewPixels) {
  const std::string data = testing::DataDir();
  for (const std::string& name :
       {std::string("7scenes-redkitchen-a"),
        std::string("sun3d-office-3dmatch/fragment-1")}) {
    const std::string path = data + "/" + name;
    if (data.empty() || !std::filesystem::exists(path)) {
      GTEST_SKIP() << "real data not found (RIR_DATA_DIR): " << path;
    }
    auto e = MeasureDatasetEdgeRegistration(path, 5);
    ASSERT_TRUE(e.ok()) << e.status();
    EXPECT_EQ(e->images, 10) << name;
    EXPECT_GT(e->centre.matched, 1000) << name;
    EXPECT_GT(e->periphery.matched, 1000) << name;
    EXPECT_LT(e->centre.mean_px(), 3.0) << name;
    EXPECT_LT(e->periphery.mean_px(), 2.5) << name;
    EXPECT_NEAR(e->periphery.mean_radial_px(), 0.0, 0.5) << name;
    EXPECT_GT(e->periphery.matched_fraction(), 0.5) << name;
  }
}

}  // namespace
}  // namespace rir
