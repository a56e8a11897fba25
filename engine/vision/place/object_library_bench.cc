// ObjectDescriptorIndex: build time over all clusters' descriptors and
// query time (2-NN, as testing's ratio test needs) of one test image's
// keypoints. Synthetic SIFT-range descriptors (uniform 0..255, rounded):
// the KD-tree's cost depends on the counts and dimension, and random
// descriptors are its hardest case (no structure to exploit).
//
//   build/engine/vision/object_library_bench --benchmark_repetitions=5 \
//     --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <random>

#include "engine/vision/place/object_library.h"

namespace rir {
namespace {

ObjectLibrary MakeLibrary(int objects, int clusters, int points) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> u(0, 255);
  ObjectLibrary lib;
  for (int o = 0; o < objects; ++o) {
    ObjectModel m;
    m.id = o + 1;
    for (int k = 0; k < clusters; ++k) {
      ObjectCluster c;
      c.points.assign(points, Eigen::Vector3f::Zero());
      c.descriptors.create(points, 128, CV_32F);
      for (int i = 0; i < points * 128; ++i) {
        c.descriptors.ptr<float>()[i] = static_cast<float>(u(rng));
      }
      m.clusters.push_back(std::move(c));
    }
    lib.objects.push_back(std::move(m));
  }
  return lib;
}

// Args: objects, clusters per object, points per cluster.
void BM_IndexBuild(benchmark::State& state) {
  const ObjectLibrary lib = MakeLibrary(state.range(0), state.range(1),
                                        state.range(2));
  for (auto _ : state) {
    auto index = ObjectDescriptorIndex::Build(lib);
    benchmark::DoNotOptimize(index);
  }
  state.counters["descriptors"] =
      static_cast<double>(state.range(0) * state.range(1) * state.range(2));
}
BENCHMARK(BM_IndexBuild)
    ->Args({20, 5, 500})
    ->Args({100, 5, 500})
    ->Unit(benchmark::kMillisecond);

// 1000 query descriptors (a test image's foreground keypoints), k = 2.
void BM_IndexQuery(benchmark::State& state) {
  const ObjectLibrary lib = MakeLibrary(state.range(0), state.range(1),
                                        state.range(2));
  auto index = ObjectDescriptorIndex::Build(lib);
  const ObjectLibrary queries = MakeLibrary(1, 1, 1000);
  for (auto _ : state) {
    auto m = index->Query(queries.objects[0].clusters[0].descriptors, 2);
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_IndexQuery)
    ->Args({20, 5, 500})
    ->Args({100, 5, 500})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
