// Loop candidate scoring at tea-area scale: the blocked dense
// products (FindLoopCandidates) against the scorer they replaced, sparse
// std::map tf-idf vectors walked pair by pair (a LoopPairs loop,
// reproduced here as the baseline), on the same synthetic vectors:
// 500 words, ~60 % of them present per image as in the kitchen's real
// vectors. Arg: number of images (4 cameras per frame).
//
//   loop_search_bench --benchmark_filter='/2000'   # both scorers
//   loop_search_bench --benchmark_filter='Blocked/20000'

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/vision/features/loop_search.h"

namespace rir {
namespace {

BowMatrix SyntheticVectors(int images) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  BowMatrix m;
  m.images = images;
  m.words = 500;
  m.values.assign(static_cast<size_t>(images) * m.words, 0.0f);
  for (int i = 0; i < images; ++i) {
    float* row = m.values.data() + static_cast<size_t>(i) * m.words;
    double norm = 0;
    for (int w = 0; w < m.words; ++w) {
      if (u(rng) < 0.6f) row[w] = u(rng) * u(rng);
      norm += static_cast<double>(row[w]) * row[w];
    }
    for (int w = 0; w < m.words; ++w) {
      row[w] = static_cast<float>(row[w] / std::sqrt(norm));
    }
  }
  return m;
}

LoopSearchOptions Options() {
  LoopSearchOptions o;
  o.num_cameras = 4;
  o.candidates_per_image = 2;
  o.min_score = 0.05;
  o.min_frame_gap = 5;
  o.num_threads = 1;
  return o;
}

void BM_LoopSearchBlocked(benchmark::State& state) {
  const BowMatrix bow = SyntheticVectors(static_cast<int>(state.range(0)));
  const LoopSearchOptions o = Options();
  for (auto _ : state) {
    auto c = FindLoopCandidates(bow, o);
    benchmark::DoNotOptimize(c);
  }
  state.counters["pairs"] = 0.5 * bow.images * (bow.images - 1.0);
}

// The baseline scorer: sparse maps, every pair by BowScore.
void BM_LoopSearchSparseMaps(benchmark::State& state) {
  const BowMatrix bow = SyntheticVectors(static_cast<int>(state.range(0)));
  const LoopSearchOptions o = Options();
  std::vector<BowVector> sparse(bow.images);
  for (int i = 0; i < bow.images; ++i) {
    for (int w = 0; w < bow.words; ++w) {
      if (bow.Row(i)[w] != 0) sparse[i][w] = bow.Row(i)[w];
    }
  }
  for (auto _ : state) {
    std::vector<LoopCandidate> out, mine;
    for (int b = 0; b < bow.images; ++b) {
      mine.clear();
      const int fb = b / o.num_cameras, cb = b % o.num_cameras;
      for (int a = 0; a < b; ++a) {
        const int fa = a / o.num_cameras, ca = a % o.num_cameras;
        if (fa == fb || (ca == cb && fb - fa < o.min_frame_gap)) continue;
        const double s = BowScore(sparse[a], sparse[b]);
        if (s >= o.min_score) mine.push_back({a, b, s});
      }
      const size_t k = std::min<size_t>(mine.size(), o.candidates_per_image);
      std::partial_sort(mine.begin(), mine.begin() + k, mine.end(),
                        [](const LoopCandidate& x, const LoopCandidate& y) {
                          return x.score > y.score;
                        });
      out.insert(out.end(), mine.begin(), mine.begin() + k);
    }
    benchmark::DoNotOptimize(out);
  }
  state.counters["pairs"] = 0.5 * bow.images * (bow.images - 1.0);
}

BENCHMARK(BM_LoopSearchBlocked)
    ->Arg(2000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_LoopSearchSparseMaps)
    ->Arg(2000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
