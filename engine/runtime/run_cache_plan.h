#pragma once
// Internal to the scheduler (not a public API): the run cache applied to a
// run plan. Computes every node's key (run_cache.h), decides per node
// whether it is computed, reused (its side values read from the cache) or
// skipped (nothing that runs needs it), loads the reused values, and prunes
// the plan so that the phases run only what is computed:
//  - a node with no consumer (a writer) is computed;
//  - a node is computed when a computed node takes one of its streams;
//  - a node whose side values a computed node takes is reused when it is
//    cacheable and its entry reads back, else computed (a source is then
//    only opened: its side values come from Open);
//  - otherwise it is skipped.
// Decided consumers first (reverse topological order), so that an entry
// that does not read back makes its node's inputs needed in turn.

#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "engine/runtime/graph.h"
#include "engine/runtime/run_cache.h"
#include "engine/runtime/scheduler_run.h"

namespace rir::internal {

enum class CacheDecision { kComputed, kReused, kSkipped };
const char* CacheDecisionName(CacheDecision decision);

struct CacheNode {
  std::string key;  // SHA-256 hex
  CacheDecision decision = CacheDecision::kComputed;
  bool store = false;  // computed and cacheable: store its values after
  std::string note;    // why, for the report and the log ("" = nothing)
};

struct RunCacheState {
  explicit RunCacheState(const RunCacheOptions& opts)
      : options(opts), store(opts.dir) {}
  RunCacheOptions options;
  RunCacheStore store;
  std::vector<CacheNode> nodes;  // per plan node
  std::mutex log_mu;
  void Log(const std::string& line);
};

// Sets up state->cache and prunes state->plan (see above). State arrays
// (side_values etc.) must be sized. Fails only on a bug (a plan that does
// not match the graph); unreadable entries are warnings.
Status PlanRunCache(const ValidatedGraph& graph, const RunCacheOptions& options,
                    RunState* state);

// After node `i` computed: stores its side values and OutputFile files
// when it is to be stored. A failure is a warning (the run goes on).
void StoreRunCache(RunState* state, int i);

}  // namespace rir::internal
