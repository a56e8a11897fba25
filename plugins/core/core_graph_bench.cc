// Per-tick cost of the engine on the cheapest real pipeline: core/Ticks ->
// core/Stride -> core/CountPackets, at 1 and 2 worker threads. The nodes do
// almost nothing, so this measures the scheduler's overhead per tick.
//
//   ninja -C BUILD core_graph_bench && BUILD/plugins/core/core_graph_bench

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "engine/runtime/graph.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/runtime/scheduler.h"

namespace rir {
namespace {

std::string GraphText(int64_t ticks) {
  return R"(
graph: core_bench
nodes:
  - name: clock
    type: core/Ticks
    outputs: {TICKS: ticks}
    params: {count: )" +
         std::to_string(ticks) + R"(}
  - name: stride
    type: core/Stride
    inputs: {IN: ticks}
    outputs: {OUT: kept}
  - name: count
    type: core/CountPackets
    inputs: {IN: kept}
    outputs: {COUNT: n}
)";
}

void BM_CorePipeline(benchmark::State& state) {
  static const bool loaded = [] {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("core", NodeRegistry::Global());
    if (!info.ok())
      std::fprintf(stderr, "%s\n", info.status().ToString().c_str());
    return info.ok();
  }();
  if (!loaded) {
    state.SkipWithError("cannot load the core plugin");
    return;
  }
  const int64_t ticks = state.range(0);
  Diagnostics diags;
  GraphConfig config = ParseGraphString(GraphText(ticks), "bench", &diags);
  ValidatedGraph graph = ValidateGraph(config, NodeRegistry::Global(), &diags);
  if (!diags.empty()) {
    state.SkipWithError(diags.ToString().c_str());
    return;
  }
  RunOptions options;
  options.threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    RunReport report;
    Status status = RunGraph(graph, options, &report);
    if (!status.ok()) {
      state.SkipWithError(status.ToString().c_str());
      return;
    }
    benchmark::DoNotOptimize(report.ticks);
  }
  state.SetItemsProcessed(state.iterations() * ticks);
  state.SetLabel("items = ticks");
}

BENCHMARK(BM_CorePipeline)
    ->ArgNames({"ticks", "threads"})
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
