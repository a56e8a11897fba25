// RunGraph: the phases of a run, Close of every opened node, and the report.

#include "engine/runtime/scheduler.h"

#include <algorithm>
#include <thread>

#include "engine/runtime/run_cache_plan.h"
#include "engine/runtime/scheduler_run.h"

namespace rir {

namespace {

using internal::Phase;
using internal::RunState;

void FillNodeStats(const RunState& rs, RunReport* report) {
  for (size_t i = 0; i < rs.plan.nodes.size(); ++i) {
    const internal::PlanNode& pn = rs.plan.nodes[i];
    const internal::NodeAccum& a = rs.accum[i];
    NodeStats stats;
    stats.name = pn.name;
    stats.type = pn.type;
    stats.packets_in = a.packets_in;
    stats.packets_out = a.packets_out;
    stats.dropped_ticks = a.dropped_ticks;
    stats.counters = a.counters;
    stats.status = a.status;
    stats.status_dropped = a.status_dropped;
    FillTimings(a.durations, &stats);
    if (rs.cache) {
      const internal::CacheNode& cn = rs.cache->nodes[i];
      stats.cache = internal::CacheDecisionName(cn.decision);
      stats.cache_key = cn.key;
      stats.cache_note = cn.note;
    }
    report->nodes.push_back(std::move(stats));
  }
}

}  // namespace

Status RunGraph(const ValidatedGraph& graph, const RunOptions& options,
                RunReport* report) {
  const auto start = std::chrono::steady_clock::now();
  *report = RunReport();
  int threads = options.threads;
  if (threads <= 0) {
    threads = static_cast<int>(std::thread::hardware_concurrency());
  }
  threads = std::max(1, threads);
  report->threads = threads;
  if (graph.config == nullptr) {
    Status status = InvalidArgumentError("graph was not validated");
    report->status = status.ToString();
    return status;
  }
  report->graph_name = graph.config->name;
  report->graph_file = graph.config->file;
  for (const auto& [name, arg] : graph.config->args) {
    report->args[name] = arg.value;
  }
  report->params = graph.ResolvedParams();

  RunState rs;
  rs.options = options;
  rs.threads = threads;
  rs.start = start;
  Status status = internal::BuildPlan(graph, &rs.plan);
  const size_t n = rs.plan.nodes.size();
  rs.instances.resize(n);
  rs.opened.assign(n, false);
  rs.side_values.resize(rs.plan.streams.size());
  rs.collected.resize(rs.plan.streams.size());
  rs.side_inputs.resize(n);
  rs.accum.resize(n);
  if (!options.trace_path.empty()) {
    rs.trace = std::make_unique<TraceRecorder>();
  }
  if (options.progress) rs.progress = std::make_unique<ProgressLine>(stderr);

  if (status.ok() && !options.cache.dir.empty()) {
    status = internal::PlanRunCache(graph, options.cache, &rs);
  }

  int64_t ticks = 0;
  if (status.ok()) status = internal::RunOnceNodes(&rs, Phase::kBefore);
  for (size_t i = 0; status.ok() && i < n; ++i) {
    if (rs.plan.nodes[i].phase == Phase::kStream ||
        rs.plan.nodes[i].phase == Phase::kOpenOnly) {
      status = rs.Open(static_cast<int>(i));
    }
  }
  if (status.ok()) status = internal::RunPipeline(&rs, &ticks);
  if (status.ok()) status = internal::RunOnceNodes(&rs, Phase::kAfter);
  if (rs.progress) rs.progress->Finish();

  // Close in reverse order so consumers close before what they read from.
  for (size_t i = n; i-- > 0;) {
    if (!rs.opened[i]) continue;
    Status closed = rs.Close(static_cast<int>(i), !status.ok());
    if (status.ok() && !closed.ok()) status = closed;
  }
  if (rs.trace) {
    Status written = rs.trace->Write(options.trace_path);
    if (status.ok() && !written.ok()) status = written;
  }

  report->ticks = ticks;
  FillNodeStats(rs, report);
  report->status = status.ok() ? "ok" : status.ToString();
  report->wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  report->peak_rss_bytes = PeakRssBytes();
  return status;
}

}  // namespace rir
