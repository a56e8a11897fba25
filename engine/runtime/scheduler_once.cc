// Once-called nodes (side nodes and collectors): Open + one Process each, in
// dependency order, independent branches concurrently.

#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "engine/runtime/run_cache_plan.h"
#include "engine/runtime/scheduler_run.h"

namespace rir::internal {

namespace {

Status RunOnce(RunState* state, int i) {
  RIR_RETURN_IF_ERROR(state->Open(i));
  const PlanNode& pn = state->plan.nodes[i];
  std::vector<const Packet*> inputs = state->SideInputPointers(i);
  std::vector<const std::vector<Packet>*> collected(pn.ports.inputs.size(),
                                                    nullptr);
  int64_t packets_in = 0;
  for (size_t k = 0; k < pn.ports.inputs.size(); ++k) {
    const PortTable::In& in = pn.ports.inputs[k];
    if (in.stream < 0) continue;
    if (in.kind == PortKind::kStream) {
      collected[k] = &state->collected[in.stream];
      packets_in += static_cast<int64_t>(collected[k]->size());
    } else if (inputs[k] != nullptr) {
      ++packets_in;
    }
  }
  SideSink sink(state, i);
  CallContext ctx(pn.vn->params, pn.name, pn.ports, kSideTick, 0.0,
                  inputs.data(), collected.data(), &sink);
  ctx.set_streams_allowed(false);
  auto begin = std::chrono::steady_clock::now();
  Status status = GuardedCall(pn.label, kSideTick, "Process", [&]() {
    return state->instances[i]->Process(ctx);
  });
  state->RecordCall(i, kSideTick, "Process", begin,
                    std::chrono::steady_clock::now(), &ctx, packets_in);
  if (status.IsStop()) {
    // Only sources may end a stream; elsewhere Stop is a bug in the node.
    status = AddCallContext(
        FailedPreconditionError("returned Stop, but only sources may"),
        pn.label, kSideTick, "Process");
  }
  if (status.ok() && state->cache) StoreRunCache(state, i);
  return status;
}

}  // namespace

Status RunOnceNodes(RunState* state, Phase phase) {
  const Plan& plan = state->plan;
  const int n = static_cast<int>(plan.nodes.size());
  std::vector<int> pending(n, 0);
  std::vector<std::vector<int>> succs(n);
  std::deque<int> ready;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    const PlanNode& pn = plan.nodes[i];
    if (pn.phase != phase || pn.role == NodeRole::kSource ||
        pn.role == NodeRole::kStream) {
      continue;
    }
    ++count;
    for (int p : pn.side_preds) {
      if (plan.nodes[p].phase == phase) {
        ++pending[i];
        succs[p].push_back(i);
      }
    }
    if (pending[i] == 0) ready.push_back(i);
  }
  if (count == 0) return Status::Ok();

  std::mutex mu;
  std::condition_variable cv;
  int running = 0;
  bool failed = false;
  int failed_node = n;
  Status error;
  auto worker = [&](int index) {
    SetCurrentThreadIndex(index);
    std::unique_lock<std::mutex> lock(mu);
    for (;;) {
      while (ready.empty() && running > 0 && !failed) cv.wait(lock);
      if (ready.empty() || failed) break;
      int i = ready.front();
      ready.pop_front();
      ++running;
      lock.unlock();
      Status status = RunOnce(state, i);
      lock.lock();
      --running;
      if (!status.ok()) {
        // The lowest failing node wins so the reported error is stable.
        if (i < failed_node) {
          failed_node = i;
          error = status;
        }
        failed = true;
      } else {
        for (int s : succs[i]) {
          if (--pending[s] == 0) ready.push_back(s);
        }
      }
      cv.notify_all();
    }
  };
  const int threads = std::max(1, std::min(state->threads, count));
  std::vector<std::thread> pool;
  for (int t = 1; t <= threads; ++t) pool.emplace_back(worker, t);
  for (std::thread& t : pool) t.join();
  return failed ? error : Status::Ok();
}

}  // namespace rir::internal
