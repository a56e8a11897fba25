// core/CountPackets — counts the packets of a stream.
//
// Inputs:  IN    (stream, any type, collected: the whole stream at once).
// Outputs: COUNT (side, std.int64): the number of packets IN carried.
// Counters: "packets" in the run report, the same number.
// Params:  none.
// Useful to check how many ticks survive a filter, and as the cheapest sink
// for benchmarks of a pipeline.
//
// Example:
//   - name: count
//     type: core/CountPackets
//     inputs:  {IN: key_frames}
//     outputs: {COUNT: key_frame_count}

#include <cstdint>

#include "engine/runtime/node.h"
#include "plugins/core/core_nodes.h"

namespace rir::core {
namespace {

class CountPackets : public Node {
 public:
  static constexpr CollectIn<AnyPayload> kIn{"IN", "packets of any type"};
  static constexpr SideOut<int64_t> kCount{"COUNT", "number of packets on IN"};

  static NodeContract Contract() {
    NodeContract c("core/CountPackets",
                   "Counts the packets of a stream (side int64 + counter).");
    c.Input(kIn).Output(kCount);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const int64_t count = static_cast<int64_t>(ctx.Collected(kIn).size());
    ctx.AddCounter("packets", static_cast<double>(count));
    return ctx.Emit(kCount, count);
  }
};

}  // namespace

Status RegisterCountPackets(NodeRegistry& registry) {
  return registry.Register<CountPackets>();
}

}  // namespace rir::core
