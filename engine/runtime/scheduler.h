#pragma once
// The scheduler: runs a validated graph.
//
// Order of work:
//  1. side nodes (only side ports) in topological order, independent
//     branches concurrently;
//  2. the streams as a pipeline over a worker pool: sources produce ticks in
//     order, serial nodes see ticks in order, parallel nodes run several
//     ticks at once; at most `max_ticks_in_flight` ticks are between a source
//     and the end of the pipeline (back-pressure keeps memory flat);
//  3. collectors, once the streams they collect have ended, in topological
//     order of their side dependencies.
// Output order of every stream is by tick, whatever the thread count.
//
// Ticks: tick t exists while at least one source is still producing; a
// source that returned Stop is not called again (packets it emitted in that
// call are discarded). A stream node is called for tick t only when every
// connected required stream input has a packet at t, and at least one
// stream input has; otherwise the tick is absent on its outputs. Side
// inputs of sources and stream nodes are fixed when they are opened: a side
// value produced by a source or stream node must be emitted in its Open to
// be seen by other stream nodes (collectors see every side value).
//
// A stream node whose side input is produced by a collector cannot run (its
// side value would arrive after its stream ended); ValidateGraph reports it.
//
// Errors: an exception thrown by a node becomes kInternal naming the node,
// tick and call. A failing tick of a node with `on_error: drop_tick` is
// dropped for every downstream node and counted; otherwise the run stops:
// sources stop producing, in-flight ticks drain, Close is called on every
// opened node, worker threads are joined, and the report is still filled.
// Draining: ticks before the failing tick finish normally (so writers keep
// a consistent prefix); later ticks are not processed further. The run's
// error is the failure at the lowest tick (ties: the first node in
// topological order among those that ran), so a failure does not depend on
// which worker happened to get there first.

#include <cstdint>
#include <functional>
#include <string>

#include "engine/runtime/graph.h"
#include "engine/runtime/report.h"
#include "engine/runtime/run_cache.h"
#include "engine/runtime/status.h"

namespace rir {

struct RunOptions {
  int threads = 0;                // 0 = number of cores
  int max_ticks_in_flight = 0;    // 0 = 2 * threads + 2
  std::string trace_path;         // Chrome trace JSON; "" = none
  bool progress = false;          // live progress line on stderr
  // Called (from any thread, serialised) after every completed tick.
  std::function<void(int64_t ticks_done, int64_t expected_ticks)> on_tick;
  // Side values stored and reused across runs (run_cache.h); with an empty
  // dir every node runs, as without a cache. With a cache, a node may be
  // reused or skipped: see run_cache_plan.h for which nodes run.
  RunCacheOptions cache;
};

// Runs `graph`. Fills `report` (never null) whether or not the run succeeds.
Status RunGraph(const ValidatedGraph& graph, const RunOptions& options,
                RunReport* report);

}  // namespace rir
