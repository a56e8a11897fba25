#include "engine/vision/features/vocabulary.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <random>

namespace rir {
namespace {

// Images whose descriptors are noisy copies of a few "places" (each place
// 40 distinct prototype descriptors, integers 0..255 as SIFT's): images of
// the same place must score far higher with each other than across places.
std::vector<cv::Mat> PlaceImages(int places, int images_per_place) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> value(0, 255), jitter(-6, 6);
  std::vector<cv::Mat> prototypes;
  for (int p = 0; p < places; ++p) {
    cv::Mat proto(40, 128, CV_8U);
    for (int r = 0; r < proto.rows; ++r) {
      for (int c = 0; c < 128; ++c) proto.at<uchar>(r, c) = value(rng);
    }
    prototypes.push_back(proto);
  }
  std::vector<cv::Mat> images;
  for (int p = 0; p < places; ++p) {
    for (int i = 0; i < images_per_place; ++i) {
      cv::Mat d(40, 128, CV_8U);
      for (int r = 0; r < d.rows; ++r) {
        for (int c = 0; c < 128; ++c) {
          d.at<uchar>(r, c) = cv::saturate_cast<uchar>(
              prototypes[p].at<uchar>(r, c) + jitter(rng));
        }
      }
      images.push_back(d);
    }
  }
  return images;
}

TEST(VocabularyTest, ByteAndFloatDescriptorsGiveTheSameWordsAndScores) {
  const std::vector<cv::Mat> bytes = PlaceImages(5, 4);
  std::vector<cv::Mat> floats;
  for (const cv::Mat& d : bytes) {
    cv::Mat f;
    d.convertTo(f, CV_32F);
    floats.push_back(f);
  }
  std::vector<BowVector> bow_bytes, bow_floats;
  auto vb = Vocabulary::Train(bytes, 100, 20000, 1, &bow_bytes);
  auto vf = Vocabulary::Train(floats, 100, 20000, 1, &bow_floats);
  ASSERT_TRUE(vb.ok()) << vb.status();
  ASSERT_TRUE(vf.ok()) << vf.status();
  ASSERT_EQ(bow_bytes.size(), bytes.size());
  for (size_t i = 0; i < bytes.size(); ++i) {
    EXPECT_EQ(bow_bytes[i], bow_floats[i]) << "image " << i;
    // Transform gives what Train gave, for either type.
    EXPECT_EQ(vb->Transform(bytes[i]), bow_bytes[i]);
    EXPECT_EQ(vb->Transform(floats[i]), bow_bytes[i]);
  }
  // Same place scores high, other places low: every same-place pair above
  // twice the best cross-place pair.
  double same_min = 1, cross_max = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    for (size_t j = 0; j < bytes.size(); ++j) {
      if (i == j) continue;
      const double s = BowScore(bow_bytes[i], bow_bytes[j]);
      if (i / 4 == j / 4) {
        same_min = std::min(same_min, s);
      } else {
        cross_max = std::max(cross_max, s);
      }
    }
  }
  EXPECT_GT(same_min, 0.5);
  EXPECT_GT(same_min, 2 * cross_max);
}

TEST(VocabularyTest, StreamingTrainingGivesTheSameVectorsDenseAndSparse) {
  const std::vector<cv::Mat> images = PlaceImages(6, 5);
  std::vector<BowVector> sparse;
  auto held = Vocabulary::Train(images, 60, 500, 3, &sparse);
  ASSERT_TRUE(held.ok()) << held.status();
  // Streamed: each image fetched at most twice (sampled, then its words).
  std::vector<int> rows, fetches(images.size(), 0);
  for (const cv::Mat& d : images) rows.push_back(d.rows);
  std::mutex mutex;
  const DescriptorSource source = [&](int i) -> StatusOr<cv::Mat> {
    std::lock_guard<std::mutex> lock(mutex);
    ++fetches[i];
    return images[i].clone();
  };
  std::vector<BowVector> streamed;
  BowMatrix dense;
  auto v = Vocabulary::Train(rows, source, 60, 500, 3, &streamed, &dense);
  ASSERT_TRUE(v.ok()) << v.status();
  for (int f : fetches) EXPECT_LE(f, 2);
  ASSERT_EQ(dense.images, static_cast<int>(images.size()));
  ASSERT_EQ(dense.words, 60);
  for (size_t i = 0; i < images.size(); ++i) {
    EXPECT_EQ(streamed[i], sparse[i]) << "image " << i;
    for (int w = 0; w < dense.words; ++w) {
      const auto it = sparse[i].find(w);
      EXPECT_EQ(dense.Row(i)[w], it == sparse[i].end() ? 0.0f : it->second);
    }
    // Dense scores are bit-identical to the sparse ones.
    for (size_t j = 0; j < images.size(); ++j) {
      EXPECT_EQ(BowScore(dense, i, j), BowScore(sparse[i], sparse[j]));
    }
  }
  // A failing source is reported with the image.
  const DescriptorSource broken = [&](int i) -> StatusOr<cv::Mat> {
    if (i == 7) return DataLossError("short read");
    return images[i];
  };
  auto failed = Vocabulary::Train(rows, broken, 60, 100000, 3, nullptr);
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.status().ToString().find("image 7"), std::string::npos)
      << failed.status();
}

TEST(VocabularyTest, BadInputIsReported) {
  EXPECT_FALSE(Vocabulary::Train({cv::Mat(10, 128, CV_8U)}, 1).ok());
  auto few = Vocabulary::Train({cv::Mat(10, 128, CV_8U, cv::Scalar(3))}, 50);
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.status().message().find("fewer than num_words"),
            std::string::npos);
  auto wrong = Vocabulary::Train({cv::Mat(100, 64, CV_8U, cv::Scalar(3))}, 5);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("image 0"), std::string::npos);
  EXPECT_FALSE(
      Vocabulary::Train({cv::Mat(100, 128, CV_16U, cv::Scalar(3))}, 5).ok());
}

}  // namespace
}  // namespace rir
