#pragma once
// Internal to the scheduler (not a public API): the run plan derived from a
// ValidatedGraph, the state shared by the phases of one run, and the two
// executors (the DAG of once-called nodes, and the stream pipeline).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/runtime/duration_stats.h"
#include "engine/runtime/graph.h"
#include "engine/runtime/node.h"
#include "engine/runtime/progress.h"
#include "engine/runtime/report.h"
#include "engine/runtime/scheduler.h"
#include "engine/runtime/scheduler_internal.h"
#include "engine/runtime/trace.h"

namespace rir::internal {

// When a node runs: side nodes whose side inputs all come from phase-1
// nodes run first; sources and stream nodes form the pipeline; collectors
// and the side nodes that depend on them run after the streams ended. With
// a run cache (run_cache_plan.h) a node may not run at all (its side values
// are reused, or nothing that runs needs it), and a source whose stream
// nothing needs is only opened, for its side values.
enum class Phase {
  kNotRun = 0,
  kBefore = 1,
  kStream = 2,
  kAfter = 3,
  kOpenOnly = 4
};

struct PlanNode {
  const ValidatedNode* vn = nullptr;
  std::string name, type, label;
  NodeRole role = NodeRole::kSide;
  bool parallel = false;
  bool drop_tick = false;
  Phase phase = Phase::kBefore;
  PortTable ports;
  std::vector<int> stream_preds;  // producers of non-collect stream inputs
  std::vector<int> stream_succs;  // inverse of stream_preds
  std::vector<int> side_preds;    // producers of side inputs
};

struct Plan {
  std::vector<PlanNode> nodes;         // topological order of the graph
  std::vector<std::string> streams;    // stream id -> name
  std::vector<int> stream_producer;    // stream id -> plan node
  std::vector<bool> stream_is_side;    // stream id -> side value?
  std::vector<bool> stream_collected;  // stream id -> a collector takes it
};

// Builds the plan. Fails on wiring that ValidateGraph should have rejected
// (unknown stream, a stream node fed by a collector's side output).
Status BuildPlan(const ValidatedGraph& graph, Plan* plan);

// A mutex that can sit in a vector: a copy is a new, unlocked mutex.
struct AccumMutex {
  AccumMutex() = default;
  AccumMutex(const AccumMutex&) {}
  AccumMutex& operator=(const AccumMutex&) { return *this; }
  std::mutex mu;
};

// Per-node measurements, merged under their own `lock.mu` (nodes on
// different threads do not wait for each other).
struct NodeAccum {
  AccumMutex lock;
  int64_t calls = 0;
  DurationStats durations;  // of the Process calls
  int64_t packets_in = 0, packets_out = 0, dropped_ticks = 0;
  std::map<std::string, double> counters;
  std::vector<NodeStatusEntry> status;  // NodeContext::SetStatus, capped
  int64_t status_dropped = 0;           // statuses past the cap
};

struct RunCacheState;  // run_cache_plan.h

struct RunState {
  Plan plan;
  std::shared_ptr<RunCacheState> cache;  // null without a run cache
  RunOptions options;
  int threads = 1;
  std::chrono::steady_clock::time_point start;
  std::vector<std::unique_ptr<Node>> instances;  // per plan node
  std::vector<bool> opened;
  // Side values by stream id (empty until set) and whole collected streams.
  std::vector<Packet> side_values;
  std::vector<std::vector<Packet>> collected;
  // Side inputs of each node, fixed when it is opened (per input index).
  std::vector<std::vector<Packet>> side_inputs;
  std::vector<NodeAccum> accum;
  std::unique_ptr<TraceRecorder> trace;  // null without trace_path
  std::unique_ptr<ProgressLine> progress;
  std::atomic<int64_t> expected_ticks{0};
  std::mutex mu;  // guards side_values, opened

  double SinceStartUs(std::chrono::steady_clock::time_point t) const {
    return std::chrono::duration<double, std::micro>(t - start).count();
  }
  // Records one call's measurements and trace event (locks the node's
  // accum lock).
  void RecordCall(int node, int64_t tick, const char* call,
                  std::chrono::steady_clock::time_point begin,
                  std::chrono::steady_clock::time_point end, CallContext* ctx,
                  int64_t packets_in);
  // Creates and opens node `i` (side inputs captured first). Thread-safe.
  Status Open(int i);
  // Closes an opened node; `run_failed` is what its run_failed() says.
  Status Close(int i, bool run_failed);
  // Sets the side value of output `out` of `node` (once). Thread-safe.
  Status SetSide(int node, int out, Packet packet);
  void RaiseExpectedTicks(int64_t total);
  // Records a status of `node` (locks its accum lock) and shows it on the
  // progress line.
  void SetStatus(int node, const std::string& text);
  // Pointers to the captured side inputs of `node` (nullptr = none).
  std::vector<const Packet*> SideInputPointers(int node) const;
};

// Side nodes and collectors of `phase`: Open + Process once each, in
// dependency order, independent nodes concurrently on up to `threads`.
Status RunOnceNodes(RunState* state, Phase phase);

// The stream pipeline (phase 2); nodes must be open. Returns the first
// failure (by tick), or OK. `ticks_done` receives the number of ticks that
// any source produced.
Status RunPipeline(RunState* state, int64_t* ticks_done);

// The worker index of the calling thread for traces (0 = caller thread).
int CurrentThreadIndex();
void SetCurrentThreadIndex(int index);

// Sink of once-called nodes (side nodes, collectors) and of Open/Close:
// side outputs only; a stream emission is refused.
class SideSink : public EmitSink {
 public:
  SideSink(RunState* state, int node) : state_(state), node_(node) {}
  Status EmitStream(int, Packet) override {
    return FailedPreconditionError(
        "stream output outside a per-tick Process call");
  }
  Status EmitSide(int out, Packet packet) override;
  void SetExpectedTicks(int64_t total) override;
  void SetStatus(const std::string& text) override;

 private:
  RunState* state_;
  int node_;
};

}  // namespace rir::internal
