#pragma once
// Registration of the baselines plugin's nodes and what they share: the
// output port and the params of the training side.

#include "engine/runtime/node.h"
#include "engine/runtime/node_registry.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/ports.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/place/label_map_writer.h"
#include "plugins/baselines/training_set.h"

namespace rir::baselines {

inline constexpr SideOut<ArtifactList> kBaselineArtifacts{
    "ARTIFACTS",
    "records of OUTPUT/labels and OUTPUT/instances.yaml, once written "
    "(evaluation/LabelMetrics' PREDICTED_FILES)"};

// Params voxel_size_m, pixel_stride (the training images' overlap index)
// and cache_images, bound to `train` of the node's options.
template <typename O>
void BindTrainingParams(ParamBinding<O>& p, TrainingSetOptions O::*train) {
  using T = TrainingSetOptions;
  using K = KeyframeIndexOptions;
  p.Bind("voxel_size_m", Field(train, &T::index, &K::voxel_size_m),
         "overlap index: voxel edge")
      .Range(0.02, 2.0)
      .Units("m");
  p.Bind("pixel_stride", Field(train, &T::index, &K::pixel_stride),
         "overlap index: every n-th depth pixel per axis")
      .Range(1, 64);
  p.Bind("cache_images", Field(train, &T::cache_images),
         "decoded training images kept (about 3.4 MB each at 640x480)")
      .Range(1, 100000);
}

// The ports every baseline declares: the test views (SEQUENCE, RIG,
// TRAJECTORY?), the training side (TRAIN_*) and ARTIFACTS.
void AddBaselinePorts(NodeContract& c);

// What a baseline works on: the test views, the training set and the
// writer of its label maps (output_dir, label_map_writer.h).
struct BaselineRun {
  FrameViews test;
  std::unique_ptr<TrainingSet> train;
  LabelMapWriter writer;
};
StatusOr<BaselineRun> OpenBaselineRun(NodeContext& ctx,
                                      const TrainingSetOptions& train,
                                      const std::string& output_dir,
                                      const std::string& made_by);
// Counters images, training_cache_misses and stale_maps_removed; writes
// instances.yaml (the training instance table) and emits ARTIFACTS.
Status FinishBaselineRun(NodeContext& ctx, BaselineRun& run);

Status RegisterNearestPoseLabels(NodeRegistry& registry);   // nearest_pose.cc
Status RegisterWarpTrainingLabels(NodeRegistry& registry);  // warp_labels.cc

}  // namespace rir::baselines
