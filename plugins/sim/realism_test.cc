// The realism statistics (realism.h) on synthetic depth with a known noise
// level, and on real 7-Scenes frames.

#include "plugins/sim/realism.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "engine/vision/io/dataset.h"

namespace rir::sim {
namespace {

Camera Cam() {
  Camera c;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 570.3;  // a narrow view: 11 px patches stay small
  c.cx = 31.5;
  c.cy = 23.5;
  return c;
}

// Depth of the plane n·p = d (camera frame) at every pixel, plus Gaussian
// noise of sigma_m along the ray's z.
cv::Mat PlaneDepth(const Camera& cam, const Eigen::Vector3d& n, double d,
                   double sigma_m, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma_m);
  cv::Mat depth(cam.height, cam.width, CV_32FC1);
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d ray((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy,
                                1);
      depth.at<float>(y, x) = static_cast<float>(d / n.dot(ray) + noise(rng));
    }
  }
  return depth;
}

TEST(RealismTest, PatchResidualMeasuresNoiseOnATiltedPlane) {
  const Camera cam = Cam();
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1).normalized();
  RealismOptions opt;
  double residual = 0, z = 0;
  // Noise-free: the plane fit is exact.
  const cv::Mat exact = PlaneDepth(cam, n, 2.0, 0, 1);
  ASSERT_TRUE(PatchResidual(cam, exact, 20, 10, opt, &residual, &z));
  EXPECT_LT(residual, 1e-5);
  EXPECT_NEAR(z, 2.0 / n.z(), 0.05);
  // Axial noise sigma: the point-to-plane RMS is sigma times the normal's
  // z component (the noise is along z), minus the 3 fitted dof.
  const double sigma = 0.004;
  const cv::Mat noisy = PlaneDepth(cam, n, 2.0, sigma, 2);
  std::vector<double> r;
  for (int y = 0; y + opt.patch_px <= cam.height; y += opt.patch_px) {
    for (int x = 0; x + opt.patch_px <= cam.width; x += opt.patch_px) {
      ASSERT_TRUE(PatchResidual(cam, noisy, x, y, opt, &residual, &z));
      r.push_back(residual);
    }
  }
  const double dof = std::sqrt(1 - 3.0 / (opt.patch_px * opt.patch_px));
  EXPECT_NEAR(Median(r), sigma * n.z() * dof, 0.15 * sigma);
}

TEST(RealismTest, PatchesWithHolesOrEdgesAreRejected) {
  const Camera cam = Cam();
  RealismOptions opt;
  cv::Mat depth = PlaneDepth(cam, Eigen::Vector3d::UnitZ(), 1.5, 0, 1);
  double residual = 0, z = 0;
  ASSERT_TRUE(PatchResidual(cam, depth, 0, 0, opt, &residual, &z));
  depth.at<float>(3, 4) = 0;  // a hole
  EXPECT_FALSE(PatchResidual(cam, depth, 0, 0, opt, &residual, &z));
  depth.at<float>(3, 4) = 1.5f;
  depth.at<float>(5, 5) = 1.8f;  // a depth edge (20 % jump)
  EXPECT_FALSE(PatchResidual(cam, depth, 0, 0, opt, &residual, &z));
  // Outside the image.
  EXPECT_FALSE(PatchResidual(cam, depth, cam.width - 5, 0, opt, &residual, &z));
}

TEST(RealismTest, StatsCountInvalidPixelsAndBinPatchesByDepth) {
  const Camera cam = Cam();
  RealismStats stats;
  cv::Mat depth = PlaneDepth(cam, Eigen::Vector3d::UnitZ(), 1.2, 0.001, 3);
  depth.colRange(56, 64).setTo(0);  // 8 invalid columns of 64
  ASSERT_TRUE(stats.AddDepth(cam, depth, "synthetic").ok());
  ASSERT_EQ(stats.num_images(), 1);
  EXPECT_DOUBLE_EQ(stats.invalid_fractions()[0], 8.0 / 64);
  // 1.2 m falls in bin [1.0, 1.5): 5 x 4 patches of 11 px, minus the ones
  // reaching into the invalid columns (x0 = 44 reaches 54: still valid).
  EXPECT_EQ(stats.bin_residuals(1).size(), 20u);
  for (size_t b = 0; b < stats.num_bins(); ++b) {
    if (b != 1) EXPECT_TRUE(stats.bin_residuals(b).empty()) << b;
  }
  // Wrong image sizes and types are errors naming the image.
  const Status bad =
      stats.AddDepth(cam, cv::Mat(10, 10, CV_32FC1, 1.0f), "frame 7");
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.ToString().find("frame 7"), std::string::npos) << bad;
  RealismOptions wrong;
  wrong.bin_edges_m = {1.0};
  EXPECT_FALSE(wrong.Check().ok());
}

// The 7-Scenes sample under RIR_DATA_DIR, or "" and why not.
std::string SevenScenes(std::string* why_not) {
  const char* dir = std::getenv("RIR_DATA_DIR");
  const std::string path =
      std::string(dir ? dir : "") + "/7scenes-redkitchen-a";
  if (dir != nullptr && std::filesystem::exists(path)) return path;
  *why_not = std::string("real data not found (RIR_DATA_DIR=") +
             (dir ? dir : "unset") + ")";
  return "";
}

TEST(RealismTest, RealKinectFramesHaveMillimetreResidualsAndSiftKeypoints) {
  std::string why_not;
  const std::string path = SevenScenes(&why_not);
  if (path.empty()) GTEST_SKIP() << why_not;
  DatasetOptions sel;
  sel.stride = 10;
  auto reader = OpenDataset(path, sel);
  ASSERT_TRUE(reader.ok()) << reader.status();
  RealismStats stats;
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    auto f = (*reader)->ReadFrame(i);
    ASSERT_TRUE(f.ok()) << f.status();
    ASSERT_TRUE(stats
                    .Add((*reader)->rig().cameras[0], f->images[0].color,
                         f->images[0].depth, "7-Scenes " + std::to_string(i))
                    .ok());
  }
  ASSERT_EQ(stats.num_images(), 5);
  // The Kinect v1 drops its 8 rightmost columns: at least 1.25 % invalid.
  for (double f : stats.invalid_fractions()) EXPECT_GE(f, 8.0 / 640);
  // Planar patches at 1-1.5 m: about a millimetre (quantisation + noise).
  const double r = Median(stats.bin_residuals(1));
  EXPECT_GT(r, 0.0003);
  EXPECT_LT(r, 0.003);
  // A textured kitchen: hundreds of SIFT keypoints per image.
  EXPECT_GT(Median(stats.sift_counts()), 300);
}

// The depth figures of a real frame folder come from the depth images as
// recorded: 7-Scenes' reader registers depth to the wider colour camera,
// which leaves a border without depth that the sensor does not have.
TEST(RealismTest, SensorDepthIsTheRecordedImageNotTheRegisteredOne) {
  std::string why_not;
  const std::string path = SevenScenes(&why_not);
  if (path.empty()) GTEST_SKIP() << why_not;
  RealismStats sensor;
  ASSERT_TRUE(AddSensorDepth(path, &sensor).ok());
  ASSERT_EQ(sensor.num_images(), 50);
  RealismStats registered;
  auto reader = OpenDataset(path, {});
  ASSERT_TRUE(reader.ok()) << reader.status();
  for (int64_t i = 0; i < (*reader)->num_frames(); ++i) {
    auto f = (*reader)->ReadFrame(i);
    ASSERT_TRUE(f.ok()) << f.status();
    ASSERT_TRUE(registered
                    .AddDepth((*reader)->rig().cameras[0], f->images[0].depth,
                              "frame " + std::to_string(i))
                    .ok());
  }
  // The registered border: (1 - (525/585)^2) of the image, about 19 %.
  const double as_recorded = Median(sensor.invalid_fractions());
  const double as_served = Median(registered.invalid_fractions());
  EXPECT_GT(as_recorded, 8.0 / 640);
  EXPECT_LT(as_recorded, 0.15);
  EXPECT_GT(as_served - as_recorded, 0.10);
  // Still millimetre residuals at 1-1.5 m, and SIFT counted from colour.
  EXPECT_LT(Median(sensor.bin_residuals(1)), 0.003);
  EXPECT_TRUE(sensor.sift_counts().empty());

  const Status missing = AddSensorDepth(path + "/nowhere", &sensor);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.ToString().find("nowhere"), std::string::npos) << missing;
}

}  // namespace
}  // namespace rir::sim
