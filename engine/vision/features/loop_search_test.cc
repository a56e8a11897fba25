#include "engine/vision/features/loop_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rir {
namespace {

// Images of a few "places": each a sparse non-negative unit vector near its
// place's prototype, so that scores range from ~0 to ~1 as real tf-idf
// vectors do; a few images are empty (a blocked camera).
BowMatrix PlaceVectors(int images, int words, int places, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<std::vector<float>> prototypes(places, std::vector<float>(words));
  for (auto& p : prototypes) {
    for (float& x : p) x = u(rng) < 0.3f ? u(rng) : 0.0f;
  }
  BowMatrix m;
  m.images = images;
  m.words = words;
  m.values.assign(static_cast<size_t>(images) * words, 0.0f);
  for (int i = 0; i < images; ++i) {
    if (i % 37 == 5) continue;  // empty
    const auto& p = prototypes[(i / 7) % places];
    float* row = m.values.data() + static_cast<size_t>(i) * words;
    double norm = 0;
    for (int w = 0; w < words; ++w) {
      row[w] =
          p[w] > 0 ? p[w] * (0.5f + u(rng)) : (u(rng) < 0.05f ? u(rng) : 0);
      norm += static_cast<double>(row[w]) * row[w];
    }
    for (int w = 0; w < words; ++w)
      row[w] /= static_cast<float>(std::sqrt(norm));
  }
  return m;
}

void ExpectSameCandidates(const std::vector<LoopCandidate>& got,
                          const std::vector<LoopCandidate>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].image_a, want[i].image_a) << "candidate " << i;
    EXPECT_EQ(got[i].image_b, want[i].image_b) << "candidate " << i;
    EXPECT_EQ(got[i].score, want[i].score) << "candidate " << i;
  }
}

TEST(LoopSearchTest, BlockedProductsSelectWhatTheExhaustiveScorerSelects) {
  const BowMatrix bow = PlaceVectors(700, 120, 9, 1);
  struct Case {
    int cameras, k, gap, block;
    double min_score;
  };
  for (const Case& c : {Case{4, 2, 5, 1024, 0.05}, Case{4, 2, 5, 97, 0.05},
                        Case{1, 3, 10, 64, 0.3}, Case{3, 1, 2, 700, 0.6},
                        Case{4, 5, 5, 33, 0.0}}) {
    LoopSearchOptions o;
    o.num_cameras = c.cameras;
    o.candidates_per_image = c.k;
    o.min_frame_gap = c.gap;
    o.block_images = c.block;
    o.min_score = c.min_score;
    auto fast = FindLoopCandidates(bow, o);
    ASSERT_TRUE(fast.ok()) << fast.status();
    const std::vector<LoopCandidate> slow =
        FindLoopCandidatesExhaustive(bow, o);
    EXPECT_GT(slow.size(), 100u);
    SCOPED_TRACE("cameras " + std::to_string(c.cameras) + " block " +
                 std::to_string(c.block));
    ExpectSameCandidates(*fast, slow);
    for (const LoopCandidate& l : *fast) {
      const int fa = l.image_a / c.cameras, fb = l.image_b / c.cameras;
      EXPECT_LT(l.image_a, l.image_b);
      EXPECT_NE(fa, fb);
      if (l.image_a % c.cameras == l.image_b % c.cameras) {
        EXPECT_GE(fb - fa, c.gap);
      }
      EXPECT_GE(l.score, c.min_score);
    }
  }
}

TEST(LoopSearchTest, BadInputIsReported) {
  BowMatrix bow = PlaceVectors(10, 8, 2, 2);
  LoopSearchOptions o;
  o.num_cameras = 0;
  auto r = FindLoopCandidates(bow, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("num_cameras"), std::string::npos);
  o.num_cameras = 2;
  bow.values.pop_back();
  r = FindLoopCandidates(bow, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("10 x 8 has 79 values"),
            std::string::npos)
      << r.status();
  EXPECT_TRUE(FindLoopCandidates(BowMatrix(), o).ok());
}

}  // namespace
}  // namespace rir
