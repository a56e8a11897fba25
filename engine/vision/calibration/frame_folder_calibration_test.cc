// rgbd-calibration.yaml (frame_folder_calibration.h) and the frame-folder
// reader's use of it, on the real 7-Scenes sample when present.
#include "engine/vision/calibration/frame_folder_calibration.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "engine/vision/io/dataset.h"
#include "engine/vision/calibration/edge_registration.h"
#include "engine/vision/io/io_test_util.h"

namespace rir {
namespace {
namespace fs = std::filesystem;

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(FrameFolderCalibration, ReadsEveryKeyAndKeepsDefaults) {
  FrameFolderCalibration defaults;
  defaults.color_k(0, 0) = 570;
  const std::string path = WriteFile("cal_all.yaml",
                                     "color_distortion: [-0.2, 0.01, 0, 0, 0]\n"
                                     "depth_intrinsics: [585, 586, 320, 241]\n"
                                     "depth_distortion: [-0.1, 0, 0, 0, 0]\n"
                                     "color_from_depth_m: [-0.025, 0, 0.001]\n"
                                     "poses: depth\n");
  auto c = ReadFrameFolderCalibration(path, defaults);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->color_k(0, 0), 570);  // not in the file: the default
  EXPECT_EQ(c->color_distortion, (std::vector<double>{-0.2, 0.01, 0, 0, 0}));
  EXPECT_TRUE(c->has_distortion());
  ASSERT_TRUE(c->depth_k);
  EXPECT_EQ((*c->depth_k)(1, 1), 586);
  EXPECT_EQ((*c->depth_k)(1, 2), 241);
  EXPECT_EQ(c->depth_distortion, (std::vector<double>{-0.1, 0, 0, 0, 0}));
  EXPECT_NEAR(c->color_from_depth.translation.z(), 0.001, 1e-12);
  EXPECT_TRUE(c->poses_of_depth_camera);
}

TEST(FrameFolderCalibration, BadFilesNameFileLineAndKey) {
  struct Case {
    const char* text;
    const char* expected;
  };
  for (const Case& k : {
           Case{"color_distortion: [0.1, 0]\n", "color_distortion must be"},
           Case{"depth_intrinsics: [585, x, 320, 240]\n",
                "'x' is not a number"},
           Case{"depth_intrinsics: [0, 585, 320, 240]\n", "focal lengths"},
           Case{"poses: ir\n", "'ir' is not color or depth"},
           Case{"poses: depth\n", "needs depth_intrinsics"},
           Case{"colour_distortion: [0, 0, 0, 0, 0]\n",
                "not a calibration key"},
           Case{"[1, 2\n", "not valid YAML"},
       }) {
    const std::string path = WriteFile("cal_bad.yaml", k.text);
    auto c = ReadFrameFolderCalibration(path, {});
    ASSERT_FALSE(c.ok()) << k.text;
    EXPECT_NE(c.status().message().find(k.expected), std::string::npos)
        << c.status();
    EXPECT_NE(c.status().message().find("cal_bad.yaml"), std::string::npos)
        << c.status();
  }
}

TEST(FrameFolderCalibration, KinectV1ModelDistortsBothLensesAlike) {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = k(1, 1) = 585;
  k(0, 2) = 320;
  k(1, 2) = 240;
  const FrameFolderCalibration c = KinectV1RawCalibration(k);
  ASSERT_TRUE(c.depth_k);
  EXPECT_EQ((*c.depth_k)(0, 0), 585);
  EXPECT_EQ(c.color_k(0, 0), 525);
  EXPECT_EQ(c.color_distortion,
            (std::vector<double>{kKinectV1LensK1, 0, 0, 0, 0}));
  EXPECT_EQ(c.depth_distortion, c.color_distortion);
  EXPECT_TRUE(c.poses_of_depth_camera);
}

// A copy of the 7-Scenes sample (symlinked images) with its own calibration
// file beside the intrinsics.
std::string SevenScenesWith(const std::string& name, const std::string& yaml) {
  const fs::path src = testing::DataDir() + "/7scenes-redkitchen-a";
  const fs::path dir = fs::path(::testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(src)) {
    fs::create_symlink(e.path(), dir / e.path().filename());
  }
  std::ofstream((dir / "rgbd-calibration.yaml").string()) << yaml;
  return dir.string();
}

RigFrame ReadFirst(const std::string& path) {
  auto reader = OpenDataset(path, {});
  EXPECT_TRUE(reader.ok()) << reader.status();
  auto frame = (*reader)->ReadFrame(0);
  EXPECT_TRUE(frame.ok()) << frame.status();
  return *frame;
}

TEST(FrameFolderCalibration, FileWithTheKinectModelEqualsTheDetection) {
  const std::string seven = testing::DataDir() + "/7scenes-redkitchen-a";
  if (testing::DataDir().empty() || !fs::exists(seven)) {
    GTEST_SKIP() << "real data not found (RIR_DATA_DIR): " << seven;
  }
  const RigFrame detected = ReadFirst(seven);
  // The detected model spelled out, but for the depth lens' distortion.
  const std::string kinect_cameras =
      "color_intrinsics: [525, 525, 320, 240]\n"
      "color_distortion: [" +
      std::to_string(kKinectV1LensK1) +
      ", 0, 0, 0, 0]\n"
      "depth_intrinsics: [585, 585, 320, 240]\n"
      "color_from_depth_m: [-0.025, 0, 0]\nposes: depth\n";
  const std::string kinect = kinect_cameras + "depth_distortion: [" +
                             std::to_string(kKinectV1LensK1) +
                             ", 0, 0, 0, 0]\n";
  const RigFrame declared = ReadFirst(SevenScenesWith("seven_kinect", kinect));
  EXPECT_EQ(cv::norm(detected.images[0].color, declared.images[0].color,
                     cv::NORM_INF),
            0);
  EXPECT_EQ(cv::norm(detected.images[0].depth, declared.images[0].depth,
                     cv::NORM_INF),
            0);
  EXPECT_LT((detected.world_from_base->translation -
             declared.world_from_base->translation)
                .norm(),
            1e-12);

  // Without the distortion only the periphery moves: the centre keeps its
  // pixels, a corner region does not.
  const RigFrame pinhole = ReadFirst(
      SevenScenesWith("seven_pinhole",
                      "color_intrinsics: [525, 525, 320, 240]\n"
                      "depth_intrinsics: [585, 585, 320, 240]\n"
                      "color_from_depth_m: [-0.025, 0, 0]\nposes: depth\n"));
  const cv::Rect centre(300, 220, 40, 40), corner(20, 20, 60, 60);
  EXPECT_LT(cv::norm(detected.images[0].color(centre),
                     pinhole.images[0].color(centre), cv::NORM_L1) /
                centre.area(),
            3.0);
  EXPECT_GT(cv::norm(detected.images[0].color(corner),
                     pinhole.images[0].color(corner), cv::NORM_L1) /
                corner.area(),
            10.0);
  // The depth camera's distortion moves the registered depth at the
  // periphery only (here 0.2 more than the detected model's).
  const RigFrame depth_undistorted = ReadFirst(SevenScenesWith(
      "seven_depth_distortion", kinect_cameras + "depth_distortion: [" +
                                    std::to_string(kKinectV1LensK1 - 0.2) +
                                    ", 0, 0, 0, 0]\n"));
  auto changed = [](const cv::Mat& a, const cv::Mat& b) {
    cv::Mat diff = cv::abs(a - b) > 0.01f;
    return cv::countNonZero(diff) / static_cast<double>(a.total());
  };
  EXPECT_LT(changed(detected.images[0].depth(centre),
                    depth_undistorted.images[0].depth(centre)),
            0.05);
  EXPECT_GT(changed(detected.images[0].depth(corner),
                    depth_undistorted.images[0].depth(corner)),
            0.2);
  // Poses of the colour camera instead: the file's poses as they are.
  const RigFrame color_poses =
      ReadFirst(SevenScenesWith("seven_color_poses",
                                "depth_intrinsics: [585, 585, 320, 240]\n"
                                "color_intrinsics: [525, 525, 320, 240]\n"));
  EXPECT_NEAR(color_poses.world_from_base->translation.x(), -0.34287909, 1e-5);
}

// The ground-truth-free evidence for the default (edge_registration.h):
// depth edges meet colour edges in the periphery as well as with no
// undistortion at all, while undistorting the colour lens alone (session
// 4's default, k1 -0.2) moves them ~2 px apart, inward.
TEST(FrameFolderCalibration, DefaultRegistersThePeripheryLikeTheRawImages) {
  const std::string seven = testing::DataDir() + "/7scenes-redkitchen-a";
  if (testing::DataDir().empty() || !fs::exists(seven)) {
    GTEST_SKIP() << "real data not found (RIR_DATA_DIR): " << seven;
  }
  const std::string cameras =
      "color_intrinsics: [525, 525, 320, 240]\n"
      "depth_intrinsics: [585, 585, 320, 240]\n"
      "color_from_depth_m: [-0.025, 0, 0]\nposes: depth\n";
  auto measure = [](const std::string& path) {
    auto e = MeasureDatasetEdgeRegistration(path, 5);
    EXPECT_TRUE(e.ok()) << e.status();
    return e.ok() ? *e : EdgeRegistration{};
  };
  const EdgeRegistration detected = measure(seven);
  const EdgeRegistration raw = measure(SevenScenesWith("seven_raw", cameras));
  const EdgeRegistration colour_only = measure(SevenScenesWith(
      "seven_colour_only", cameras + "color_distortion: [-0.2, 0, 0, 0, 0]\n"));
  EXPECT_LT(detected.periphery.mean_px(), raw.periphery.mean_px() + 0.3);
  EXPECT_NEAR(detected.periphery.mean_radial_px(), 0.0, 0.4);
  EXPECT_GT(colour_only.periphery.mean_px(),
            detected.periphery.mean_px() + 1.5);
  EXPECT_LT(colour_only.periphery.mean_radial_px(), -0.6);
}

}  // namespace
}  // namespace rir
