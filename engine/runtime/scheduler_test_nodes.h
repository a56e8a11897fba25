#pragma once
// Node types and a harness for the scheduler, report and NodeRunner tests.
// The nodes record what they see into a shared Probe so tests can check
// order, concurrency and ticks in flight. Header-only test support.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "engine/runtime/graph.h"
#include "engine/runtime/node.h"
#include "engine/runtime/node_registry.h"
#include "engine/runtime/scheduler.h"

namespace rir::sched_test {

// What the test nodes observed. Reset by the harness before every run.
struct Probe {
  std::mutex mu;
  std::map<std::string, std::vector<int64_t>> ticks;  // node -> ticks seen
  std::vector<std::string> events;  // "open:x", "process:x", "close:x"
  std::atomic<int> active{0}, max_active{0};
  std::atomic<int> in_flight{0}, max_in_flight{0};
  std::atomic<int> serial_violations{0};

  void Reset() {
    std::lock_guard<std::mutex> lock(mu);
    ticks.clear();
    events.clear();
    active = max_active = in_flight = max_in_flight = 0;
    serial_violations = 0;
  }
  void Seen(const std::string& node, int64_t tick) {
    std::lock_guard<std::mutex> lock(mu);
    ticks[node].push_back(tick);
  }
  void Event(const std::string& what) {
    std::lock_guard<std::mutex> lock(mu);
    events.push_back(what);
  }
  static void RaiseMax(std::atomic<int>* max, int value) {
    int current = max->load();
    while (value > current && !max->compare_exchange_weak(current, value)) {
    }
  }
};

inline Probe& GetProbe() {
  static Probe probe;
  return probe;
}

// Burns CPU for about `units` * 1 µs-ish of work; never sleeps.
inline int64_t BusyWork(int64_t units) {
  // Unsigned: the mix wraps on purpose (signed overflow would be UB).
  volatile uint64_t acc = 0;
  for (int64_t i = 0; i < units * 200; ++i) {
    acc = acc + (static_cast<uint64_t>(i) ^ (acc >> 3));
  }
  return static_cast<int64_t>(acc);
}

// Source: emits the tick number (int64) for ticks < count, then Stop.
class Count : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Count", "Counts ticks.");
    c.Output(StreamPort<int64_t>("OUT", "tick numbers"));
    c.params.Int("count", 10, "ticks to produce").Min(0);
    c.params.Int("fail_at", -1, "tick at which to fail (-1: never)");
    c.params.Bool("track_in_flight", false, "count ticks in flight");
    return c;
  }
  Status Open(NodeContext& ctx) override {
    ctx.SetExpectedTicks(ctx.params().GetInt("count"));
    GetProbe().Event("open:" + ctx.node_name());
    return Status::Ok();
  }
  Status Process(NodeContext& ctx) override {
    if (ctx.tick() >= ctx.params().GetInt("count")) return Status::Stop();
    if (ctx.tick() == ctx.params().GetInt("fail_at")) {
      return DataLossError("source broke");
    }
    if (ctx.params().GetBool("track_in_flight")) {
      Probe& p = GetProbe();
      Probe::RaiseMax(&p.max_in_flight, ++p.in_flight);
    }
    GetProbe().Seen(ctx.node_name(), ctx.tick());
    return ctx.EmitAt<int64_t>("OUT", ctx.tick(), ctx.tick(),
                               ctx.tick() / 30.0);
  }
  Status Close(NodeContext& ctx) override {
    GetProbe().Event("close:" + ctx.node_name());
    return Status::Ok();
  }
};

// Parallel stream node: OUT = IN * factor after tick-dependent busy work
// (so that ticks finish out of order). Fails at `fail_at` by status or
// exception; with `overlap`, waits (bounded) until a peer call is active.
class Work : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Work", "Multiplies after busy work.");
    c.Input(StreamPort<int64_t>("IN", "numbers"));
    c.Output(StreamPort<int64_t>("OUT", "numbers times factor"));
    c.params.Int("factor", 1, "multiplier");
    c.params.Int("work", 0, "busy-work units, scaled per tick");
    c.params.Int("fail_at", -1, "tick at which to fail (-1: never)");
    c.params.Enum("fail_how", "status", {"status", "throw"}, "failure kind");
    c.params.Bool("overlap", false, "wait until another call is active");
    c.params.Int("skip_odd", 0, "1: emit nothing on odd ticks");
    c.concurrency = Concurrency::kParallel;
    return c;
  }
  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const int64_t* x, ctx.Input<int64_t>("IN"));
    const Params& p = ctx.params();
    Probe& probe = GetProbe();
    probe.Seen(ctx.node_name(), ctx.tick());
    if (ctx.tick() == p.GetInt("fail_at")) {
      if (p.GetString("fail_how") == "throw") {
        throw std::runtime_error("boom at " + std::to_string(ctx.tick()));
      }
      return InvalidArgumentError("bad value " + std::to_string(*x));
    }
    int now = ++probe.active;
    Probe::RaiseMax(&probe.max_active, now);
    if (p.GetBool("overlap")) {
      // Bounded wait for a peer: a timeout, not a timing assertion.
      auto deadline =
          std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (probe.max_active.load() < 2 &&
             std::chrono::steady_clock::now() < deadline) {
        std::this_thread::yield();
      }
    }
    BusyWork(p.GetInt("work") * ((ctx.tick() * 7919) % 13));
    --probe.active;
    if (p.GetInt("skip_odd") && ctx.tick() % 2 == 1) return Status::Ok();
    ctx.AddCounter("values", 1);
    return ctx.Emit<int64_t>("OUT", *x * p.GetInt("factor"));
  }
};

// Serial stream node: checks strict tick order and single-threaded calls,
// adds an optional AUX stream and an optional OFFSET side value.
class Serial : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Serial", "Checks order, passes numbers on.");
    c.Input(StreamPort<int64_t>("IN", "numbers"));
    c.Input(StreamPort<int64_t>("AUX", "added when present").Optional());
    c.Input(SidePort<double>("OFFSET", "added when connected").Optional());
    c.Output(StreamPort<int64_t>("OUT", "numbers"));
    c.params.Bool("end_of_pipe", false, "count ticks leaving the pipeline");
    return c;
  }
  Status Process(NodeContext& ctx) override {
    Probe& probe = GetProbe();
    if (++calls_in_ != 1) ++probe.serial_violations;
    if (ctx.tick() <= last_tick_) ++probe.serial_violations;
    last_tick_ = ctx.tick();
    probe.Seen(ctx.node_name(), ctx.tick());
    RIR_ASSIGN_OR_RETURN(const int64_t* x, ctx.Input<int64_t>("IN"));
    int64_t value = *x;
    Packet aux = ctx.InputPacket("AUX");
    if (!aux.IsEmpty()) value += *aux.Get<int64_t>().value();
    Packet offset = ctx.InputPacket("OFFSET");
    if (!offset.IsEmpty()) {
      value += static_cast<int64_t>(*offset.Get<double>().value());
    }
    if (ctx.params().GetBool("end_of_pipe")) --probe.in_flight;
    --calls_in_;
    return ctx.Emit<int64_t>("OUT", value);
  }

 private:
  std::atomic<int> calls_in_{0};
  int64_t last_tick_ = -1;
};

// Collector: sums the stream into a side double; records the tick order.
// `statuses` > 0: first reports that many statuses ("step 0", "step 1", ...).
class Sum : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Sum", "Sums a whole stream.");
    c.Input(StreamPort<int64_t>("IN", "numbers").Collect());
    c.Output(SidePort<double>("SUM", "the sum"));
    c.params.Int("statuses", 0, "NodeContext::SetStatus calls").Range(0, 5000);
    return c;
  }
  Status Process(NodeContext& ctx) override {
    for (int64_t i = 0; i < ctx.params().GetInt("statuses"); ++i) {
      ctx.SetStatus("step " + std::to_string(i) + (i == 0 ? "\nhidden" : ""));
    }
    double sum = 0;
    for (const Packet& p : ctx.Collected("IN")) {
      GetProbe().Seen(ctx.node_name(), p.tick());
      sum += static_cast<double>(*p.Get<int64_t>().value());
    }
    ctx.AddCounter("packets", static_cast<double>(ctx.Collected("IN").size()));
    GetProbe().Event("sum:" + std::to_string(static_cast<int64_t>(sum)));
    return ctx.Emit<double>("SUM", sum);
  }
};

// Side node: OUT = value + A + B (A, B optional side inputs).
class Side : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("test/Side", "Adds side values.");
    c.Input(SidePort<double>("A", "addend").Optional());
    c.Input(SidePort<double>("B", "addend").Optional());
    c.Output(SidePort<double>("OUT", "sum"));
    c.params.Double("value", 0.0, "constant added");
    c.params.Int("fail", 0, "1: fail in Process");
    c.params.Bool("overlap", false, "wait until another call is active");
    return c;
  }
  Status Process(NodeContext& ctx) override {
    Probe& probe = GetProbe();
    probe.Event("process:" + ctx.node_name());
    if (ctx.params().GetInt("fail")) return InternalError("side failed");
    Probe::RaiseMax(&probe.max_active, ++probe.active);
    if (ctx.params().GetBool("overlap")) {
      auto deadline =
          std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (probe.max_active.load() < 2 &&
             std::chrono::steady_clock::now() < deadline) {
        std::this_thread::yield();
      }
    }
    --probe.active;
    double sum = ctx.params().GetDouble("value");
    for (const char* port : {"A", "B"}) {
      Packet p = ctx.InputPacket(port);
      if (!p.IsEmpty()) sum += *p.Get<double>().value();
    }
    return ctx.Emit<double>("OUT", sum);
  }
};

inline NodeRegistry& TestRegistry() {
  static NodeRegistry* registry = [] {
    auto* r = new NodeRegistry();
    for (Status s :
         {r->Register<Count>(), r->Register<Work>(), r->Register<Serial>(),
          r->Register<Sum>(), r->Register<Side>()}) {
      if (!s.ok()) ADD_FAILURE() << s;
    }
    return r;
  }();
  return *registry;
}

// Parses, validates and runs a graph; keeps the config alive for the report.
struct Harness {
  GraphConfig config;
  ValidatedGraph graph;
  RunReport report;

  Status Run(const std::string& yaml, RunOptions options = {}) {
    GetProbe().Reset();
    Diagnostics diags;
    config = ParseGraphString(yaml, "test.yaml", &diags);
    if (diags.empty()) graph = ValidateGraph(config, TestRegistry(), &diags);
    if (!diags.empty()) {
      ADD_FAILURE() << diags.ToString();
      return diags.ToStatus();
    }
    return RunGraph(graph, options, &report);
  }
  const NodeStats* Stats(const std::string& node) const {
    for (const NodeStats& s : report.nodes) {
      if (s.name == node) return &s;
    }
    return nullptr;
  }
};

}  // namespace rir::sched_test
