// sources/CollectSequence — collects a stream of rig frames into a
// re-readable sequence held in memory, for graphs whose frames exist only
// as a stream (a simulator rendering on the fly, a test scene): the
// annotation and evaluation nodes then take its SEQUENCE as they take a
// dataset source's.
//
// Inputs:  FRAMES (stream, collected) rir.RigFrame, in tick order
//          RIG (side) rir.Rig: the rig of the frames
//          TRUE_RIG (side, optional) rir.Rig: the ground-truth rig (the
//                 frames' ground-truth camera poses use it)
// Outputs: SEQUENCE (side) rir.FrameSequence (InMemoryFrameSequence,
//          engine/vision/io/frame_sequence.h)
// Memory: every frame of the stream, for the whole run: meant for small
// scenes. A dataset source's own SEQUENCE reads frames from disk instead.
//
// Example:
//   - name: sequence
//     type: sources/CollectSequence
//     inputs: {FRAMES: rig_frames, RIG: rig}
//     outputs: {SEQUENCE: sequence}

#include "engine/vision/io/frame_sequence.h"
#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

class CollectSequence : public Node {
 public:
  static constexpr CollectIn<RigFrame> kFrames{"FRAMES", "the frames"};
  static constexpr SideIn<Rig> kRig{"RIG", "the rig of the frames"};
  static constexpr SideIn<Rig> kTrueRig{"TRUE_RIG", "ground-truth rig",
                                        kOptionalPort};
  static constexpr SideOut<FrameSequence> kSequence{"SEQUENCE",
                                                    "the frames, in memory"};

  static NodeContract Contract() {
    NodeContract c("sources/CollectSequence",
                   "Collects a frame stream into a re-readable sequence "
                   "held in memory.");
    c.Input(kFrames).Input(kRig).Input(kTrueRig).Output(kSequence);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    std::optional<Rig> true_rig;
    RIR_ASSIGN_OR_RETURN(const Rig* truth, ctx.Input(kTrueRig));
    if (truth != nullptr) true_rig = *truth;
    std::vector<std::shared_ptr<const RigFrame>> frames;
    for (const Packet& packet : ctx.Collected(kFrames)) {
      RIR_ASSIGN_OR_RETURN(std::shared_ptr<const RigFrame> frame,
                           packet.Share<RigFrame>());
      frames.push_back(std::move(frame));
    }
    StatusOr<std::shared_ptr<const InMemoryFrameSequence>> sequence =
        InMemoryFrameSequence::Create(*rig, std::move(frames), true_rig);
    if (!sequence.ok()) return sequence.status().WithContext("FRAMES");
    ctx.AddCounter("frames", static_cast<double>((*sequence)->size()));
    return ctx.EmitPacket(kSequence, Packet::FromShared<FrameSequence>(
                                         std::move(sequence).value()));
  }
};

}  // namespace

Status RegisterCollectSequence(NodeRegistry& registry) {
  return registry.Register<CollectSequence>();
}

}  // namespace rir::sources
