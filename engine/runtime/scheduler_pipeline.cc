// The stream pipeline: ticks flow through sources and stream nodes.
//
// Every (tick, node) pair is a task. A task becomes ready when the node's
// stream producers finished that tick and, for serial nodes, when the node
// finished the previous tick. Every task completes, called or skipped, so
// serial order and tick completion need no special cases. Ticks live in a
// window of `max_ticks_in_flight` slots: tick t is admitted only once every
// tick up to t - max_ticks_in_flight has finished (back-pressure).
//
// Readiness is counted without a lock: each slot holds, per node, the
// number of things its task still waits for (its producers of that tick,
// plus, for a serial node, the node's previous tick). The thread whose
// decrement reaches zero owns the task. A serial node that finishes tick t
// counts down the wait of tick t + 1 directly when that tick is admitted
// (the common case); otherwise it leaves a token that the admitter of
// t + 1 delivers, both under the tick mutex so that exactly one of them
// does. Ready tasks go to the worker pool (scheduler_pool.h). The tick
// mutex guards what happens about once per tick (admission, a finished
// tick's collected packets and callbacks, the run's error); each node's
// measurements have their own lock.

#include <algorithm>
#include <limits>
#include <map>
#include <thread>

#include "engine/runtime/scheduler_pool.h"
#include "engine/runtime/scheduler_run.h"

namespace rir::internal {

// One admitted tick. Non-atomic fields are written by the admitter before
// the slot's tasks can run, or by a task before it releases its successors.
struct TickSlot {
  int64_t tick = 0;
  std::atomic<bool> real{false};  // a source produced (or dropped) this tick
  // Sink tasks (of nodes with no stream successor) not yet completed: every
  // other task completes before its successors start, so the tick is done
  // when its sinks are.
  std::atomic<int> remaining{0};
  std::vector<Packet> packets;                  // per stream id
  std::unique_ptr<std::atomic<int>[]> pending;  // per node: waits left
  std::vector<uint8_t> dropped;  // per node: tick dropped at or above it
};

namespace {

using Clock = std::chrono::steady_clock;

// A window wider than this is capped: the slots' memory then stays bounded
// even for a huge max_ticks_in_flight.
constexpr int kMaxWindow = 4096;

struct Outcome {
  bool called = false;
  bool dropped_upstream = false;
  Status status;
  Clock::time_point begin, end;
  int64_t packets_in = 0, packets_out = 0;
  std::map<std::string, double> counters;
};

class TickSink : public EmitSink {
 public:
  TickSink(RunState* state, TickSlot* slot, int node)
      : state_(state), slot_(slot), node_(node) {}
  Status EmitStream(int out, Packet packet) override {
    int stream = state_->plan.nodes[node_].ports.outputs[out].stream;
    if (stream < 0) return Status::Ok();  // nobody consumes it
    Packet& dest = slot_->packets[stream];
    if (!dest.IsEmpty()) {
      return AlreadyExistsError("emitted twice at tick " +
                                std::to_string(slot_->tick));
    }
    dest = std::move(packet);
    return Status::Ok();
  }
  Status EmitSide(int out, Packet packet) override {
    return state_->SetSide(node_, out, std::move(packet));
  }
  void SetExpectedTicks(int64_t total) override {
    state_->RaiseExpectedTicks(total);
  }
  void SetStatus(const std::string& text) override {
    state_->SetStatus(node_, text);
  }

 private:
  RunState* state_;
  TickSlot* slot_;
  int node_;
};

class Pipeline {
 public:
  explicit Pipeline(RunState* rs)
      : rs_(rs),
        plan_(rs->plan),
        pool_(std::max(1, rs->threads)),
        nodes_(plan_.nodes.size()) {
    const int n = static_cast<int>(plan_.nodes.size());
    initial_pending_.assign(n, 0);
    source_next_.assign(n, 0);
    token_.assign(n, 0);  // tick 0 waits for no previous tick
    for (int i = 0; i < n; ++i) {
      const PlanNode& pn = plan_.nodes[i];
      if (pn.phase != Phase::kStream) continue;
      stage_.push_back(i);
      if (pn.stream_succs.empty()) ++sinks_;
      initial_pending_[i] =
          static_cast<int>(pn.stream_preds.size()) + (pn.parallel ? 0 : 1);
      if (pn.role == NodeRole::kSource) {
        nodes_[i].source_active.store(true, std::memory_order_relaxed);
        sources_.push_back(i);
        ++active_sources_;
      }
    }
    for (size_t s = 0; s < plan_.streams.size(); ++s) {
      if (plan_.stream_collected[s]) collected_streams_.push_back(s);
    }
    const int threads = std::max(1, rs->threads);
    const int bound = rs->options.max_ticks_in_flight > 0
                          ? rs->options.max_ticks_in_flight
                          : 2 * threads + 2;
    window_ = std::min(bound, kMaxWindow);
    ring_.resize(window_);
    finished_.assign(window_, 0);
  }

  Status Run(int64_t* ticks_done) {
    *ticks_done = 0;
    if (active_sources_ == 0) return Status::Ok();  // no streams
    std::vector<Task> ready;
    {
      std::lock_guard<std::mutex> lock(tick_mu_);
      Admit(&ready);
    }
    for (const Task& t : ready) pool_.Push(0, t);
    std::vector<std::thread> threads;
    for (int w = 0; w < pool_.workers(); ++w) {
      threads.emplace_back([this, w] { Worker(w); });
    }
    for (std::thread& t : threads) t.join();
    // Ticks finish out of order on several threads; collectors see them
    // sorted.
    for (size_t s : collected_streams_) {
      std::stable_sort(
          rs_->collected[s].begin(), rs_->collected[s].end(),
          [](const Packet& a, const Packet& b) { return a.tick() < b.tick(); });
    }
    *ticks_done = ticks_done_;
    return failed_ ? error_ : Status::Ok();
  }

 private:
  // Per stream node: the cost estimate and whether a source still runs.
  struct NodeRt {
    // Moving average of a task's duration in ns; -1 until the first task.
    std::atomic<int64_t> avg_ns{-1};
    std::atomic<bool> source_active{false};
  };

  bool Quick(int n) const {
    const int64_t avg = nodes_[n].avg_ns.load(std::memory_order_relaxed);
    return avg >= 0 && avg < WorkerPool::kQuickCallNs;
  }

  void NoteCost(int n, int64_t ns) {
    std::atomic<int64_t>& avg = nodes_[n].avg_ns;
    const int64_t old = avg.load(std::memory_order_relaxed);
    // Races between parallel calls may lose a sample; it is an estimate.
    avg.store(old < 0 ? ns : old + (ns - old) / 8, std::memory_order_relaxed);
  }

  void Worker(int w) {
    SetCurrentThreadIndex(w + 1);
    std::vector<Task> ready;
    Task task;
    bool have = false;
    for (;;) {
      if (!have) {
        have =
            pool_.PopOwn(w, &task) || pool_.Steal(w, &task, /*slow_only=*/true);
      }
      if (!have) {
        if (!pool_.Sleep(w)) break;
        have = pool_.Steal(w, &task, /*slow_only=*/false);
        continue;
      }
      // Work waiting behind a slow call goes to another worker.
      if (!Quick(task.node) && pool_.HasQueued(w)) pool_.Wake();
      Outcome outcome = Execute(task, w);
      NoteCost(task.node,
               outcome.called
                   ? std::chrono::duration_cast<std::chrono::nanoseconds>(
                         outcome.end - outcome.begin)
                         .count()
                   : 0);
      ready.clear();
      Complete(task, &outcome, &ready);
      have = false;
      // Run a quick task next, here; queue the rest. Slow tasks are queued
      // even when this worker takes them next: the deque gives them out
      // oldest first, which lets the oldest tick finish and free its slot.
      // Only slow tasks are worth waking another worker for.
      for (Task& t : ready) {
        if (!have && Quick(t.node)) {
          task = t;
          have = true;
          continue;
        }
        t.slow = !Quick(t.node);
        pool_.Push(w, t);
        if (t.slow) pool_.Wake();
      }
    }
  }

  // Decides whether the node runs for this tick, and runs it. The slot's
  // inputs were written by producers that completed before this task
  // became ready.
  Outcome Execute(const Task& task, int w) {
    Outcome o;
    const int n = task.node;
    TickSlot* s = task.slot;
    const PlanNode& pn = plan_.nodes[n];
    if (failed_flag_.load(std::memory_order_acquire) &&
        s->tick >= fail_tick_.load(std::memory_order_acquire)) {
      return o;  // after a failure only earlier ticks drain
    }
    const size_t num_inputs = pn.ports.inputs.size();
    thread_local std::vector<const Packet*> inputs;
    inputs.assign(num_inputs, nullptr);
    double stamp_s = 0;
    bool have_stamp = false;
    if (pn.role == NodeRole::kSource) {
      if (!nodes_[n].source_active.load(std::memory_order_relaxed)) return o;
    } else {
      for (int p : pn.stream_preds) {
        if (s->dropped[p]) {
          o.dropped_upstream = true;
          return o;
        }
      }
      bool any = false;
      for (size_t k = 0; k < num_inputs; ++k) {
        const PortTable::In& in = pn.ports.inputs[k];
        if (in.kind != PortKind::kStream || in.stream < 0) continue;
        const Packet& packet = s->packets[in.stream];
        if (packet.IsEmpty()) {
          if (!in.optional) return o;  // a required input is absent
          continue;
        }
        inputs[k] = &packet;
        any = true;
        ++o.packets_in;
        if (!have_stamp) {
          stamp_s = packet.timestamp_s();
          have_stamp = true;
        }
      }
      if (!any) return o;
    }
    const std::vector<Packet>& sides = rs_->side_inputs[n];
    for (size_t k = 0; k < num_inputs; ++k) {
      if (pn.ports.inputs[k].kind == PortKind::kSide && !sides[k].IsEmpty()) {
        inputs[k] = &sides[k];
      }
    }
    TickSink sink(rs_, s, n);
    CallContext ctx(pn.vn->params, pn.name, pn.ports, s->tick, stamp_s,
                    inputs.data(), nullptr, &sink);
    o.called = true;
    o.begin = Clock::now();
    pool_.BeginCall(w, o.begin);
    o.status = GuardedCall(pn.label, s->tick, "Process",
                           [&]() { return rs_->instances[n]->Process(ctx); });
    o.end = Clock::now();
    pool_.EndCall(w);
    o.packets_out = ctx.packets_out();
    o.counters = std::move(ctx.counters());
    return o;
  }

  void ClearOutputs(TickSlot* s, int n) {
    for (const PortTable::Out& out : plan_.nodes[n].ports.outputs) {
      if (out.kind == PortKind::kStream && out.stream >= 0) {
        s->packets[out.stream] = Packet();
      }
    }
  }

  // Under tick_mu_.
  void Fail(int64_t tick, int n, Status status) {
    // The earliest failing tick wins so the reported error is stable.
    if (!failed_ || tick < fail_tick_.load() ||
        (tick == fail_tick_.load() && n < error_node_)) {
      error_ = std::move(status);
      error_node_ = n;
      fail_tick_.store(tick, std::memory_order_release);
    }
    failed_ = true;
    failed_flag_.store(true, std::memory_order_release);
  }

  void Record(int n, const TickSlot* s, const Outcome& o) {
    const PlanNode& pn = plan_.nodes[n];
    {
      // Calls of a serial node follow one another; only a parallel node's
      // calls may record at once. (SetStatus touches other fields.)
      std::unique_lock<std::mutex> lock(rs_->accum[n].lock.mu, std::defer_lock);
      if (pn.parallel) lock.lock();
      NodeAccum& a = rs_->accum[n];
      ++a.calls;
      a.durations.Add(std::chrono::duration<double>(o.end - o.begin).count());
      a.packets_in += o.packets_in;
      a.packets_out += o.packets_out;
      for (const auto& [name, value] : o.counters) a.counters[name] += value;
    }
    if (rs_->trace) {
      double begin_us = rs_->SinceStartUs(o.begin);
      rs_->trace->Add({pn.name, "Process", s->tick, CurrentThreadIndex(),
                       begin_us, rs_->SinceStartUs(o.end) - begin_us});
    }
  }

  void Complete(const Task& task, Outcome* o, std::vector<Task>* ready) {
    const int n = task.node;
    TickSlot* s = task.slot;
    const PlanNode& pn = plan_.nodes[n];
    const bool source = pn.role == NodeRole::kSource;
    const bool sink = pn.stream_succs.empty();
    const int64_t tick = s->tick;
    bool stopped = false;
    if (o->dropped_upstream) s->dropped[n] = 1;
    if (o->called) {
      Record(n, s, *o);
      Status& st = o->status;
      if (st.IsStop() && !source) {
        st = AddCallContext(
            FailedPreconditionError("returned Stop, but only sources may"),
            pn.label, s->tick, "Process");
      }
      if (st.IsStop()) {
        ClearOutputs(s, n);  // a stopping source produces nothing
        nodes_[n].source_active.store(false, std::memory_order_relaxed);
        stopped = true;
      } else if (!st.ok()) {
        ClearOutputs(s, n);
        if (pn.drop_tick) {
          s->dropped[n] = 1;
          {
            std::lock_guard<std::mutex> lock(rs_->accum[n].lock.mu);
            ++rs_->accum[n].dropped_ticks;
          }
          if (source) s->real.store(true, std::memory_order_relaxed);
        } else {
          std::lock_guard<std::mutex> lock(tick_mu_);
          Fail(s->tick, n, std::move(st));
        }
      } else if (source) {
        s->real.store(true, std::memory_order_relaxed);
      }
    }
    // Outputs and drop marks are written; release the successors. From
    // here on only a sink touches the slot: the tick may finish (and its
    // slot be reused) once the successors ran.
    for (int succ : pn.stream_succs) {
      if (s->pending[succ].fetch_sub(1, std::memory_order_acq_rel) == 1) {
        ready->push_back({s, succ});
      }
    }
    if (source) {
      // A source runs at the frontier: its next tick is rarely admitted.
      std::lock_guard<std::mutex> lock(tick_mu_);
      source_next_[n] = tick + 1;
      if (stopped && --active_sources_ == 0) ended_ = true;
      ReleaseTokenLocked(n, tick + 1, ready);
      Admit(ready);
    } else if (!pn.parallel) {
      ReleaseToken(n, tick + 1, ready);
    }
    if (sink && s->remaining.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(tick_mu_);
      FinishTick(s, ready);
    }
  }

  // Counts down the serial wait of (tick, n); the slot is admitted.
  void Deliver(int n, int64_t tick, std::vector<Task>* ready) {
    TickSlot* s = ring_[tick % window_].get();
    if (s->pending[n].fetch_sub(1, std::memory_order_acq_rel) == 1) {
      ready->push_back({s, n});
    }
  }

  // Serial node `n` finished tick - 1. The slot of `tick` stays alive until
  // its task ran, which needs this delivery.
  void ReleaseToken(int n, int64_t tick, std::vector<Task>* ready) {
    if (tick < admitted_end_.load(std::memory_order_acquire)) {
      Deliver(n, tick, ready);
      return;
    }
    std::lock_guard<std::mutex> lock(tick_mu_);
    ReleaseTokenLocked(n, tick, ready);
  }

  // Under tick_mu_.
  void ReleaseTokenLocked(int n, int64_t tick, std::vector<Task>* ready) {
    if (tick < next_tick_) {
      Deliver(n, tick, ready);
    } else {
      token_[n] = tick;  // the admitter of `tick` delivers it
    }
  }

  // Admits ticks up to the window, but only one tick ahead of the sources:
  // a huge bound then costs no memory for ticks nobody produces yet. Under
  // tick_mu_.
  void Admit(std::vector<Task>* ready) {
    while (!ended_ && !failed_ && next_tick_ < oldest_ + window_ &&
           next_tick_ <= SourceFrontier()) {
      const int64_t tick = next_tick_++;
      TickSlot* s = Acquire(tick);
      admitted_end_.store(tick + 1, std::memory_order_release);
      for (int n : stage_) {
        if (!plan_.nodes[n].parallel) {
          if (token_[n] == tick) {
            token_[n] = -1;
            Deliver(n, tick, ready);
          }
        } else if (initial_pending_[n] == 0) {
          ready->push_back({s, n});
        }
      }
    }
  }

  // The lowest tick any active source has yet to produce. Under tick_mu_.
  int64_t SourceFrontier() const {
    int64_t frontier = std::numeric_limits<int64_t>::max();
    for (int src : sources_) {
      if (nodes_[src].source_active.load(std::memory_order_relaxed)) {
        frontier = std::min(frontier, source_next_[src]);
      }
    }
    return frontier;
  }

  // Under tick_mu_.
  void FinishTick(TickSlot* s, std::vector<Task>* ready) {
    for (size_t stream : collected_streams_) {
      if (!s->packets[stream].IsEmpty()) {
        rs_->collected[stream].push_back(std::move(s->packets[stream]));
      }
    }
    if (s->real.load(std::memory_order_relaxed)) {
      ++ticks_done_;
      const int64_t expected = rs_->expected_ticks.load();
      if (rs_->options.on_tick) rs_->options.on_tick(ticks_done_, expected);
      if (rs_->progress) rs_->progress->Update(ticks_done_, expected);
    }
    // Payloads are released now, not when the slot is reused.
    std::fill(s->packets.begin(), s->packets.end(), Packet());
    finished_[s->tick % window_] = 1;
    while (oldest_ < next_tick_ && finished_[oldest_ % window_]) {
      finished_[oldest_ % window_] = 0;
      ++oldest_;
    }
    Admit(ready);
    if (oldest_ == next_tick_ && (ended_ || failed_)) pool_.Stop();
  }

  // The slot of `tick`, reset. Under tick_mu_; its previous tick finished.
  TickSlot* Acquire(int64_t tick) {
    std::unique_ptr<TickSlot>& slot = ring_[tick % window_];
    const size_t n = plan_.nodes.size();
    if (!slot) {
      slot = std::make_unique<TickSlot>();
      slot->packets.resize(plan_.streams.size());
      slot->pending = std::make_unique<std::atomic<int>[]>(n);
    }
    TickSlot* s = slot.get();
    s->tick = tick;
    s->real.store(false, std::memory_order_relaxed);
    s->remaining.store(sinks_, std::memory_order_relaxed);
    for (size_t i = 0; i < n; ++i) {
      s->pending[i].store(initial_pending_[i], std::memory_order_relaxed);
    }
    s->dropped.assign(n, 0);
    return s;
  }

  RunState* rs_;
  const Plan& plan_;
  WorkerPool pool_;
  std::vector<NodeRt> nodes_;
  std::vector<int> stage_;
  std::vector<int> initial_pending_;
  std::vector<size_t> collected_streams_;
  std::vector<int> sources_;
  int sinks_ = 0;
  int window_ = 1;
  std::vector<std::unique_ptr<TickSlot>> ring_;  // slot of tick t: t % window_
  std::atomic<int64_t> admitted_end_{0};         // ticks below it are admitted

  // Guarded by tick_mu_.
  std::mutex tick_mu_;
  std::vector<int64_t> source_next_;  // per source: its next tick
  // Per serial node: the unadmitted tick whose wait for the node's previous
  // tick is over, or -1.
  std::vector<int64_t> token_;
  std::vector<uint8_t> finished_;  // per ring slot
  int active_sources_ = 0;
  int64_t next_tick_ = 0;  // the next tick to admit
  int64_t oldest_ = 0;     // the oldest unfinished tick
  bool ended_ = false;
  bool failed_ = false;
  Status error_;
  int error_node_ = -1;
  int64_t ticks_done_ = 0;

  std::atomic<bool> failed_flag_{false};
  std::atomic<int64_t> fail_tick_{std::numeric_limits<int64_t>::max()};
};

}  // namespace

Status RunPipeline(RunState* state, int64_t* ticks_done) {
  Pipeline pipeline(state);
  return pipeline.Run(ticks_done);
}

}  // namespace rir::internal
