// The plumb-line estimate of a lens' radial distortion (plumb_line.h): a
// synthetic image of straight edges recorded through a known lens, then the
// raw colour images of the real 7-Scenes and SUN3D samples.
#include "engine/vision/calibration/plumb_line.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/vision/io/io_test_util.h"

namespace rir {
namespace {

Camera TestCamera(double f) {
  Camera c;
  c.fx = c.fy = f;
  c.cx = 320;
  c.cy = 240;
  return c;
}

std::vector<double> Candidates() {
  std::vector<double> k;
  for (int i = -6; i <= 3; ++i) k.push_back(0.05 * i);
  return k;
}

// A room-like pinhole image: dark and light boxes whose edges are straight,
// spread to the corners; then what a lens with radial k1 records of it.
cv::Mat StraightEdgesThrough(const Camera& camera, double k1) {
  cv::Mat pinhole(camera.height, camera.width, CV_8UC1, cv::Scalar(90));
  for (int i = 0; i < 5; ++i) {
    const int x = 20 + i * 130;
    cv::rectangle(pinhole, cv::Rect(x, 15, 90, 450), cv::Scalar(200),
                  cv::FILLED);
    cv::rectangle(pinhole, cv::Rect(x + 20, 200 + (i % 2) * 60, 50, 80),
                  cv::Scalar(30), cv::FILLED);
  }
  cv::GaussianBlur(pinhole, pinhole, cv::Size(3, 3), 0.8);
  if (k1 == 0) return pinhole;
  // Every recorded (distorted) pixel shows the pinhole pixel it maps from.
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0,
                      1);
  std::vector<cv::Point2f> distorted, undistorted;
  for (int v = 0; v < pinhole.rows; ++v) {
    for (int u = 0; u < pinhole.cols; ++u) distorted.emplace_back(u, v);
  }
  cv::undistortPoints(distorted, undistorted, k,
                      std::vector<double>{k1, 0, 0, 0, 0}, cv::noArray(), k);
  cv::Mat map_x(pinhole.size(), CV_32FC1), map_y(pinhole.size(), CV_32FC1);
  for (int v = 0, i = 0; v < pinhole.rows; ++v) {
    for (int u = 0; u < pinhole.cols; ++u, ++i) {
      map_x.at<float>(v, u) = undistorted[i].x;
      map_y.at<float>(v, u) = undistorted[i].y;
    }
  }
  cv::Mat recorded;
  cv::remap(pinhole, recorded, map_x, map_y, cv::INTER_LINEAR,
            cv::BORDER_REPLICATE);
  return recorded;
}

TEST(PlumbLine, RecoversAKnownRadialDistortion) {
  const Camera camera = TestCamera(525);
  // Barrel lenses and none: a pincushion lens pushes this scene's corners
  // out of the image, leaving too few pieces.
  for (double truth : {-0.2, -0.1, 0.0}) {
    auto scan = ScanPlumbLine({StraightEdgesThrough(camera, truth)}, camera,
                              Candidates());
    ASSERT_TRUE(scan.ok()) << scan.status();
    EXPECT_GT(scan->pieces, 10) << truth;
    EXPECT_NEAR(scan->best_k1, truth, 0.051) << "true k1 " << truth;
    // The straightness gets worse away from the truth on both sides.
    const auto at = [&](double k) {
      const auto& ks = scan->k1;
      const size_t i =
          std::min_element(ks.begin(), ks.end(),
                           [&](double a, double b) {
                             return std::abs(a - k) < std::abs(b - k);
                           }) -
          ks.begin();
      return scan->mean_rms_px[i];
    };
    EXPECT_GT(at(truth - 0.15), at(truth) + 0.05) << truth;
    EXPECT_GT(at(truth + 0.15), at(truth) + 0.05) << truth;
  }
}

TEST(PlumbLine, BadInputIsAnErrorNamingIt) {
  const Camera camera = TestCamera(525);
  auto none = ScanPlumbLine({StraightEdgesThrough(camera, 0)}, camera, {});
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("no k1 candidates"),
            std::string::npos);
  cv::Mat color;
  cv::cvtColor(StraightEdgesThrough(camera, 0), color, cv::COLOR_GRAY2BGR);
  auto wrong = ScanPlumbLine({color}, camera, Candidates());
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("image 0"), std::string::npos);
  const cv::Mat flat(480, 640, CV_8UC1, cv::Scalar(128));
  auto empty = ScanPlumbLine({flat}, camera, Candidates());
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("no straight edge piece"),
            std::string::npos);
  PlumbLineOptions bad;
  bad.piece_px = 5;
  auto opt = ScanPlumbLine({flat}, camera, Candidates(), bad);
  ASSERT_FALSE(opt.ok());
  EXPECT_NE(opt.status().message().find("piece_px"), std::string::npos);
}

// The raw colour images of the two Kinect-class samples: straight edges are
// straightest with little or no radial correction; k1 = -0.2 (a colour-only
// lens model) bends them.
TEST(PlumbLine, RealKinectColourLensesAreNearlyPinhole) {
  const std::string data = testing::DataDir();
  struct Sample {
    std::string folder;
    double focal_px;
  };
  for (const Sample& s : {Sample{"7scenes-redkitchen-a", 525},
                          Sample{"sun3d-office-3dmatch/fragment-1", 570.342}}) {
    const std::filesystem::path path = data + "/" + s.folder;
    if (data.empty() || !std::filesystem::exists(path)) {
      GTEST_SKIP() << "real data not found (RIR_DATA_DIR): " << path;
    }
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(path)) {
      const std::string name = e.path().filename().string();
      if (name.size() > 10 &&
          name.compare(name.size() - 10, 10, ".color.png") == 0) {
        files.push_back(e.path().string());
      }
    }
    std::sort(files.begin(), files.end());
    std::vector<cv::Mat> images;
    for (const std::string& f : files) {
      images.push_back(cv::imread(f, cv::IMREAD_GRAYSCALE));
    }
    ASSERT_EQ(images.size(), 50u) << path;
    const Camera camera = TestCamera(s.focal_px);
    auto scan = ScanPlumbLine(images, camera, Candidates());
    ASSERT_TRUE(scan.ok()) << scan.status();
    EXPECT_GT(scan->pieces, 30) << s.folder;
    EXPECT_GE(scan->best_k1, -0.051) << s.folder;
    EXPECT_LE(scan->best_k1, 0.151) << s.folder;
    // k1 = -0.2 is candidate 2 (-0.3 + 2 * 0.05), 0 is candidate 6.
    EXPECT_GT(scan->mean_rms_px[2], scan->mean_rms_px[6] + 0.05) << s.folder;
  }
}

}  // namespace
}  // namespace rir
