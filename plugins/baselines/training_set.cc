#include "plugins/baselines/training_set.h"

#include <set>

#include "engine/runtime/read_ahead.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/place/place_manifest.h"

namespace rir::baselines {

void AddTrainingPorts(NodeContract& c) {
  AddViewPorts(c, kTrainViewPorts);
  c.Input(TrainPorts::kLabels);
  c.Input(
      TrainPorts::kInstances.Spec().SameSourceAs(TrainPorts::kSequence.name()));
}

StatusOr<std::unique_ptr<TrainingSet>> TrainingSet::Open(
    NodeContext& ctx, const TrainingSetOptions& options) {
  std::unique_ptr<TrainingSet> set(new TrainingSet());
  set->cache_images_ = options.cache_images < 1 ? 1 : options.cache_images;
  RIR_ASSIGN_OR_RETURN(set->views_, CollectViews(ctx, kTrainViewPorts));
  const FrameViews& views = set->views_;
  RIR_ASSIGN_OR_RETURN(set->labels_, OpenLabelsInput(ctx, TrainPorts::kLabels,
                                                     views.camera_names));
  ViewLabels from = ViewLabels::kTruth;
  if (set->labels_) {
    from = ViewLabels::kPlaceRequired;
    set->instances_ = set->labels_->instances();
  } else {
    if (!ctx.IsConnected(TrainPorts::kInstances)) {
      return InvalidArgumentError(
          "TRAIN_LABELS is unconnected, so the training frames' ground "
          "truth is used: connect TRAIN_INSTANCES (the training source's "
          "INSTANCES) too");
    }
    RIR_ASSIGN_OR_RETURN(
        const InstanceTable* table,
        ctx.Input<InstanceTable>(TrainPorts::kInstances.name()));
    set->instances_ = *table;
  }
  RIR_ASSIGN_OR_RETURN(KeyframeIndexBuilder builder,
                       KeyframeIndexBuilder::Create(options.index));
  set->labelled_.assign(views.views.size(), false);
  const PlaceLabels* labels = set->labels_ ? &*set->labels_ : nullptr;
  ReadAhead<LabelledView> ahead(
      static_cast<int64_t>(views.views.size()), 2, [&](int64_t i) {
        return LoadLabelledView(views, views.views[static_cast<size_t>(i)],
                                labels, from);
      });
  for (size_t i = 0; i < views.views.size(); ++i) {
    LabelledView loaded = ahead.Next();
    RIR_RETURN_IF_ERROR(loaded.status.WithContext("TRAIN_SEQUENCE"));
    if (loaded.no_map || loaded.ids.empty()) continue;
    const View& view = views.views[i];
    RIR_RETURN_IF_ERROR(builder.Add(static_cast<int>(i), view.key.camera,
                                    *view.camera, view.world_from_camera,
                                    loaded.images.image->depth));
    set->labelled_[i] = true;
    ++set->num_labelled_;
  }
  if (set->num_labelled_ == 0) {
    return FailedPreconditionError(
        std::string(labels ? "TRAIN_LABELS" : "TRAIN_SEQUENCE") +
        ": none of the " + std::to_string(views.views.size()) +
        " training images has a label map");
  }
  set->index_ = builder.Finish();
  ctx.AddCounter("training_images", static_cast<double>(views.views.size()));
  ctx.AddCounter("training_images_labelled",
                 static_cast<double>(set->num_labelled_));
  return set;
}

std::vector<KeyframeOverlap> TrainingSet::Overlapping(
    const Camera& camera, const Rigid3d& world_from_camera,
    int64_t min_shared) const {
  return index_.Query(camera, world_from_camera, min_shared);
}

Status TrainingSet::Insert(int view_index, TrainingImage image) {
  auto it = cache_.find(view_index);
  if (it != cache_.end()) return Status::Ok();
  lru_.push_front(view_index);
  cache_[view_index] = {std::make_shared<const TrainingImage>(std::move(image)),
                        lru_.begin()};
  while (static_cast<int>(cache_.size()) > cache_images_) {
    cache_.erase(lru_.back());
    lru_.pop_back();
  }
  return Status::Ok();
}

StatusOr<std::shared_ptr<const TrainingImage>> TrainingSet::Get(
    int view_index) {
  if (view_index < 0 || view_index >= static_cast<int>(views_.views.size()) ||
      !labelled_[static_cast<size_t>(view_index)]) {
    return InternalError("TrainingSet::Get: view " +
                         std::to_string(view_index) + " is not labelled");
  }
  auto it = cache_.find(view_index);
  if (it != cache_.end()) {
    lru_.splice(lru_.begin(), lru_, it->second.second);
    return it->second.first;
  }
  ++misses_;
  // The requested view last, so that eviction never drops it.
  const int64_t frame = views_.views[static_cast<size_t>(view_index)].index;
  std::vector<int> same_frame;
  for (int j = view_index; j >= 0 && views_.views[j].index == frame; --j) {
    same_frame.push_back(j);
  }
  for (size_t j = static_cast<size_t>(view_index) + 1;
       j < views_.views.size() && views_.views[j].index == frame; ++j) {
    same_frame.push_back(static_cast<int>(j));
  }
  std::reverse(same_frame.begin(), same_frame.end());
  const PlaceLabels* labels = labels_ ? &*labels_ : nullptr;
  const ViewLabels from =
      labels ? ViewLabels::kPlaceRequired : ViewLabels::kTruth;
  for (int j : same_frame) {
    if (!labelled_[static_cast<size_t>(j)] || cache_.count(j)) continue;
    LabelledView loaded =
        LoadLabelledView(views_, views_.views[j], labels, from);
    RIR_RETURN_IF_ERROR(loaded.status.WithContext("TRAIN_SEQUENCE"));
    TrainingImage image;
    image.depth_m = loaded.images.image->depth;
    image.color = loaded.images.image->color;
    image.labels = loaded.ids;
    RIR_RETURN_IF_ERROR(Insert(j, std::move(image)));
  }
  return cache_.at(view_index).first;
}

StatusOr<LabelWriter> LabelWriter::Open(const std::string& dir,
                                        const std::vector<std::string>& cameras,
                                        const std::string& made_by) {
  if (dir.empty()) {
    return InvalidArgumentError(
        "param output_dir: required (the folder of "
        "the predicted label maps)");
  }
  RIR_RETURN_IF_ERROR(RefuseRigSequence(dir, "output_dir"));
  LabelWriter w;
  w.dir_ = dir;
  w.cameras_ = cameras;
  w.made_by_ = made_by;
  return w;
}

Status LabelWriter::Write(const ImageKey& key, const cv::Mat& ids) {
  const std::string path =
      dir_ + "/labels/" + ImageKeyName(key, cameras_) + ".png";
  written_.push_back(NormalPath(path));
  return WriteLabelImage(path, ids);
}

StatusOr<ArtifactList> LabelWriter::Finish(const InstanceTable& instances,
                                           NodeContext& ctx) {
  const std::set<std::string> written(written_.begin(), written_.end());
  RIR_ASSIGN_OR_RETURN(
      int64_t removed,
      RemoveStaleNumbered(dir_ + "/labels", cameras_, ".png", written));
  ctx.AddCounter("stale_maps_removed", static_cast<double>(removed));
  RIR_RETURN_IF_ERROR(WriteInstanceTable(instances, dir_ + "/instances.yaml"));
  ArtifactList files;
  files.items.push_back({"labels", dir_ + "/labels", true, kLabelsWhat,
                         made_by_, static_cast<int64_t>(written.size())});
  files.items.push_back({"instances", dir_ + "/instances.yaml", false,
                         kInstancesWhat, made_by_, -1});
  return files;
}

}  // namespace rir::baselines
