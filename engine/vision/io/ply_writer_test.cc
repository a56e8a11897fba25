#include "engine/vision/io/ply_writer.h"

#include <gtest/gtest.h>

#include <cstring>

#include "engine/vision/io/io_test_util.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir {
namespace {
using testing::TempDir;

Camera SmallCamera() {
  Camera c;
  c.width = 8;
  c.height = 6;
  c.fx = c.fy = 10;
  c.cx = 3.5;
  c.cy = 2.5;
  return c;
}

TEST(PlyWriter, AsciiAndBinaryHoldTheSamePoints) {
  const Camera cam = SmallCamera();
  RgbdImage image;
  image.color = cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30));  // BGR
  image.depth = cv::Mat(6, 8, CV_32FC1, cv::Scalar(2.0f));
  image.depth.at<float>(0, 0) = 0;  // invalid: dropped
  const Rigid3d world_from_camera(Eigen::Quaterniond::Identity(),
                                  Eigen::Vector3d(1, 0, 0));
  ColoredCloud cloud;
  ASSERT_TRUE(AppendRgbdToCloud(cam, world_from_camera, image, nullptr, nullptr,
                                CloudColoring::kRgb, 1, &cloud)
                  .ok());
  ASSERT_EQ(cloud.points.size(), 47u);
  TempDir dir;
  ASSERT_TRUE(WritePly(dir / "a.ply", cloud, PlyEncoding::kAscii).ok());
  ASSERT_TRUE(WritePly(dir / "b.ply", cloud, PlyEncoding::kBinary).ok());
  const std::string ascii = ReadTextFile(dir / "a.ply").value();
  EXPECT_NE(ascii.find("element vertex 47\n"), std::string::npos);
  // Pixel (1, 0): x = (1 - 3.5) / 10 * 2 + 1 = 0.5, colour as RGB.
  EXPECT_NE(ascii.find("0.500000 -0.500000 2.000000 30 20 10\n"),
            std::string::npos)
      << ascii.substr(0, 400);
  const std::string binary = ReadTextFile(dir / "b.ply").value();
  const size_t body = binary.find("end_header\n") + 11;
  ASSERT_EQ(binary.size() - body, 47u * 15);
  float xyz[3];
  std::memcpy(xyz, binary.data() + body, 12);
  EXPECT_FLOAT_EQ(xyz[0], 0.5f);
  EXPECT_EQ(static_cast<uint8_t>(binary[body + 12]), 30);  // red first
}

TEST(PlyWriter, InstanceColouringAndDownsampling) {
  const Camera cam = SmallCamera();
  RgbdImage image;
  image.color = cv::Mat(6, 8, CV_8UC3, cv::Scalar(0, 0, 0));
  image.depth = cv::Mat(6, 8, CV_32FC1, cv::Scalar(1.0f));
  LabelMap labels{cv::Mat(6, 8, CV_32SC1, cv::Scalar(0))};
  labels.ids(cv::Rect(0, 0, 4, 6)).setTo(5);
  InstanceTable table;
  table.instances[5] = {5, "box", true, {0, 0, 255}, ""};
  ColoredCloud cloud;
  ASSERT_TRUE(AppendRgbdToCloud(cam, Rigid3d(), image, &labels, &table,
                                CloudColoring::kInstance, 1, &cloud)
                  .ok());
  EXPECT_EQ(cloud.colors_bgr.front(), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(cloud.colors_bgr.back(), cv::Vec3b(128, 128, 128));
  // Points 0.1 m apart; a 1 m voxel keeps only a handful.
  StatusOr<ColoredCloud> thin = VoxelDownsample(cloud, 1.0);
  ASSERT_TRUE(thin.ok()) << thin.status();
  EXPECT_LT(thin->points.size(), 5u);
  EXPECT_FALSE(AppendRgbdToCloud(cam, Rigid3d(), image, nullptr, nullptr,
                                 CloudColoring::kInstance, 1, &cloud)
                   .ok());
}

}  // namespace
}  // namespace rir
