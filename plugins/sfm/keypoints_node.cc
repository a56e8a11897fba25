// sfm/Keypoints — lifted SIFT keypoints of every camera image of a frame.
//
// Inputs:  FRAMES (stream, rir.RigFrame), RIG (side, rir.Rig).
// Outputs: KEYPOINTS (stream, rir.sfm.FrameKeypoints).
// Params:  max_features, contrast_threshold, scratch_dir, feature_cache_mb.
// Descriptors, cv::KeyPoints and the coarse depth maps go to a FeatureStore
// (a scratch file in scratch_dir, empty: $TMPDIR or /tmp, with a cache of
// feature_cache_mb) as soon as they are extracted; the packets carry the
// store and the ids, plus the points and colours (issue 5: the tea area's
// 85,628 images must not hold every descriptor in memory). The file is removed
// when the last packet is released.
// Parallel: keeps no state between ticks (the store is created in Open and
// is thread-safe).
// Process-wide: creating the node calls KeepImageBuffersInHeap() (sift.h).
//
// Example:
//   - name: keypoints
//     type: sfm/Keypoints
//     inputs: {FRAMES: rig_frames, RIG: rig}
//     outputs: {KEYPOINTS: keypoints}

#include <cstdlib>
#include <memory>

#include "engine/runtime/node.h"
#include "engine/vision/features/feature_store.h"
#include "plugins/sfm/pipeline/keypoints.h"
#include "plugins/sfm/nodes.h"

namespace rir::sfm {
namespace {

struct KeypointsNodeOptions {
  SiftOptions sift;
  // Folder of the descriptor scratch file; empty: $TMPDIR, else /tmp.
  std::string scratch_dir;
  // Descriptors kept in memory besides the file.
  size_t feature_cache_mb = 1024;
};

const ParamBinding<KeypointsNodeOptions>& KeypointsParams() {
  static const ParamBinding<KeypointsNodeOptions> b = [] {
    using O = KeypointsNodeOptions;
    ParamBinding<O> p;
    p.Bind("max_features", Field(&O::sift, &SiftOptions::max_features),
           "strongest keypoints kept per image")
        .Range(0, 100000);
    p.Bind("contrast_threshold",
           Field(&O::sift, &SiftOptions::contrast_threshold),
           "SIFT DoG contrast threshold")
        .Range(1e-4, 1.0);
    p.Bind("scratch_dir", &O::scratch_dir,
           "directory of the descriptor scratch file (empty: $TMPDIR, else "
           "/tmp)");
    p.Bind("feature_cache_mb", &O::feature_cache_mb,
           "descriptors kept in memory besides the file (1 GB: every image "
           "of a ~10,000-image place)")
        .Range(0, 1 << 20)
        .Units("MiB");
    return p;
  }();
  return b;
}

class KeypointsNode : public Node {
 public:
  static constexpr StreamIn<RigFrame> kFrames{"FRAMES", "rig frames"};
  static constexpr SideIn<Rig> kRig{"RIG", "the rig of the frames"};
  static constexpr StreamOut<FrameKeypoints> kKeypoints{
      "KEYPOINTS", "lifted keypoints per camera"};

  static NodeContract Contract() {
    NodeContract c("sfm/Keypoints",
                   "SIFT keypoints lifted to 3D by depth, per camera image.");
    c.Input(kFrames).Input(kRig).Output(kKeypoints);
    KeypointsParams().AddTo(&c.params);
    c.concurrency = Concurrency::kParallel;
    return c;
  }

  // SIFT's per-call pyramid buffers stay in the heap (sift.h): 1.5x less
  // CPU per image than paying page faults for them on every call.
  KeypointsNode() { KeepImageBuffersInHeap(); }

  Status Open(NodeContext& ctx) override {
    options_ = KeypointsParams().Apply(ctx.params());
    std::string dir = options_.scratch_dir;
    if (dir.empty()) {
      const char* tmp = std::getenv("TMPDIR");
      dir = tmp != nullptr && *tmp != '\0' ? tmp : "/tmp";
    }
    const size_t cache_bytes = options_.feature_cache_mb << 20;
    StatusOr<std::unique_ptr<FeatureStore>> store =
        FeatureStore::Create(dir, cache_bytes);
    if (!store.ok()) {
      return store.status().WithContext("node " + ctx.node_name() +
                                        " (sfm/Keypoints), param scratch_dir");
    }
    store_ = std::move(*store);
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const RigFrame* frame, ctx.Input(kFrames));
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    RIR_ASSIGN_OR_RETURN(FrameKeypoints k,
                         ExtractFrameKeypoints(*rig, *frame, options_.sift));
    if (store_ == nullptr) {
      return FailedPreconditionError("sfm/Keypoints: Process before Open");
    }
    RIR_RETURN_IF_ERROR(SpillToStore(store_, &k));
    double n = 0;
    for (const LiftedFeatures& f : k.images) n += f.points_camera.size();
    ctx.AddCounter("keypoints", n);
    return ctx.Emit(kKeypoints, std::move(k));
  }

 private:
  // Set in Open, read only by the parallel Process calls.
  KeypointsNodeOptions options_;
  std::shared_ptr<FeatureStore> store_;  // shared with the emitted packets
};

}  // namespace

Status RegisterKeypointsNode(NodeRegistry& registry) {
  return registry.Register<KeypointsNode>();
}

}  // namespace rir::sfm
