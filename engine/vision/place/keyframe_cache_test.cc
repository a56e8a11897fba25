// KeyframeImageCache: the budget, least-recently-used eviction, one decode
// per keyframe under concurrent requests, errors not cached, and images
// that outlive their eviction.

#include "engine/vision/place/keyframe_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace rir {
namespace {

// A keyframe of one 100x100 camera: colour 30,000 B, depth 40,000 B,
// labels 40,000 B = 110,000 B. Its depth holds its frame number.
constexpr size_t kFrameBytes = 110000;

KeyframeImages MakeFrame(size_t frame) {
  KeyframeImages k;
  RgbdImage image;
  image.color = cv::Mat(100, 100, CV_8UC3, cv::Scalar(1, 2, 3));
  image.depth = cv::Mat(100, 100, CV_32FC1, cv::Scalar(float(frame)));
  k.images.push_back(image);
  k.labels.push_back(cv::Mat(100, 100, CV_32SC1, cv::Scalar(7)));
  return k;
}

// Budget in MiB holding `n` frames (and not n + 1).
double BudgetFor(double n) { return (n + 0.5) * kFrameBytes / (1024.0 * 1024.0); }

TEST(KeyframeImageCacheTest, CountsTheDecodedBytes) {
  EXPECT_EQ(MakeFrame(0).bytes(), kFrameBytes);
}

TEST(KeyframeImageCacheTest, KeepsTheMostRecentlyUsedWithinTheBudget) {
  std::atomic<int> decodes{0};
  KeyframeImageCache cache(
      10,
      [&](size_t f) -> StatusOr<KeyframeImages> {
        ++decodes;
        return MakeFrame(f);
      },
      BudgetFor(3));
  for (size_t f : {0, 1, 2}) ASSERT_TRUE(cache.Get(f).ok());
  EXPECT_EQ(decodes, 3);
  ASSERT_TRUE(cache.Get(0).ok());  // 0 is now the most recent; 1 the least
  EXPECT_EQ(decodes, 3);
  ASSERT_TRUE(cache.Get(3).ok());  // evicts 1
  EXPECT_EQ(decodes, 4);
  KeyframeCacheStats s = cache.stats();
  EXPECT_EQ(s.frames, 3u);
  EXPECT_EQ(s.bytes, 3 * kFrameBytes);
  EXPECT_EQ(s.evictions, 1);
  for (size_t f : {0, 2, 3}) ASSERT_TRUE(cache.Get(f).ok());
  EXPECT_EQ(decodes, 4);  // all three held
  StatusOr<std::shared_ptr<const KeyframeImages>> again = cache.Get(1);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(decodes, 5);  // 1 was read again
  EXPECT_EQ((*again)->images[0].depth.at<float>(5, 5), 1.0f);
  s = cache.stats();
  EXPECT_EQ(s.requests, 9);
  EXPECT_EQ(s.reads, 5);
  EXPECT_LE(s.peak_bytes, 4 * kFrameBytes);  // one over, before eviction
}

TEST(KeyframeImageCacheTest, AnEvictedImageStaysValidForItsHolder) {
  KeyframeImageCache cache(
      4, [](size_t f) -> StatusOr<KeyframeImages> { return MakeFrame(f); },
      BudgetFor(1));
  StatusOr<std::shared_ptr<const KeyframeImages>> held = cache.Get(2);
  ASSERT_TRUE(held.ok());
  ASSERT_TRUE(cache.Get(3).ok());  // evicts 2 from the cache
  EXPECT_EQ(cache.stats().frames, 1u);
  EXPECT_EQ((*held)->images[0].depth.at<float>(0, 0), 2.0f);
}

TEST(KeyframeImageCacheTest, ShrinkingTheBudgetEvictsAtOnce) {
  KeyframeImageCache cache(
      8, [](size_t f) -> StatusOr<KeyframeImages> { return MakeFrame(f); },
      0.0);  // no limit
  for (size_t f = 0; f < 8; ++f) ASSERT_TRUE(cache.Get(f).ok());
  EXPECT_EQ(cache.stats().frames, 8u);
  cache.SetBudgetMb(BudgetFor(2));
  EXPECT_EQ(cache.stats().frames, 2u);
  EXPECT_EQ(cache.stats().bytes, 2 * kFrameBytes);
}

TEST(KeyframeImageCacheTest, AFrameLargerThanTheBudgetIsStillServed) {
  KeyframeImageCache cache(
      2, [](size_t f) -> StatusOr<KeyframeImages> { return MakeFrame(f); },
      0.01);  // 10 KB: less than one frame
  ASSERT_TRUE(cache.Get(0).ok());
  ASSERT_TRUE(cache.Get(1).ok());
  EXPECT_EQ(cache.stats().frames, 1u);  // the latest only
}

TEST(KeyframeImageCacheTest, ErrorsAreReturnedAndNotCached) {
  int decodes = 0;
  bool fail = true;
  KeyframeImageCache cache(
      3,
      [&](size_t f) -> StatusOr<KeyframeImages> {
        ++decodes;
        if (fail) return DataLossError("cam0/depth/000001.png: truncated");
        return MakeFrame(f);
      },
      0.0);
  StatusOr<std::shared_ptr<const KeyframeImages>> r = cache.Get(1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("000001.png"), std::string::npos);
  fail = false;
  EXPECT_TRUE(cache.Get(1).ok());
  EXPECT_EQ(decodes, 2);
  r = cache.Get(3);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kOutOfRange);
}

TEST(KeyframeImageCacheTest, ConcurrentRequestsDecodeOnce) {
  std::atomic<int> decodes{0};
  KeyframeImageCache cache(
      2,
      [&](size_t f) -> StatusOr<KeyframeImages> {
        ++decodes;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        return MakeFrame(f);
      },
      0.0);
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int t = 0; t < 6; ++t) {
    threads.emplace_back([&] {
      StatusOr<std::shared_ptr<const KeyframeImages>> r = cache.Get(1);
      if (r.ok() && (*r)->images[0].depth.at<float>(0, 0) == 1.0f) ++ok;
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(ok, 6);
  EXPECT_EQ(decodes, 1);
  EXPECT_EQ(cache.stats().requests, 6);
}

}  // namespace
}  // namespace rir
