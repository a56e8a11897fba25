#pragma once
// Chrome trace recording: one complete event ("ph":"X") per node call, in
// the JSON format chrome://tracing and Perfetto (ui.perfetto.dev) load.
//
//   TraceRecorder trace;
//   trace.Add({"sfm", "Process", 12, /*thread=*/1, start_us, dur_us});
//   RIR_RETURN_IF_ERROR(trace.Write("run_trace.json"));
//
// Each event carries the node name (event name), the call ("Open",
// "Process", "Close"; the event category), the tick (args.tick, omitted for
// once-called nodes) and the scheduler's thread index (tid; 0 = the thread
// that called RunGraph, 1..N = workers). Times are microseconds since the
// run started.

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "engine/runtime/status.h"

namespace rir {

struct TraceEvent {
  std::string name;   // node name
  std::string call;   // "Open", "Process", "Close"
  int64_t tick = -1;  // kSideTick (-1) when not per tick
  int thread = 0;
  double start_us = 0;
  double duration_us = 0;
};

class TraceRecorder {
 public:
  // Thread-safe.
  void Add(TraceEvent event);
  size_t size() const;
  std::vector<TraceEvent> events() const;

  // {"traceEvents": [...], "displayTimeUnit": "ms"} with a thread_name
  // metadata event per thread seen.
  std::string ToJson() const;
  // Writes ToJson() atomically.
  Status Write(const std::string& path) const;

 private:
  mutable std::mutex mu_;
  std::vector<TraceEvent> events_;
};

}  // namespace rir
