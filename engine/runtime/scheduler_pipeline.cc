// The stream pipeline: ticks flow through sources and stream nodes.
//
// Every (tick, node) pair is a task. A task becomes ready when the node's
// stream producers finished that tick and, for serial nodes, when the node
// finished the previous tick. Every task completes, called or skipped, so
// serial order and tick completion need no special cases. At most
// `max_ticks_in_flight` ticks exist at once; a new tick is admitted when one
// finishes (back-pressure). One mutex guards the bookkeeping; node calls
// run outside it.

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <limits>
#include <map>
#include <thread>

#include "engine/runtime/scheduler_run.h"

namespace rir::internal {

namespace {

using Clock = std::chrono::steady_clock;

enum : uint8_t { kWaiting, kQueued, kDone };

struct Slot {
  int64_t tick = 0;
  bool real = false;             // a source produced (or dropped) this tick
  int remaining = 0;             // tasks not yet completed
  std::vector<Packet> packets;   // per stream id
  std::vector<int> pending;      // per node: producers not yet done
  std::vector<uint8_t> state;    // per node
  std::vector<uint8_t> dropped;  // per node: tick dropped at or above it
};

struct Task {
  Slot* slot;
  int node;
};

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
  TickSink(RunState* state, Slot* slot, int node)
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
  Slot* slot_;
  int node_;
};

class Pipeline {
 public:
  explicit Pipeline(RunState* rs) : rs_(rs), plan_(rs->plan) {
    const int n = static_cast<int>(plan_.nodes.size());
    initial_pending_.assign(n, 0);
    next_serial_.assign(n, 0);
    source_active_.assign(n, 0);
    for (int i = 0; i < n; ++i) {
      const PlanNode& pn = plan_.nodes[i];
      if (pn.phase != Phase::kStream) continue;
      stage_.push_back(i);
      initial_pending_[i] = static_cast<int>(pn.stream_preds.size());
      if (pn.role == NodeRole::kSource) {
        source_active_[i] = 1;
        sources_.push_back(i);
        ++active_sources_;
      }
    }
    for (size_t s = 0; s < plan_.streams.size(); ++s) {
      if (plan_.stream_collected[s]) collected_streams_.push_back(s);
    }
    const int threads = std::max(1, rs->threads);
    max_in_flight_ = rs->options.max_ticks_in_flight > 0
                         ? rs->options.max_ticks_in_flight
                         : 2 * threads + 2;
  }

  Status Run(int64_t* ticks_done) {
    *ticks_done = 0;
    if (active_sources_ == 0) return Status::Ok();  // no streams
    {
      std::lock_guard<std::mutex> lock(mu_);
      Admit();
    }
    std::vector<std::thread> pool;
    for (int t = 1; t <= std::max(1, rs_->threads); ++t) {
      pool.emplace_back([this, t] { Worker(t); });
    }
    for (std::thread& t : pool) t.join();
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
  void Worker(int index) {
    SetCurrentThreadIndex(index);
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      while (ready_.empty() && !done_) {
        ++idle_;
        cv_.wait(lock);
        --idle_;
      }
      if (ready_.empty()) break;
      Task task = ready_.front();
      ready_.pop_front();
      if (!ready_.empty() && idle_ > 0) cv_.notify_one();
      lock.unlock();
      Outcome outcome = Execute(task);
      lock.lock();
      Complete(task, &outcome);
    }
  }

  // Decides whether the node runs for this tick, and runs it. No lock held:
  // the slot's inputs were written by producers that completed before this
  // task was queued.
  Outcome Execute(const Task& task) {
    Outcome o;
    const int n = task.node;
    Slot* s = task.slot;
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
      if (!source_active_[n]) return o;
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
    o.status = GuardedCall(pn.label, s->tick, "Process",
                           [&]() { return rs_->instances[n]->Process(ctx); });
    o.end = Clock::now();
    o.packets_out = ctx.packets_out();
    o.counters = std::move(ctx.counters());
    return o;
  }

  void ClearOutputs(Slot* s, int n) {
    for (const PortTable::Out& out : plan_.nodes[n].ports.outputs) {
      if (out.kind == PortKind::kStream && out.stream >= 0) {
        s->packets[out.stream] = Packet();
      }
    }
  }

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

  void Complete(const Task& task, Outcome* o) {
    const int n = task.node;
    Slot* s = task.slot;
    const PlanNode& pn = plan_.nodes[n];
    if (o->dropped_upstream) s->dropped[n] = 1;
    if (o->called) {
      NodeAccum& a = rs_->accum[n];
      ++a.calls;
      a.durations.Add(
          std::chrono::duration<double>(o->end - o->begin).count());
      a.packets_in += o->packets_in;
      a.packets_out += o->packets_out;
      for (const auto& [name, value] : o->counters) a.counters[name] += value;
      if (rs_->trace) {
        double begin_us = rs_->SinceStartUs(o->begin);
        rs_->trace->Add({pn.name, "Process", s->tick, CurrentThreadIndex(),
                         begin_us, rs_->SinceStartUs(o->end) - begin_us});
      }
      Status& st = o->status;
      if (st.IsStop() && pn.role != NodeRole::kSource) {
        st = AddCallContext(
            FailedPreconditionError("returned Stop, but only sources may"),
            pn.label, s->tick, "Process");
      }
      if (st.IsStop()) {
        ClearOutputs(s, n);  // a stopping source produces nothing
        source_active_[n] = 0;
        if (--active_sources_ == 0) ended_ = true;
      } else if (!st.ok()) {
        ClearOutputs(s, n);
        if (pn.drop_tick) {
          s->dropped[n] = 1;
          ++a.dropped_ticks;
          if (pn.role == NodeRole::kSource) s->real = true;
        } else {
          Fail(s->tick, n, std::move(st));
        }
      } else if (pn.role == NodeRole::kSource) {
        s->real = true;
      }
    }
    s->state[n] = kDone;
    for (int succ : pn.stream_succs) {
      --s->pending[succ];
      TryEnqueue(s, succ);
    }
    if (!pn.parallel) {
      next_serial_[n] = s->tick + 1;
      auto it = slots_.find(s->tick + 1);
      if (it != slots_.end()) TryEnqueue(it->second, n);
    }
    if (--s->remaining == 0) {
      FinishTick(s);
    } else if (pn.role == NodeRole::kSource) {
      Admit();
    }
  }

  void TryEnqueue(Slot* s, int n) {
    if (s->state[n] != kWaiting || s->pending[n] > 0) return;
    if (!plan_.nodes[n].parallel && next_serial_[n] != s->tick) return;
    s->state[n] = kQueued;
    ready_.push_back({s, n});
  }

  // Admits ticks up to the bound, but only one tick ahead of the sources:
  // a huge bound then costs no memory for ticks nobody produces yet.
  void Admit() {
    while (!ended_ && !failed_ && in_flight_ < max_in_flight_ &&
           next_tick_ <= SourceFrontier()) {
      Slot* s = Acquire(next_tick_++);
      slots_[s->tick] = s;
      ++in_flight_;
      for (int n : stage_) TryEnqueue(s, n);
    }
  }

  // The lowest tick any active source has yet to produce.
  int64_t SourceFrontier() const {
    int64_t frontier = std::numeric_limits<int64_t>::max();
    for (int src : sources_) {
      if (source_active_[src]) frontier = std::min(frontier, next_serial_[src]);
    }
    return frontier;
  }

  void FinishTick(Slot* s) {
    for (size_t stream : collected_streams_) {
      if (!s->packets[stream].IsEmpty()) {
        rs_->collected[stream].push_back(std::move(s->packets[stream]));
      }
    }
    if (s->real) {
      ++ticks_done_;
      const int64_t expected = rs_->expected_ticks.load();
      if (rs_->options.on_tick) rs_->options.on_tick(ticks_done_, expected);
      if (rs_->progress) rs_->progress->Update(ticks_done_, expected);
    }
    slots_.erase(s->tick);
    // Payloads are released now, not when the slot is reused.
    std::fill(s->packets.begin(), s->packets.end(), Packet());
    free_.push_back(s);
    --in_flight_;
    Admit();
    if (in_flight_ == 0 && (ended_ || failed_)) {
      done_ = true;
      cv_.notify_all();
    }
  }

  Slot* Acquire(int64_t tick) {
    Slot* s;
    if (free_.empty()) {
      pool_.push_back(std::make_unique<Slot>());
      s = pool_.back().get();
      s->packets.resize(plan_.streams.size());
    } else {
      s = free_.back();
      free_.pop_back();
    }
    s->tick = tick;
    s->real = false;
    s->remaining = static_cast<int>(stage_.size());
    s->pending = initial_pending_;
    s->state.assign(plan_.nodes.size(), kWaiting);
    s->dropped.assign(plan_.nodes.size(), 0);
    return s;
  }

  RunState* rs_;
  const Plan& plan_;
  std::vector<int> stage_;
  std::vector<int> initial_pending_;
  std::vector<int64_t> next_serial_;
  std::vector<uint8_t> source_active_;
  std::vector<size_t> collected_streams_;
  std::vector<int> sources_;
  int active_sources_ = 0;
  int max_in_flight_ = 1;

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Task> ready_;
  std::map<int64_t, Slot*> slots_;
  std::vector<std::unique_ptr<Slot>> pool_;
  std::vector<Slot*> free_;
  int64_t next_tick_ = 0;
  int in_flight_ = 0;
  int idle_ = 0;
  bool ended_ = false;
  bool done_ = false;
  bool failed_ = false;
  std::atomic<bool> failed_flag_{false};
  std::atomic<int64_t> fail_tick_{std::numeric_limits<int64_t>::max()};
  Status error_;
  int error_node_ = -1;
  int64_t ticks_done_ = 0;
};

}  // namespace

Status RunPipeline(RunState* state, int64_t* ticks_done) {
  Pipeline pipeline(state);
  return pipeline.Run(ticks_done);
}

}  // namespace rir::internal
