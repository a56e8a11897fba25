// core/Stride — keeps every k-th tick of a stream within a tick range.
//
// Inputs:  IN  (stream, any type).
// Outputs: OUT (stream, same packets as IN): the packets whose tick t has
//          first <= t <= last (last = -1: no upper bound) and
//          (t - first) % every == 0. Other ticks are absent downstream.
// Params:  every (int, ticks, >= 1, default 1)   keep one tick in `every`
//          first (int, tick, >= 0, default 0)    first tick kept
//          last  (int, tick, >= -1, default -1)  last tick kept; -1 = end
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

class Stride : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("core/Stride",
                   "Keeps every k-th tick of a stream within first..last.");
    c.Input(AnyStreamPort("IN", "packets of any type"));
    c.Output(AnyStreamPort("OUT", "the kept packets, unchanged"));
    c.params.Int("every", 1, "keep one tick in every `every`")
        .Min(1)
        .Units("ticks");
    c.params.Int("first", 0, "first tick kept").Min(0).Units("tick");
    c.params.Int("last", -1, "last tick kept (inclusive); -1 = to the end")
        .Min(-1)
        .Units("tick");
    // No state between ticks: the decision depends on the tick alone.
    c.concurrency = Concurrency::kParallel;
    return c;
  }

  Status Open(NodeContext& ctx) override {
    const int64_t first = ctx.params().GetInt("first");
    const int64_t last = ctx.params().GetInt("last");
    if (last >= 0 && last < first) {
      return InvalidArgumentError("last = " + std::to_string(last) +
                                  " violates last >= first (" +
                                  std::to_string(first) + ") or last = -1");
    }
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    Packet packet = ctx.InputPacket("IN");
    if (packet.IsEmpty()) return Status::Ok();
    const Params& p = ctx.params();
    const int64_t tick = packet.tick();
    const int64_t first = p.GetInt("first");
    const int64_t last = p.GetInt("last");
    if (tick < first || (last >= 0 && tick > last)) return Status::Ok();
    if ((tick - first) % p.GetInt("every") != 0) return Status::Ok();
    return ctx.EmitPacket("OUT", std::move(packet));
  }
};

}  // namespace

Status RegisterStride(NodeRegistry& registry) {
  return registry.Register<Stride>();
}

}  // namespace rir::core
