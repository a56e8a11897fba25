// Loop candidate scoring at tea-area scale: the blocked dense
// products (FindLoopCandidates) against the library's exhaustive scorer
// (FindLoopCandidatesExhaustive: every pair by BowScore, the reference the
// tests compare with), on the same synthetic vectors: 500 words, ~60 % of
// them present per image as in the kitchen's real vectors. Arg: number of
// images (4 cameras per frame).
//
//   loop_search_bench --benchmark_filter='/2000'   # both scorers
//   loop_search_bench --benchmark_filter='Blocked/20000'

#include <benchmark/benchmark.h>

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

// Times `scorer` on state.range(0) images, one run per repetition.
template <typename Scorer>
void TimeScorer(benchmark::State& state, Scorer scorer) {
  const BowMatrix bow = SyntheticVectors(static_cast<int>(state.range(0)));
  const LoopSearchOptions o = Options();
  for (auto _ : state) {
    auto c = scorer(bow, o);
    benchmark::DoNotOptimize(c);
  }
  state.counters["pairs"] = 0.5 * bow.images * (bow.images - 1.0);
}

void BM_LoopSearchBlocked(benchmark::State& state) {
  TimeScorer(state, FindLoopCandidates);
}

// The reference scorer: every pair by BowScore, O(N^2) exact double sums.
void BM_LoopSearchExhaustive(benchmark::State& state) {
  TimeScorer(state, FindLoopCandidatesExhaustive);
}

void Sizes(benchmark::internal::Benchmark* b) {
  b->Arg(2000)->Arg(20000)->Unit(benchmark::kMillisecond)->Iterations(1);
}
BENCHMARK(BM_LoopSearchBlocked)->Apply(Sizes);
BENCHMARK(BM_LoopSearchExhaustive)->Apply(Sizes);

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
