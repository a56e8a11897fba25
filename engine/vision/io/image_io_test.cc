#include "engine/vision/io/image_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "engine/vision/io/io_test_util.h"

namespace rir {
namespace {
using testing::Contains;
using testing::TempDir;

cv::Mat RampDepth(int w, int h) {
  cv::Mat d(h, w, CV_32FC1);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) d.at<float>(r, c) = 0.5f + 0.001f * (r + c);
  }
  d.at<float>(0, 0) = 0;  // invalid stays invalid
  return d;
}

TEST(ImageIo, ColorDepthLabelRoundTrip) {
  TempDir dir;
  cv::Mat color(48, 64, CV_8UC3);
  cv::randu(color, 0, 255);
  ASSERT_TRUE(WriteColorImage(dir / "c.png", color).ok());
  cv::Mat back = ReadColorImage(dir / "c.png", {64, 48}).value();
  EXPECT_EQ(cv::norm(color, back, cv::NORM_INF), 0);

  const cv::Mat depth = RampDepth(64, 48);
  ASSERT_TRUE(WriteDepthImage(dir / "d.png", depth, 1000.0).ok());
  cv::Mat depth_back = ReadDepthImage(dir / "d.png", 1000.0, {64, 48}).value();
  EXPECT_LE(cv::norm(depth, depth_back, cv::NORM_INF), 0.0005 + 1e-6);
  EXPECT_EQ(depth_back.at<float>(0, 0), 0.0f);
  // Stored in millimetres: 0.5 m is 500 on disk.
  cv::Mat raw = cv::imread(dir / "d.png", cv::IMREAD_UNCHANGED);
  EXPECT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<uint16_t>(0, 1), 501);

  cv::Mat ids(48, 64, CV_32SC1, cv::Scalar(0));
  ids(cv::Rect(5, 5, 10, 10)).setTo(40000);
  ASSERT_TRUE(WriteLabelImage(dir / "l.png", ids).ok());
  EXPECT_EQ(cv::norm(ids, ReadLabelImage(dir / "l.png").value(), cv::NORM_INF),
            0);
  EXPECT_TRUE(std::filesystem::exists(dir / "l.png"));
}

TEST(ImageIo, MissingFileNamesIt) {
  StatusOr<cv::Mat> m = ReadColorImage("/nonexistent/x.png");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(Contains(m.status().ToString(), "/nonexistent/x.png"));
}

TEST(ImageIo, TruncatedPngIsDataLoss) {
  TempDir dir;
  cv::Mat color(120, 160, CV_8UC3);
  cv::randu(color, 0, 255);
  ASSERT_TRUE(WriteColorImage(dir / "c.png", color).ok());
  const std::string bytes = ReadImageBytes(dir / "c.png").value();
  testing::WriteText(dir / "cut.png", bytes.substr(0, bytes.size() / 2));
  StatusOr<cv::Mat> m = ReadColorImage(dir / "cut.png");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kDataLoss);
  EXPECT_TRUE(Contains(m.status().ToString(), "cut.png")) << m.status();
  EXPECT_TRUE(Contains(m.status().ToString(), "truncated")) << m.status();
  testing::WriteText(dir / "junk.png", "not an image at all");
  EXPECT_EQ(ReadColorImage(dir / "junk.png").status().code(),
            StatusCode::kDataLoss);
}

TEST(ImageIo, DepthOfWrongBitDepthOrSizeIsRefused) {
  TempDir dir;
  cv::Mat eight_bit(48, 64, CV_8UC1, cv::Scalar(7));
  ASSERT_TRUE(WriteImageAtomically(dir / "d8.png", eight_bit).ok());
  StatusOr<cv::Mat> d = ReadDepthImage(dir / "d8.png", 1000.0);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(d.status().ToString(), "d8.png"));
  EXPECT_TRUE(Contains(d.status().ToString(), "8-bit")) << d.status();

  ASSERT_TRUE(WriteDepthImage(dir / "d.png", RampDepth(64, 48), 1000.0).ok());
  d = ReadDepthImage(dir / "d.png", 1000.0, {640, 480});
  ASSERT_FALSE(d.ok());
  EXPECT_TRUE(Contains(d.status().ToString(), "64x48, expected 640x480"))
      << d.status();
  cv::Mat color16(48, 64, CV_16UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(WriteImageAtomically(dir / "c16.png", color16).ok());
  EXPECT_FALSE(ReadColorImage(dir / "c16.png").ok());
}

TEST(ImageIo, WritersRefuseWhatDoesNotFit) {
  TempDir dir;
  cv::Mat far(4, 4, CV_32FC1, cv::Scalar(70.0f));  // > 65.535 m at mm
  Status s = WriteDepthImage(dir / "far.png", far, 1000.0);
  EXPECT_EQ(s.code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(std::filesystem::exists(dir / "far.png"));
  cv::Mat ids(4, 4, CV_32SC1, cv::Scalar(70000));
  EXPECT_EQ(WriteLabelImage(dir / "l.png", ids).code(),
            StatusCode::kOutOfRange);
  cv::Mat grey(4, 4, CV_8UC1);
  EXPECT_EQ(WriteColorImage(dir / "g.png", grey).code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace rir
