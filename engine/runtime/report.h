#pragma once
// RunReport: what a run leaves behind, as JSON (see docs/graphs.md).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/runtime/duration_stats.h"
#include "engine/runtime/status.h"

namespace rir {

// One NodeContext::SetStatus call: seconds since the run started, text.
struct NodeStatusEntry {
  double at_s = 0;
  std::string text;
};

// NodeContext::SetStatus calls kept per node in the run report.
inline constexpr int kMaxStatusEntries = 1000;

struct NodeStats {
  std::string name;
  std::string type;
  int64_t calls = 0;
  double total_s = 0, median_s = 0, p95_s = 0, max_s = 0;
  int64_t packets_in = 0;
  int64_t packets_out = 0;
  int64_t dropped_ticks = 0;
  std::map<std::string, double> counters;  // NodeContext::AddCounter
  std::vector<NodeStatusEntry> status;     // NodeContext::SetStatus
  int64_t status_dropped = 0;              // calls past kMaxStatusEntries
  // With a run cache (run_cache.h): "computed", "reused" or "skipped", the
  // node's cache key, and why (e.g. "no entry"); all empty without one.
  std::string cache, cache_key, cache_note;
};

struct RunReport {
  std::string graph_name;
  std::string graph_file;
  std::string status = "not run";  // "ok" or the failure message
  double wall_s = 0;
  int64_t peak_rss_bytes = 0;
  int threads = 0;
  int64_t ticks = 0;
  std::map<std::string, std::string> args;
  std::map<std::string, std::map<std::string, std::string>> params;
  std::vector<NodeStats> nodes;  // graph order

  std::string ToJson() const;
  // Per-node timing table for the terminal.
  std::string TimingTable() const;
  // Writes ToJson() atomically (temp file + rename).
  Status WriteJson(const std::string& path) const;
};

// Sets calls, total_s, median_s, p95_s (nearest rank) and max_s of `stats`
// from the recorded per-call durations (all zero when empty).
void FillTimings(const DurationStats& durations, NodeStats* stats);

// Peak resident set size of this process, in bytes (0 if unknown).
int64_t PeakRssBytes();

// Writes `contents` to `path` atomically: a temp file in the same folder,
// flushed, then renamed over `path`. Creates missing parent folders. The
// temp file is created exclusively: anything already at its name (a
// symlink planted there) fails the write, and nothing is written through it.
Status WriteFileAtomically(const std::string& path,
                           const std::string& contents);

}  // namespace rir
