// Engine overhead and scaling.
//
//   BM_Chain/threads:T       a source and 10 trivial serial nodes over 100k
//                            ticks; `per_node_tick` is wall time per node per
//                            tick (goals: < 5 us, and T=2 no slower than
//                            T=1).
//   BM_CpuParallel/threads:T a CPU-bound parallel node over 64 ticks; compare
//                            the real times of T=1 and T=2 (goal >= 1.8x).
//   BM_SerialStages/threads:T a source and 4 CPU-bound serial nodes (about
//                            50 us a call) over 2000 ticks: ticks pipeline
//                            through the stages, so T=2 is faster than T=1.
//
//   engine_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "engine/runtime/graph.h"
#include "engine/runtime/node_registry.h"
#include "engine/runtime/scheduler.h"

namespace rir {
namespace {

class Ticks : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("bench/Ticks", "Emits the tick number.");
    c.Output(StreamPort<int64_t>("OUT", "tick numbers"));
    c.params.Int("count", 1000, "ticks").Min(0);
    return c;
  }
  Status Process(NodeContext& ctx) override {
    if (ctx.tick() >= ctx.params().GetInt("count")) return Status::Stop();
    return ctx.EmitAt<int64_t>("OUT", ctx.tick(), ctx.tick(), 0.0);
  }
};

// Forwards the input packet (no copy of the payload).
class Pass : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("bench/Pass", "Forwards its input.");
    c.Input(StreamPort<int64_t>("IN", "numbers"));
    c.Output(StreamPort<int64_t>("OUT", "the same numbers"));
    return c;
  }
  Status Process(NodeContext& ctx) override {
    return ctx.EmitPacket("OUT", ctx.InputPacket("IN"));
  }
};

// The integer work of Spin and SerialSpin: n rounds of an FNV-style mix.
int64_t Burn(int64_t x, int64_t n) {
  uint64_t h = static_cast<uint64_t>(x) + 1469598103934665603ull;
  for (int64_t i = 0; i < n; ++i) h = (h ^ (h >> 7)) * 1099511628211ull;
  return static_cast<int64_t>(h);
}

// CPU-bound and stateless: a fixed amount of integer work per tick.
class Spin : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("bench/Spin", "Burns CPU.");
    c.Input(StreamPort<int64_t>("IN", "numbers"));
    c.Output(StreamPort<int64_t>("OUT", "a hash of the work"));
    c.params.Int("iterations", 2000000, "loop iterations per tick").Min(1);
    c.concurrency = Concurrency::kParallel;
    return c;
  }
  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const int64_t* x, ctx.Input<int64_t>("IN"));
    return ctx.Emit<int64_t>("OUT",
                             Burn(*x, ctx.params().GetInt("iterations")));
  }
};

// The same work as Spin, but serial: one call at a time.
class SerialSpin : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("bench/SerialSpin", "Burns CPU, one call at a time.");
    c.Input(StreamPort<int64_t>("IN", "numbers"));
    c.Output(StreamPort<int64_t>("OUT", "a hash of the work"));
    c.params.Int("iterations", 20000, "loop iterations per tick").Min(1);
    return c;
  }
  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const int64_t* x, ctx.Input<int64_t>("IN"));
    return ctx.Emit<int64_t>("OUT",
                             Burn(*x, ctx.params().GetInt("iterations")));
  }
};

NodeRegistry& BenchRegistry() {
  static NodeRegistry* registry = [] {
    auto* r = new NodeRegistry();
    for (Status s : {r->Register<Ticks>(), r->Register<Pass>(),
                     r->Register<Spin>(), r->Register<SerialSpin>()}) {
      if (!s.ok()) {
        std::fprintf(stderr, "engine_bench: %s\n", s.ToString().c_str());
        std::exit(1);
      }
    }
    return r;
  }();
  return *registry;
}

// A validated graph with its config kept alive.
struct Graph {
  GraphConfig config;
  ValidatedGraph graph;
};

std::unique_ptr<Graph> Build(const std::string& yaml) {
  auto g = std::make_unique<Graph>();
  Diagnostics diags;
  g->config = ParseGraphString(yaml, "bench.yaml", &diags);
  if (diags.empty())
    g->graph = ValidateGraph(g->config, BenchRegistry(), &diags);
  if (!diags.empty()) {
    std::fprintf(stderr, "engine_bench: %s\n", diags.ToString().c_str());
    std::exit(1);
  }
  return g;
}

// A source of `ticks` ticks and `stages` nodes of `type` in a chain
// (src -> n1 -> ... -> n<stages>).
std::unique_ptr<Graph> BuildChain(int64_t ticks, int stages,
                                  const std::string& type) {
  std::string yaml =
      "nodes:\n  - {name: src, type: bench/Ticks, outputs: "
      "{OUT: s0}, params: {count: " +
      std::to_string(ticks) + "}}\n";
  for (int i = 1; i <= stages; ++i) {
    yaml += "  - {name: n" + std::to_string(i) + ", type: " + type +
            ", inputs: {IN: s" + std::to_string(i - 1) + "}, outputs: {OUT: s" +
            std::to_string(i) + "}}\n";
  }
  return Build(yaml);
}

// Runs the graph once per benchmark iteration on `threads:` (the
// benchmark's argument) threads.
void RunIterations(benchmark::State& state, const Graph& g) {
  RunOptions options;
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    RunReport report;
    Status status = RunGraph(g.graph, options, &report);
    if (!status.ok()) {
      state.SkipWithError(status.ToString().c_str());
      break;
    }
  }
}

constexpr int kChainNodes = 10;
constexpr int64_t kChainTicks = 100000;

void BM_Chain(benchmark::State& state) {
  auto g = BuildChain(kChainTicks, kChainNodes, "bench/Pass");
  RunIterations(state, *g);
  // Seconds per (node, tick): the source counts as a node too.
  state.counters["per_node_tick"] =
      benchmark::Counter(static_cast<double>((kChainNodes + 1) * kChainTicks),
                         benchmark::Counter::kIsIterationInvariantRate |
                             benchmark::Counter::kInvert);
}
BENCHMARK(BM_Chain)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_CpuParallel(benchmark::State& state) {
  auto g = Build(R"(nodes:
  - {name: src, type: bench/Ticks, outputs: {OUT: raw}, params: {count: 64}}
  - {name: spin, type: bench/Spin, inputs: {IN: raw}, outputs: {OUT: h}}
  - {name: end, type: bench/Pass, inputs: {IN: h}}
)");
  RunIterations(state, *g);
  state.counters["ticks_per_s"] =
      benchmark::Counter(64, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_CpuParallel)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

constexpr int kStages = 4;
constexpr int64_t kStageTicks = 2000;

void BM_SerialStages(benchmark::State& state) {
  auto g = BuildChain(kStageTicks, kStages, "bench/SerialSpin");
  RunIterations(state, *g);
  state.counters["ticks_per_s"] = benchmark::Counter(
      kStageTicks, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SerialStages)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace rir

BENCHMARK_MAIN();
