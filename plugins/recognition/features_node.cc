// recognition/ExtractFeatures — every test rig frame's lifted SIFT, all
// cameras (pipeline/localize.h ExtractFrameFeatures), with the depth's
// one-pixel holes filled first, as the place's keyframes
// (test_place.h): sparse sensor depth (APC keeps one pixel in four) would
// leave dots to warp, join and grow.
//
// Inputs:  FRAMES (stream, rir.RigFrame), RIG (side, rir.Rig: it must have
//          the place's cameras and sizes).
// Outputs: FEATURED (stream, rir.recognition.FeaturedFrame).
// Params:  place (the place directory: its calibrated rig lifts the
//          keypoints, as the keyframes'; only place.yaml and the rig are
//          read). The SIFT is the test phase's (TestPhaseSift), the one the
//          place loader extracts from the keyframes (TestPlaceOptions).
//
// A stage of its own, and parallel, because a frame's features need
// nothing of the other frames: the next frames' SIFT runs on the other
// core while the serial Localize tracks this one, so SIFT is off the
// serial path that sets the pipeline's rate.

#include <chrono>
#include <string>

#include "engine/runtime/node.h"
#include "engine/runtime/ports.h"
#include "engine/vision/geometry/depth_holes.h"
#include "plugins/recognition/recognition_nodes.h"

namespace rir::recognition {
namespace {

class ExtractFeatures : public Node {
 public:
  static constexpr StreamIn<RigFrame> kFrames{"FRAMES", "test rig frames"};
  static constexpr SideIn<Rig> kRig{"RIG", "the rig of the test frames"};
  static constexpr StreamOut<FeaturedFrame> kFeatured{
      "FEATURED", "the frame (depth holes filled) with its lifted SIFT"};

  static NodeContract Contract() {
    NodeContract c("recognition/ExtractFeatures",
                   "Lifted SIFT of every camera of each test frame "
                   "(localisation's and recognition's keypoints).");
    c.Input(kFrames).Input(kRig).Output(kFeatured);
    c.params.Path("place", "", "the place directory (place.yaml)").Required();
    c.concurrency = Concurrency::kParallel;
    return c;
  }

  ExtractFeatures() { KeepImageBuffersInHeap(); }

  Status Open(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    const std::string place = ctx.params().GetString("place");
    StatusOr<Rig> place_rig = CheckRigMatchesPlaceDir(*rig, place, "input RIG");
    if (!place_rig.ok()) return place_rig.status().WithContext("param place");
    rig_ = std::move(*place_rig);
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const RigFrame* frame, ctx.Input(kFrames));
    const auto t0 = std::chrono::steady_clock::now();
    FeaturedFrame out;
    out.frame = *frame;
    for (RgbdImage& image : out.frame.images) {
      image.depth = FillOnePixelDepthHoles(image.depth);
    }
    StatusOr<std::vector<LiftedFeatures>> features =
        ExtractFrameFeatures(rig_, out.frame.images, TestPhaseSift());
    if (!features.ok()) {
      return features.status().WithContext("tick " +
                                           std::to_string(frame->tick));
    }
    out.features = std::move(*features);
    out.features_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
    return ctx.Emit(kFeatured, std::move(out));
  }

 private:
  Rig rig_;  // the place's; read only after Open (Process runs in parallel)
};

}  // namespace

Status RegisterExtractFeatures(NodeRegistry& registry) {
  return registry.Register<ExtractFeatures>();
}

}  // namespace rir::recognition
