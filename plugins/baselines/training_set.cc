#include "plugins/baselines/training_set.h"

#include "engine/runtime/read_ahead.h"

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
  if (set->labels_) {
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
  // The index needs depth only: a place's label map is not read here (Has
  // says whether there is one), the ground truth comes with the frame.
  ReadAhead<LabelledView> ahead(
      static_cast<int64_t>(views.views.size()), 2, [&](int64_t i) {
        const View& view = views.views[static_cast<size_t>(i)];
        if (labels != nullptr && !labels->Has(view.key)) {
          LabelledView none;
          none.no_map = true;
          return none;
        }
        return LoadLabelledView(
            views, view, nullptr,
            labels ? ViewLabels::kNone : ViewLabels::kTruth);
      });
  for (size_t i = 0; i < views.views.size(); ++i) {
    LabelledView loaded = ahead.Next();
    RIR_RETURN_IF_ERROR(loaded.status.WithContext("TRAIN_SEQUENCE"));
    if (loaded.no_map || (labels == nullptr && loaded.ids.empty())) continue;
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
    int64_t min_shared, size_t max_results) const {
  return index_.Query(camera, world_from_camera, min_shared, max_results);
}

void TrainingSet::Insert(int view_index, TrainingImage image) {
  if (cache_.count(view_index)) return;
  lru_.push_front(view_index);
  cache_[view_index] = {std::make_shared<const TrainingImage>(std::move(image)),
                        lru_.begin()};
  while (static_cast<int>(cache_.size()) > cache_images_) {
    cache_.erase(lru_.back());
    lru_.pop_back();
  }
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
  // The frame's other views first and the requested one last, so that
  // eviction never drops it.
  const int64_t frame = views_.views[static_cast<size_t>(view_index)].index;
  size_t first = static_cast<size_t>(view_index);
  while (first > 0 && views_.views[first - 1].index == frame) --first;
  std::vector<int> order;
  for (size_t j = first;
       j < views_.views.size() && views_.views[j].index == frame; ++j) {
    if (static_cast<int>(j) != view_index) order.push_back(static_cast<int>(j));
  }
  order.push_back(view_index);
  const PlaceLabels* labels = labels_ ? &*labels_ : nullptr;
  const ViewLabels from =
      labels ? ViewLabels::kPlaceRequired : ViewLabels::kTruth;
  for (int j : order) {
    if (!labelled_[static_cast<size_t>(j)] || cache_.count(j)) continue;
    LabelledView loaded =
        LoadLabelledView(views_, views_.views[j], labels, from);
    RIR_RETURN_IF_ERROR(loaded.status.WithContext("TRAIN_SEQUENCE"));
    TrainingImage image;
    image.depth_m = loaded.images.image->depth;
    image.color = loaded.images.image->color;
    image.labels = loaded.ids;
    Insert(j, std::move(image));
  }
  return cache_.at(view_index).first;
}

}  // namespace rir::baselines
