// Rendering throughput of the simulator at 640x480 on the kitchen place:
// the rasteriser alone, the sensor model alone, one camera image end to
// end, and whole rig frames (4 cameras) with 1 and 2 threads, noise on.
// items_per_second is camera images per second (goal: >= 30 on two cores).
//
//   sim_render_bench --benchmark_repetitions=5 \
//       --benchmark_report_aggregates_only=true
//
// Views cycle through the training path (a prime step through the frames),
// so every repetition sees the same mix of near walls, floor and furniture.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <iostream>

#include "plugins/sim/simulator.h"

namespace rir::sim {
namespace {

const Simulator& Kitchen(bool noise) {
  static Simulator* sims[2] = {nullptr, nullptr};
  Simulator*& sim = sims[noise ? 1 : 0];
  if (sim == nullptr) {
    auto path = ResolvePlacePath("kitchen");
    auto place =
        path.ok() ? LoadPlace(path.value()) : StatusOr<Place>(path.status());
    if (!place.ok()) {
      std::cerr << "sim_render_bench: " << place.status() << "\n";
      std::exit(1);
    }
    SimOptions opt;
    if (!noise) opt.sensor = SensorOptions::Ideal();
    auto created = Simulator::Create(place.value(), opt);
    if (!created.ok()) {
      std::cerr << "sim_render_bench: " << created.status() << "\n";
      std::exit(1);
    }
    sim = created.value().release();
  }
  return *sim;
}

// Frame i of a fixed tour through the path.
int64_t Tick(const Simulator& sim, int64_t i) {
  return (i * 37) % sim.NumFrames();
}

Rigid3d CameraPose(const Simulator& sim, int64_t i, size_t c) {
  return sim.WorldFromBase(Tick(sim, i)) *
         sim.true_rig().cameras[c].base_from_camera;
}

// Rasterisation and shading only (the ideal images).
void BM_Rasterize(benchmark::State& state) {
  const Simulator& sim = Kitchen(true);
  RenderOutput out;
  int64_t i = 0;
  for (auto _ : state) {
    const size_t c = static_cast<size_t>(i % 4);
    Render(sim.scene(), sim.true_rig().cameras[c], CameraPose(sim, i / 4, c),
           sim.lighting(), &out);
    benchmark::DoNotOptimize(out.color.data);
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Rasterize)->Unit(benchmark::kMillisecond);

// The sensor model on ideal images rendered once beforehand.
void BM_SensorModel(benchmark::State& state) {
  const Simulator& sim = Kitchen(true);
  std::vector<RenderOutput> ideal(8);
  for (size_t k = 0; k < ideal.size(); ++k) {
    Render(sim.scene(), sim.true_rig().cameras[k % 4],
           CameraPose(sim, k / 4, k % 4), sim.lighting(), &ideal[k]);
  }
  cv::Mat color, depth;
  int64_t i = 0;
  for (auto _ : state) {
    const RenderOutput& in = ideal[i % ideal.size()];
    ApplySensor(sim.options().sensor, sim.true_rig().cameras[i % 4], i, in,
                &color, &depth);
    benchmark::DoNotOptimize(depth.data);
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SensorModel)->Unit(benchmark::kMillisecond);

// Renders rig frames of `sim` along its fixed tour while `state` runs;
// items are camera images.
void TimeRigFrames(benchmark::State& state, const Simulator& sim) {
  int64_t i = 0;
  for (auto _ : state) {
    auto frame = sim.RenderFrame(Tick(sim, i++));
    if (!frame.ok()) {
      state.SkipWithError(frame.status().ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(frame->images[0].depth.data);
  }
  state.SetItemsProcessed(state.iterations() * 4);
}

// Whole rig frames (4 camera images each) through Simulator::RenderFrame,
// the path `rir sim` and sim/RenderPlace take; arg = threads (cameras of
// a frame in parallel), noise on.
void BM_RenderRigFrame(benchmark::State& state) {
  const Simulator& base = Kitchen(true);
  SimOptions opt = base.options();
  opt.threads = static_cast<int>(state.range(0));
  auto sim = Simulator::Create(base.place(), opt);
  if (!sim.ok()) {
    state.SkipWithError(sim.status().ToString().c_str());
    return;
  }
  TimeRigFrames(state, **sim);
}
BENCHMARK(BM_RenderRigFrame)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The same for the test phase (the evening revisit: its lamps, changed
// objects and its own path), 2 threads; arg = 1 for the default test
// changes, 0 for the mild variant.
void BM_RenderTestRigFrame(benchmark::State& state) {
  auto path = ResolvePlacePath("kitchen");
  auto place = path.ok() ? LoadPlace(*path, state.range(0) ? "" : "mild")
                         : StatusOr<Place>(path.status());
  if (!place.ok()) {
    state.SkipWithError(place.status().ToString().c_str());
    return;
  }
  SimOptions opt;
  opt.phase = Phase::kTest;
  opt.threads = 2;
  auto sim = Simulator::Create(*place, opt);
  if (!sim.ok()) {
    state.SkipWithError(sim.status().ToString().c_str());
    return;
  }
  TimeRigFrames(state, **sim);
}
BENCHMARK(BM_RenderTestRigFrame)
    ->Arg(0)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rir::sim

BENCHMARK_MAIN();
