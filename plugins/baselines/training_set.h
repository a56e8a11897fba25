#pragma once
// The training side of the nearest-view baselines (paper Table 2, "NN pose"
// and "bg+fgwarp"): the training images with their camera poses and label
// maps, an overlap index over them, and a bounded cache of decoded images.
//
// Ports (AddTrainingPorts): TRAIN_SEQUENCE, TRAIN_RIG, TRAIN_TRAJECTORY
// (optional; unconnected: the training frames' ground-truth poses) and
// TRAIN_LABELS (optional rir.Artifacts of kinds labels and instances, e.g.
// annotation/ReadPlace's LABELS; unconnected: the training frames' ground
// truth and TRAIN_INSTANCES). The baselines' test frames come in on the
// usual SEQUENCE, RIG and TRAJECTORY ports (frame_views.h).

#include <cstdint>
#include <list>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/runtime/node.h"
#include "engine/runtime/ports.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/place/keyframe_index.h"
#include "engine/vision/place/place_labels.h"

namespace rir::baselines {

struct TrainPorts {
  static constexpr SideIn<FrameSequence> kSequence{
      "TRAIN_SEQUENCE", "the training frames (a source's SEQUENCE)"};
  static constexpr SideIn<Rig> kRig{"TRAIN_RIG",
                                    "the rig of the training frames"};
  static constexpr SideIn<Trajectory> kTrajectory{
      "TRAIN_TRAJECTORY",
      "world_from_base of the training frames; unconnected: their "
      "ground-truth poses",
      kOptionalPort};
  static constexpr SideIn<ArtifactList> kLabels{
      "TRAIN_LABELS",
      "records of the training label maps and instances.yaml (a place's "
      "labels); unconnected: the training frames' ground truth",
      kOptionalPort};
  static constexpr SideIn<InstanceTable> kInstances{
      "TRAIN_INSTANCES",
      "instance table of the ground-truth training labels (the training "
      "source's INSTANCES); used when TRAIN_LABELS is unconnected",
      kOptionalPort};
};
inline constexpr ViewPortSet kTrainViewPorts{
    TrainPorts::kSequence, TrainPorts::kRig, TrainPorts::kTrajectory};

// Declares the TRAIN_* ports on a baseline's contract.
void AddTrainingPorts(NodeContract& c);

// One training image as the baselines read it.
struct TrainingImage {
  cv::Mat depth_m;  // CV_32FC1
  cv::Mat color;    // CV_8UC3 BGR
  cv::Mat labels;   // CV_32SC1 instance ids, 0 = none
};

struct TrainingSetOptions {
  KeyframeIndexOptions index;
  int cache_images = 384;  // decoded training images kept (LRU)
};

class TrainingSet {
 public:
  // Collects the training views from the TRAIN_* ports, opens their labels
  // and indexes every labelled training image by what it sees (one pass
  // over the training frames). Fails naming the port when an input is
  // missing or inconsistent, and when no training image has labels.
  static StatusOr<std::unique_ptr<TrainingSet>> Open(
      NodeContext& ctx, const TrainingSetOptions& options);

  const FrameViews& views() const { return views_; }
  const InstanceTable& instances() const { return instances_; }
  int64_t num_labelled() const { return num_labelled_; }

  // Labelled training images overlapping the view of `camera` at
  // `world_from_camera`, most shared voxels first (the first max_results,
  // 0: all); `frame` of each entry is an index into views().views.
  std::vector<KeyframeOverlap> Overlapping(const Camera& camera,
                                           const Rigid3d& world_from_camera,
                                           int64_t min_shared,
                                           size_t max_results = 0) const;

  // The image of views().views[view_index], decoded once and kept while it
  // is among the `cache_images` most recently used. Reading a frame caches
  // its other labelled cameras too (they are decoded together). Not
  // thread-safe. Errors name the file or frame.
  StatusOr<std::shared_ptr<const TrainingImage>> Get(int view_index);

  int64_t cache_misses() const { return misses_; }

 private:
  TrainingSet() = default;
  void Insert(int view_index, TrainingImage image);

  FrameViews views_;
  std::optional<PlaceLabels> labels_;
  InstanceTable instances_;
  KeyframeIndex index_;
  std::vector<bool> labelled_;  // per view
  int64_t num_labelled_ = 0;
  int cache_images_ = 384;
  std::list<int> lru_;  // most recent first
  std::unordered_map<int, std::pair<std::shared_ptr<const TrainingImage>,
                                    std::list<int>::iterator>>
      cache_;
  int64_t misses_ = 0;
};

}  // namespace rir::baselines
