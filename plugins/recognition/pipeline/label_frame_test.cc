// ContradictedByStay on warped label maps with known shares, and
// LightingGain on synthetic image pairs with a known light change: a
// smooth per-channel gain is recovered, pixels nobody sees keep gain 1, and
// an object that is not the source's (a different colour in a small patch)
// barely moves the gain of its window.

#include "plugins/recognition/pipeline/label_frame.h"

#include <gtest/gtest.h>

#include <random>

namespace rir::recognition {
namespace {

// A textured source image and the target under gain g(u) per channel:
// g varies linearly from `left` to `right` across the image.
void MakePair(cv::Size size, cv::Vec3f left, cv::Vec3f right, cv::Mat* source,
              cv::Mat* target) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> texture(60, 160);
  source->create(size, CV_8UC3);
  target->create(size, CV_8UC3);
  for (int v = 0; v < size.height; ++v) {
    for (int u = 0; u < size.width; ++u) {
      const float a = static_cast<float>(u) / (size.width - 1);
      for (int k = 0; k < 3; ++k) {
        const int s = texture(rng);
        const float g = (1 - a) * left[k] + a * right[k];
        source->at<cv::Vec3b>(v, u)[k] = static_cast<uint8_t>(s);
        target->at<cv::Vec3b>(v, u)[k] = cv::saturate_cast<uint8_t>(s * g);
      }
    }
  }
}

TEST(LightingGain, RecoversASmoothPerChannelGain) {
  cv::Mat source, target;
  const cv::Vec3f left(0.6f, 0.8f, 1.0f), right(0.9f, 1.1f, 1.3f);
  MakePair(cv::Size(320, 240), left, right, &source, &target);
  const cv::Mat seen = cv::Mat::ones(source.size(), CV_8UC1);
  const cv::Mat gain = LightingGain(target, source, seen, 33);
  ASSERT_EQ(gain.type(), CV_32FC3);
  ASSERT_EQ(gain.cols, 320 / kGainBlockPx);
  ASSERT_EQ(gain.rows, 240 / kGainBlockPx);
  // Away from the image border (the box filter reflects there), the gain
  // is the true one at the block's centre within 2 %.
  for (int bv = 8; bv < gain.rows - 8; bv += 5) {
    for (int bu = 8; bu < gain.cols - 8; bu += 5) {
      const float a = (bu * kGainBlockPx + 1.5f) / 319.0f;
      for (int k = 0; k < 3; ++k) {
        const float truth = (1 - a) * left[k] + a * right[k];
        EXPECT_NEAR(gain.at<cv::Vec3f>(bv, bu)[k], truth, 0.02f * truth)
            << "block " << bu << "," << bv << " channel " << k;
      }
    }
  }
}

TEST(LightingGain, UnseenWindowsKeepGainOneAndAPatchBarelyMovesIt) {
  cv::Mat source, target;
  MakePair(cv::Size(320, 240), cv::Vec3f(0.7f, 0.7f, 0.7f),
           cv::Vec3f(0.7f, 0.7f, 0.7f), &source, &target);
  cv::Mat seen = cv::Mat::zeros(source.size(), CV_8UC1);
  seen.colRange(0, 160).setTo(1);  // the right half nobody sees
  // A bright object in the target, 8x8 px, where the source saw the wall.
  target(cv::Rect(60, 100, 8, 8)).setTo(cv::Scalar(250, 250, 250));
  const cv::Mat gain = LightingGain(target, source, seen, 65);
  const cv::Vec3f far_right = gain.at<cv::Vec3f>(30, 75);
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(far_right[k], 1.0f);
  // The object's window holds 65 x 65 seen px; its 64 bright ones shift the
  // gain by a few percent, far from the 3.5x of the object itself.
  const cv::Vec3f at_object =
      gain.at<cv::Vec3f>(104 / kGainBlockPx, 64 / kGainBlockPx);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(at_object[k], 0.7f, 0.05f);
}

// The stay check: two cameras of 100x100 (20,000 pixels), object 5 warped
// on 1 % of them, object 6 on 0.2 %, object 7 nowhere.
TEST(ContradictedByStay, DropsAMotionOfAnObjectTheWarpsSeeStay) {
  std::vector<cv::Mat> warped = {cv::Mat::zeros(100, 100, CV_32SC1),
                                 cv::Mat::zeros(100, 100, CV_32SC1)};
  warped[0](cv::Rect(0, 0, 20, 10)).setTo(5);  // 200 px
  warped[1](cv::Rect(0, 0, 4, 10)).setTo(6);   // 40 px
  auto object = [](int32_t id, double moved_m) {
    RecognizedObject o;
    o.id = id;
    o.moved_m = moved_m;
    return o;
  };
  const std::vector<RecognizedObject> objects = {
      object(5, 0.50), object(5, 0.01), object(6, 0.50), object(7, 2.0)};
  LabelFrameOptions o;  // 0.5 % share, any motion
  EXPECT_EQ(ContradictedByStay(warped, objects, o),
            (std::vector<uint8_t>{1, 1, 0, 0}));
  o.stay_max_moved_m = 0.05;  // small motions kept
  EXPECT_EQ(ContradictedByStay(warped, objects, o),
            (std::vector<uint8_t>{1, 0, 0, 0}));
  o.stay_min_share = 0.001;  // 20 px: object 6 stayed too
  EXPECT_EQ(ContradictedByStay(warped, objects, o),
            (std::vector<uint8_t>{1, 0, 1, 0}));
  o.stay_min_share = 1.0;  // no check
  EXPECT_EQ(ContradictedByStay(warped, objects, o),
            (std::vector<uint8_t>{0, 0, 0, 0}));
}

}  // namespace
}  // namespace rir::recognition
