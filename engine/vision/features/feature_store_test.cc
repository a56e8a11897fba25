#include "engine/vision/features/feature_store.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <random>
#include <thread>

namespace rir {
namespace {

// Random features of n keypoints with the given descriptor type.
LiftedFeatures Random(int n, int type, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> px(0.0f, 640.0f);
  std::uniform_real_distribution<double> m(-3.0, 3.0);
  LiftedFeatures f;
  f.num_detected = n + 7;
  for (int i = 0; i < n; ++i) {
    f.keypoints.emplace_back(px(rng), px(rng), 3.5f + i, 10.0f * i, 0.01f * i,
                             i % 5, -1);
    f.points_camera.emplace_back(m(rng), m(rng), m(rng) + 4.0);
  }
  f.descriptors.create(n, 128, type);
  if (n == 0) return f;
  cv::randu(f.descriptors, 0, 256);
  if (type == CV_32F) {  // integer-valued, as SIFT's
    f.descriptors.convertTo(f.descriptors, CV_32S);
    f.descriptors.convertTo(f.descriptors, CV_32F);
  }
  return f;
}

void ExpectSame(const LiftedFeatures& a, const LiftedFeatures& b) {
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  EXPECT_EQ(a.num_detected, b.num_detected);
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    EXPECT_EQ(a.keypoints[i].pt, b.keypoints[i].pt);
    EXPECT_EQ(a.keypoints[i].size, b.keypoints[i].size);
    EXPECT_EQ(a.keypoints[i].angle, b.keypoints[i].angle);
    EXPECT_EQ(a.keypoints[i].response, b.keypoints[i].response);
    EXPECT_EQ(a.keypoints[i].octave, b.keypoints[i].octave);
    EXPECT_EQ(a.points_camera[i], b.points_camera[i]);
  }
  ASSERT_EQ(a.descriptors.type(), b.descriptors.type());
  ASSERT_EQ(a.descriptors.size(), b.descriptors.size());
  if (!a.descriptors.empty()) {
    EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), 0.0);
  }
}

TEST(FeatureStoreTest, RoundTripsExactlyAndKeepsTheCacheWithinItsBudget) {
  const std::vector<LiftedFeatures> images = {
      Random(1000, CV_8U, 1), Random(300, CV_32F, 2), Random(0, CV_8U, 3),
      Random(800, CV_8U, 4)};
  // Room for about one 1000-keypoint image: most reads come from the file.
  const size_t budget = FeatureStore::MemoryBytes(images[0]) + 1000;
  auto store = FeatureStore::Create(::testing::TempDir(), budget);
  ASSERT_TRUE(store.ok()) << store.status();
  for (size_t i = 0; i < images.size(); ++i) {
    StatusOr<int64_t> id = (*store)->Put(images[i]);
    ASSERT_TRUE(id.ok()) << id.status();
    EXPECT_EQ(*id, static_cast<int64_t>(i));
  }
  EXPECT_EQ((*store)->size(), 4);
  // 1000 keypoints of CV_8U: header + 28 + 24 + 128 bytes each.
  EXPECT_GT((*store)->file_bytes(), 1000 * 180);
  for (int round = 0; round < 2; ++round) {
    for (size_t i = 0; i < images.size(); ++i) {
      auto f = (*store)->Get(static_cast<int64_t>(i));
      ASSERT_TRUE(f.ok()) << f.status();
      ExpectSame(**f, images[i]);
      EXPECT_LE((*store)->cached_bytes(), budget);
    }
  }
  // Eight reads of four images that do not fit together: most missed.
  EXPECT_GE((*store)->reads_from_file(), 6);
  // The same image twice in a row is served from the cache.
  const int64_t before = (*store)->reads_from_file();
  ASSERT_TRUE((*store)->Get(1).ok());
  ASSERT_TRUE((*store)->Get(1).ok());
  EXPECT_EQ((*store)->reads_from_file(), before + 1);
}

TEST(FeatureStoreTest, MovedImagesAreCachedAndReadBackWithoutTheFile) {
  const LiftedFeatures a = Random(500, CV_8U, 5), b = Random(400, CV_8U, 6);
  auto store = FeatureStore::Create(::testing::TempDir(), 1 << 20);
  ASSERT_TRUE(store.ok()) << store.status();
  LiftedFeatures moved_a = a, moved_b = b;
  ASSERT_TRUE((*store)->Put(std::move(moved_a)).ok());
  ASSERT_TRUE((*store)->Put(std::move(moved_b)).ok());
  EXPECT_EQ((*store)->cached_bytes(),
            FeatureStore::MemoryBytes(a) + FeatureStore::MemoryBytes(b));
  auto fa = (*store)->Get(0);
  auto fb = (*store)->Get(1);
  ASSERT_TRUE(fa.ok() && fb.ok());
  ExpectSame(**fa, a);
  ExpectSame(**fb, b);
  EXPECT_EQ((*store)->reads_from_file(), 0);
  // The file holds them too: a store too small to cache reads them back.
  auto small = FeatureStore::Create(::testing::TempDir(), 10);
  ASSERT_TRUE(small.ok());
  LiftedFeatures again = a;
  ASSERT_TRUE((*small)->Put(std::move(again)).ok());
  auto fs = (*small)->Get(0);
  ASSERT_TRUE(fs.ok()) << fs.status();
  ExpectSame(**fs, a);
  EXPECT_EQ((*small)->reads_from_file(), 1);
}

TEST(FeatureStoreTest, ConcurrentWritersAndReadersSeeEveryImage) {
  auto store = FeatureStore::Create(::testing::TempDir(), 1 << 20);
  ASSERT_TRUE(store.ok()) << store.status();
  std::vector<LiftedFeatures> images;
  for (uint32_t i = 0; i < 40; ++i) images.push_back(Random(50 + i, CV_8U, i));
  std::vector<int64_t> ids(images.size(), -1);
  std::vector<std::thread> writers;
  for (int t = 0; t < 2; ++t) {
    writers.emplace_back([&, t] {
      for (size_t i = t; i < images.size(); i += 2) {
        StatusOr<int64_t> id = (*store)->Put(images[i]);
        if (id.ok()) ids[i] = *id;
      }
    });
  }
  for (std::thread& w : writers) w.join();
  std::vector<std::thread> readers;
  for (int t = 0; t < 2; ++t) {
    readers.emplace_back([&] {
      for (size_t i = 0; i < images.size(); ++i) {
        auto f = (*store)->Get(ids[i]);
        ASSERT_TRUE(f.ok()) << f.status();
        ExpectSame(**f, images[i]);
      }
    });
  }
  for (std::thread& r : readers) r.join();
}

TEST(FeatureStoreTest, BadInputIsReportedAndTheFileIsRemoved) {
  EXPECT_FALSE(FeatureStore::Create("/nonexistent/dir", 1000).ok());
  std::string path;
  {
    auto store = FeatureStore::Create(::testing::TempDir(), 1000);
    ASSERT_TRUE(store.ok()) << store.status();
    path = (*store)->path();
    EXPECT_TRUE(std::filesystem::exists(path));
    LiftedFeatures bad = Random(10, CV_8U, 1);
    bad.points_camera.pop_back();
    StatusOr<int64_t> id = (*store)->Put(bad);
    ASSERT_FALSE(id.ok());
    EXPECT_NE(id.status().message().find("10 keypoints, 9 points"),
              std::string::npos)
        << id.status();
    EXPECT_EQ((*store)->size(), 0);
    auto missing = (*store)->Get(3);
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.status().message().find("image 3"), std::string::npos);
    // An image larger than the whole cache is returned, not cached.
    ASSERT_TRUE((*store)->Put(Random(100, CV_8U, 2)).ok());
    auto big = (*store)->Get(0);
    ASSERT_TRUE(big.ok());
    EXPECT_EQ((*big)->keypoints.size(), 100u);
    EXPECT_EQ((*store)->cached_bytes(), 0u);
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

// Coarse depth maps of a random depth image (MakeCoarseDepth), with holes.
std::vector<CoarseDepth> RandomCoarse(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> z(0.5f, 4.0f);
  cv::Mat depth(120, 160, CV_32F);
  for (int i = 0; i < depth.rows; ++i) {
    for (int j = 0; j < depth.cols; ++j) {
      depth.at<float>(i, j) = (i / 20 + j / 20) % 3 == 0 ? 0.0f : z(rng);
    }
  }
  // Camera 1 had no depth: an empty map.
  return {MakeCoarseDepth(depth), CoarseDepth{}, MakeCoarseDepth(depth, 20)};
}

void ExpectSameMaps(const std::vector<CoarseDepth>& a,
                    const std::vector<CoarseDepth>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t c = 0; c < a.size(); ++c) {
    EXPECT_EQ(a[c].cell_px, b[c].cell_px);
    ASSERT_EQ(a[c].empty(), b[c].empty());
    if (a[c].empty()) continue;
    ASSERT_EQ(a[c].min_med_max.size(), b[c].min_med_max.size());
    ASSERT_EQ(b[c].min_med_max.type(), CV_32FC3);
    EXPECT_EQ(std::memcmp(a[c].min_med_max.data, b[c].min_med_max.data,
                          a[c].min_med_max.total() * 12),
              0);
  }
}

TEST(FeatureStoreTest, CoarseDepthRoundTripsThroughTheFileAndTheCache) {
  const std::vector<CoarseDepth> maps = RandomCoarse(5);
  ASSERT_GT(maps[0].min_med_max.total(), 100u);
  for (const size_t cache_bytes : {size_t{0}, size_t{1} << 20}) {
    auto store = FeatureStore::Create(::testing::TempDir(), cache_bytes);
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE((*store)->Put(Random(20, CV_8U, 3)).ok());  // id 0
    auto copy = maps;
    StatusOr<int64_t> id = (*store)->PutCoarseDepth(std::move(copy));
    ASSERT_TRUE(id.ok()) << id.status();
    EXPECT_EQ(*id, 1);
    auto back = (*store)->GetCoarseDepth(*id);
    ASSERT_TRUE(back.ok()) << back.status();
    ExpectSameMaps(maps, **back);
    // Without a cache the maps come from the file; with one, never.
    EXPECT_EQ((*store)->reads_from_file(), cache_bytes == 0 ? 1 : 0);
    EXPECT_EQ((*store)->cached_bytes() > 0, cache_bytes > 0);
    // Ids of the other kind are errors that say so.
    auto wrong = (*store)->GetCoarseDepth(0);
    ASSERT_FALSE(wrong.ok());
    EXPECT_NE(wrong.status().message().find("holds features"),
              std::string::npos)
        << wrong.status();
    EXPECT_FALSE((*store)->Get(1).ok());
  }
}

TEST(FeatureStoreTest, BadCoarseDepthIsReportedAndNothingIsWritten) {
  auto store = FeatureStore::Create(::testing::TempDir(), 1 << 20);
  ASSERT_TRUE(store.ok()) << store.status();
  std::vector<CoarseDepth> bad(2);
  bad[1].min_med_max = cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  StatusOr<int64_t> id = (*store)->PutCoarseDepth(std::move(bad));
  ASSERT_FALSE(id.ok());
  EXPECT_NE(id.status().message().find("coarse depth map 1"), std::string::npos)
      << id.status();
  EXPECT_EQ((*store)->size(), 0);
  EXPECT_EQ((*store)->file_bytes(), 0);
  EXPECT_FALSE((*store)->GetCoarseDepth(0).ok());
}

}  // namespace
}  // namespace rir
