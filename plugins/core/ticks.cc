// core/Ticks — a source of N ticks at a fixed rate.
//
// Inputs:  none.
// Outputs: TICKS (stream, std.int64): the tick index 0..count-1; packet
//          timestamps are start_s + tick / rate_hz.
// Params: the binding below (`rir describe core/Ticks` prints them).
// The source does not sleep: the rate only sets timestamps, so graphs run as
// fast as their nodes allow (what benchmarks want).
//
// Example:
//   - name: clock
//     type: core/Ticks
//     outputs: {TICKS: ticks}
//     params: {count: 300, rate_hz: 30}

#include <cstdint>

#include "engine/runtime/node.h"
#include "plugins/core/core_nodes.h"

namespace rir::core {
namespace {

struct TicksOptions {
  int64_t count = 10;
  double rate_hz = 30.0;
  double start_s = 0.0;
};

const ParamBinding<TicksOptions>& TicksParams() {
  static const ParamBinding<TicksOptions> b = [] {
    ParamBinding<TicksOptions> p;
    p.Bind("count", &TicksOptions::count, "number of ticks to emit")
        .Min(0)
        .Units("ticks");
    p.Bind("rate_hz", &TicksOptions::rate_hz,
           "tick rate used for the timestamps")
        .Range(1e-6, 1e9)
        .Units("Hz");
    p.Bind("start_s", &TicksOptions::start_s, "timestamp of tick 0").Units("s");
    return p;
  }();
  return b;
}

class Ticks : public Node {
 public:
  static constexpr StreamOut<int64_t> kTicks{"TICKS", "tick index, from 0"};

  static NodeContract Contract() {
    NodeContract c("core/Ticks", "Emits count ticks (the tick index, int64).");
    c.Output(kTicks);
    TicksParams().AddTo(&c.params);
    return c;
  }

  Status Open(NodeContext& ctx) override {
    const TicksOptions o = TicksParams().Apply(ctx.params());
    count_ = o.count;
    period_s_ = 1.0 / o.rate_hz;
    start_s_ = o.start_s;
    ctx.SetExpectedTicks(count_);
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    const int64_t tick = ctx.tick();
    if (tick >= count_) return Status::Stop();
    // Multiplying (not accumulating) keeps late stamps free of drift.
    const double stamp_s = start_s_ + static_cast<double>(tick) * period_s_;
    return ctx.EmitAt(kTicks, tick, tick, stamp_s);
  }

 private:
  int64_t count_ = 0;
  double period_s_ = 0.0;
  double start_s_ = 0.0;
};

}  // namespace

Status RegisterTicks(NodeRegistry& registry) {
  return registry.Register<Ticks>();
}

}  // namespace rir::core
