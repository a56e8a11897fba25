// core/Stride — keeps every k-th tick of a stream within a tick range.
//
// Inputs:  IN  (stream, any type).
// Outputs: OUT (stream, same packets as IN): the packets whose tick t has
//          first <= t <= last (last = -1: no upper bound) and
//          (t - first) % every == 0. Other ticks are absent downstream.
// Params: the binding below (`rir describe core/Stride` prints them).
// Packets are passed on unchanged (no copy of the payload).
//
// Example (every 10th frame of the first 1000):
//   - name: subsample
//     type: core/Stride
//     inputs:  {IN: rig_frames}
//     outputs: {OUT: key_frames}
//     params:  {every: 10, first: 0, last: 999}

#include <cstdint>
#include <string>

#include "engine/runtime/node.h"
#include "plugins/core/core_nodes.h"

namespace rir::core {
namespace {

struct StrideOptions {
  int64_t every = 1;
  int64_t first = 0;
  int64_t last = -1;  // -1: no upper bound
};

const ParamBinding<StrideOptions>& StrideParams() {
  static const ParamBinding<StrideOptions> b = [] {
    ParamBinding<StrideOptions> p;
    p.Bind("every", &StrideOptions::every, "keep one tick in every `every`")
        .Min(1)
        .Units("ticks");
    p.Bind("first", &StrideOptions::first, "first tick kept")
        .Min(0)
        .Units("tick");
    p.Bind("last", &StrideOptions::last,
           "last tick kept (inclusive, >= first); -1 = to the end")
        .Min(-1)
        .Units("tick");
    return p;
  }();
  return b;
}

class Stride : public Node {
 public:
  static constexpr StreamIn<AnyPayload> kIn{"IN", "packets of any type"};
  static constexpr StreamOut<AnyPayload> kOut{"OUT",
                                              "the kept packets, unchanged"};

  static NodeContract Contract() {
    NodeContract c("core/Stride",
                   "Keeps every k-th tick of a stream within first..last.");
    c.Input(kIn).Output(kOut);
    StrideParams().AddTo(&c.params);
    // No state between ticks: the decision depends on the tick alone.
    c.concurrency = Concurrency::kParallel;
    return c;
  }

  Status Open(NodeContext& ctx) override {
    o_ = StrideParams().Apply(ctx.params());
    const int64_t first = o_.first;
    const int64_t last = o_.last;
    if (last >= 0 && last < first) {
      return InvalidArgumentError("last = " + std::to_string(last) +
                                  " violates last >= first (" +
                                  std::to_string(first) + ") or last = -1");
    }
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    Packet packet = ctx.InputPacket(kIn);
    if (packet.IsEmpty()) return Status::Ok();
    const int64_t tick = packet.tick();
    if (tick < o_.first || (o_.last >= 0 && tick > o_.last)) {
      return Status::Ok();
    }
    if ((tick - o_.first) % o_.every != 0) return Status::Ok();
    return ctx.EmitPacket(kOut, std::move(packet));
  }

 private:
  StrideOptions o_;  // set in Open, only read by the parallel Process calls
};

}  // namespace

Status RegisterStride(NodeRegistry& registry) {
  return registry.Register<Stride>();
}

}  // namespace rir::core
