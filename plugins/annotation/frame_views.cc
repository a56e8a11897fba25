#include "plugins/annotation/frame_views.h"

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace rir::annotation {
namespace {

Status CheckFrame(const RigFrame& frame, const Rig& rig) {
  if (frame.images.size() != rig.cameras.size()) {
    return InvalidArgumentError(
        "FRAMES tick " + std::to_string(frame.tick) + ": " +
        std::to_string(frame.images.size()) + " images for a rig of " +
        std::to_string(rig.cameras.size()) + " cameras");
  }
  return Status::Ok();
}

Status NoPose(int64_t tick, const Camera& camera) {
  return FailedPreconditionError(
      "FRAMES tick " + std::to_string(tick) + ", camera " + camera.name +
      ": no pose (connect TRAJECTORY or use a dataset with ground-truth "
      "poses)");
}

// "0.2 s".
std::string GapText() {
  char text[32];
  std::snprintf(text, sizeof(text), "%g s", kMaxTrajectoryGapS);
  return text;
}

// Ticks as "0, 7, 9" (the first 10, then "...").
std::string TickList(const std::vector<int64_t>& ticks) {
  std::string out;
  for (size_t i = 0; i < ticks.size() && i < 10; ++i) {
    out += (i ? ", " : "") + std::to_string(ticks[i]);
  }
  if (ticks.size() > 10) out += ", ...";
  return out;
}

// Counter, node status and a stderr line: a skipped frame is never silent.
void ReportUnplaced(NodeContext& ctx, const FrameViews& views) {
  ctx.AddCounter("unplaced_frames",
                 static_cast<double>(views.unplaced_ticks.size()));
  if (views.unplaced_ticks.empty()) return;
  const std::string text =
      "skipped " + std::to_string(views.unplaced_ticks.size()) + " of " +
      std::to_string(views.num_frames) +
      " frames without a trajectory pose within " + GapText() +
      " (unplaced by SfM): ticks " + TickList(views.unplaced_ticks);
  ctx.SetStatus(text);
  std::cerr << ctx.node_name() << ": " << text << "\n";
}

}  // namespace

void ReportSkippedImages(NodeContext& ctx, const std::string& what,
                         const std::vector<ImageKey>& keys,
                         const FrameViews& views) {
  ctx.AddCounter("skipped_unplaced_images", static_cast<double>(keys.size()));
  if (keys.empty()) return;
  std::string text = what + ": skipped " + std::to_string(keys.size()) +
                     " image" + (keys.size() == 1 ? "" : "s") +
                     " of unplaced frames:";
  for (size_t i = 0; i < keys.size() && i < 10; ++i) {
    text += (i ? ", " : " ") + ImageKeyName(keys[i], views.camera_names);
  }
  if (keys.size() > 10) text += ", ...";
  ctx.SetStatus(text);
  std::cerr << ctx.node_name() << ": " << text << "\n";
}

bool FrameViews::IsUnplaced(int64_t tick) const {
  return std::binary_search(unplaced_ticks.begin(), unplaced_ticks.end(), tick);
}

const View* FrameViews::Find(const ImageKey& key) const {
  auto it = std::lower_bound(
      views.begin(), views.end(), key,
      [](const View& v, const ImageKey& k) { return v.key < k; });
  return it != views.end() && it->key == key ? &*it : nullptr;
}

StatusOr<ViewImages> FrameViews::Load(const View& view) const {
  ViewImages out;
  if (dataset == nullptr) {
    const RigFrame* frame = frames.at(view.index).Get<RigFrame>().value();
    // The packet in `frames` owns the payload: a non-owning pointer.
    out.frame = std::shared_ptr<const RigFrame>(std::shared_ptr<void>(), frame);
  } else {
    if (view.index != last_index_) {
      StatusOr<RigFrame> frame = dataset->ReadFrame(view.index);
      if (!frame.ok()) return frame.status().WithContext("param dataset");
      RIR_RETURN_IF_ERROR(CheckFrame(*frame, rig));
      last_frame_ = std::make_shared<const RigFrame>(std::move(frame).value());
      last_index_ = view.index;
    }
    out.frame = last_frame_;
  }
  const int c = view.key.camera;
  out.image = &out.frame->images[c];
  if (c < static_cast<int>(out.frame->labels.size()) && out.frame->labels[c]) {
    out.truth = &*out.frame->labels[c];
  }
  return out;
}

void AddViewPorts(NodeContract& c) {
  c.Input(StreamPort<RigFrame>("FRAMES",
                               "RGB-D frames of the place; unconnected: "
                               "read `dataset` frame by frame")
              .Collect()
              .Optional());
  c.Input(SidePort<Rig>("RIG", "the rig the frames were taken with"));
  c.Input(SidePort<Trajectory>(
              "TRAJECTORY",
              "world_from_base per frame (e.g. SfM); unconnected: the "
              "frames' ground-truth poses")
              .Optional());
  c.params.Path("dataset", "",
                "dataset folder read frame by frame instead of FRAMES");
  c.params.Int("dataset_stride", 1, "the source's stride over `dataset`")
      .Range(1, 1000000)
      .Units("frames");
}

StatusOr<FrameViews> CollectViews(NodeContext& ctx) {
  FrameViews out;
  RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input<Rig>("RIG"));
  out.rig = *rig;
  for (const Camera& cam : out.rig.cameras)
    out.camera_names.push_back(cam.name);
  const Trajectory* trajectory = nullptr;
  if (ctx.IsConnected("TRAJECTORY")) {
    RIR_ASSIGN_OR_RETURN(trajectory, ctx.Input<Trajectory>("TRAJECTORY"));
  }
  const std::string& path = ctx.params().GetString("dataset");
  const bool connected = ctx.IsConnected("FRAMES");
  if (connected == !path.empty()) {
    return InvalidArgumentError(
        connected ? "param dataset: set while FRAMES is connected; use one"
                  : "FRAMES is not connected and param dataset is empty: "
                    "give the node its frames one way");
  }
  auto add_views = [&](int64_t index, int64_t tick, double stamp_s,
                       const RigFrame* frame) -> Status {
    ++out.num_frames;
    std::optional<Rigid3d> world_from_base;
    if (trajectory != nullptr) {
      world_from_base = trajectory->Interpolate(stamp_s, kMaxTrajectoryGapS);
      if (!world_from_base) {
        // Not reconstructed: the trajectory's pose, not the ground truth,
        // is what the run uses, so the frame has none.
        out.unplaced_ticks.push_back(tick);
        return Status::Ok();
      }
    }
    // Ground truth without images: the dataset's base pose and its true
    // rig (the simulator's perturbed rig), as the frames' per-camera poses.
    std::optional<Rigid3d> gt_world_from_base;
    if (!world_from_base && frame == nullptr) {
      gt_world_from_base = out.dataset->world_from_base(index);
    }
    for (size_t c = 0; c < out.rig.cameras.size(); ++c) {
      View view;
      view.key = ImageKey{tick, static_cast<int>(c)};
      view.camera = &out.rig.cameras[c];
      view.index = index;
      std::optional<Rigid3d> pose;
      if (world_from_base) {
        pose = *world_from_base * view.camera->base_from_camera;
      } else if (frame != nullptr) {
        pose = WorldFromCamera(*frame, out.rig, static_cast<int>(c));
      } else if (gt_world_from_base) {
        pose = *gt_world_from_base *
               out.dataset->true_rig().cameras[c].base_from_camera;
      }
      if (!pose) return NoPose(tick, *view.camera);
      view.world_from_camera = *pose;
      out.views.push_back(view);
    }
    return Status::Ok();
  };
  if (connected) {
    out.frames = ctx.Collected("FRAMES");
    for (size_t i = 0; i < out.frames.size(); ++i) {
      RIR_ASSIGN_OR_RETURN(const RigFrame* frame,
                           out.frames[i].Get<RigFrame>());
      RIR_RETURN_IF_ERROR(CheckFrame(*frame, out.rig));
      RIR_RETURN_IF_ERROR(add_views(static_cast<int64_t>(i), frame->tick,
                                    frame->timestamp_s, frame));
    }
  } else {
    DatasetOptions options;
    options.stride = ctx.params().GetInt("dataset_stride");
    options.cameras = out.camera_names;
    StatusOr<std::unique_ptr<DatasetReader>> reader =
        OpenDataset(path, options);
    if (!reader.ok()) return reader.status().WithContext("param dataset");
    out.dataset = std::move(reader).value();
    for (int64_t i = 0; i < out.dataset->num_frames(); ++i) {
      RIR_RETURN_IF_ERROR(
          add_views(i, i, out.dataset->timestamp_s(i), nullptr));
    }
  }
  std::sort(out.views.begin(), out.views.end(),
            [](const View& a, const View& b) { return a.key < b.key; });
  std::sort(out.unplaced_ticks.begin(), out.unplaced_ticks.end());
  ReportUnplaced(ctx, out);
  if (out.views.empty() && !out.unplaced_ticks.empty()) {
    return NotFoundError(
        "TRAJECTORY: none of the " + std::to_string(out.num_frames) +
        " frames has a pose within " + GapText() +
        " of its timestamp (SfM placed none, or the trajectory is of "
        "another sequence)");
  }
  return out;
}

}  // namespace rir::annotation
