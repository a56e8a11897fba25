#include "engine/vision/io/frame_views.h"

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace rir {
namespace {

Status CheckFrame(const RigFrame& frame, const Rig& rig,
                  const std::string& port) {
  if (frame.images.size() != rig.cameras.size()) {
    return InvalidArgumentError(
        port + " tick " + std::to_string(frame.tick) + ": " +
        std::to_string(frame.images.size()) + " images for a rig of " +
        std::to_string(rig.cameras.size()) + " cameras");
  }
  return Status::Ok();
}

Status NoPose(int64_t tick, const Camera& camera, const ViewPortSet& ports) {
  return FailedPreconditionError(
      std::string(ports.sequence.name()) + " tick " + std::to_string(tick) +
      ", camera " + camera.name + ": no pose (connect " +
      ports.trajectory.name() + " or use a dataset with ground-truth poses)");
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

namespace {

// RIG (the cameras the views use) must be the sequence's rig, calibrated
// or not: the same cameras in the same order.
Status CheckRig(const Rig& rig, const FrameSequence& sequence,
                const ViewPortSet& ports) {
  std::string ours, theirs;
  for (const Camera& c : rig.cameras)
    ours += (ours.empty() ? "" : ", ") + c.name;
  for (const Camera& c : sequence.rig().cameras) {
    theirs += (theirs.empty() ? "" : ", ") + c.name;
  }
  if (ours != theirs) {
    return InvalidArgumentError(
        std::string(ports.rig.name()) + " has cameras [" + ours +
        "], but the frames of " + ports.sequence.name() + " (" +
        sequence.Describe() + ") have [" + theirs + "]");
  }
  return Status::Ok();
}

}  // namespace

StatusOr<ViewImages> FrameViews::Load(const View& view) const {
  if (view.index != last_index_) {
    StatusOr<std::shared_ptr<const RigFrame>> frame =
        sequence->Read(view.index);
    if (!frame.ok()) return frame.status().WithContext(sequence_port);
    RIR_RETURN_IF_ERROR(CheckFrame(**frame, rig, sequence_port));
    last_frame_ = std::move(frame).value();
    last_index_ = view.index;
  }
  ViewImages out;
  out.frame = last_frame_;
  const int c = view.key.camera;
  out.image = &out.frame->images[c];
  if (c < static_cast<int>(out.frame->labels.size()) && out.frame->labels[c]) {
    out.truth = &*out.frame->labels[c];
  }
  return out;
}

void AddViewPorts(NodeContract& c, const ViewPortSet& ports) {
  c.Input(ports.sequence);
  c.Input(ports.rig.Spec().SameSourceAs(ports.sequence.name()));
  c.Input(ports.trajectory.Spec().SameSourceAs(ports.sequence.name()));
}

StatusOr<FrameViews> CollectViews(NodeContext& ctx, const ViewPortSet& ports) {
  FrameViews out;
  out.sequence_port = ports.sequence.name();
  RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(ports.rig));
  out.rig = *rig;
  for (const Camera& cam : out.rig.cameras)
    out.camera_names.push_back(cam.name);
  StatusOr<std::shared_ptr<const FrameSequence>> sequence =
      ctx.InputPacket(ports.sequence).Share<FrameSequence>();
  if (!sequence.ok()) {
    return sequence.status().WithContext(std::string("input ") +
                                         ports.sequence.name());
  }
  out.sequence = std::move(sequence).value();
  const FrameSequence& seq = *out.sequence;
  RIR_RETURN_IF_ERROR(CheckRig(out.rig, seq, ports));
  const Trajectory* trajectory = nullptr;
  if (ctx.IsConnected(ports.trajectory)) {
    // Connected: a value is required (the typed Input would give nullptr).
    RIR_ASSIGN_OR_RETURN(trajectory,
                         ctx.Input<Trajectory>(ports.trajectory.name()));
  }
  for (int64_t i = 0; i < seq.size(); ++i) {
    const int64_t tick = seq.tick(i);
    ++out.num_frames;
    std::optional<Rigid3d> world_from_base;
    bool interpolated = false;
    if (trajectory != nullptr) {
      world_from_base = PlacedPose(*trajectory, seq.timestamp_s(i));
      interpolated = !trajectory->HasEntryAt(seq.timestamp_s(i));
      if (!world_from_base) {
        // Not reconstructed: the trajectory's pose, not the ground truth,
        // is what the run uses, so the frame has none.
        out.unplaced_ticks.push_back(tick);
        continue;
      }
    }
    for (size_t c = 0; c < out.rig.cameras.size(); ++c) {
      View view;
      view.key = ImageKey{tick, static_cast<int>(c)};
      view.camera = &out.rig.cameras[c];
      view.index = i;
      view.interpolated = interpolated;
      // Ground truth without images: the sequence's pose of the camera
      // (the true rig's, e.g. the simulator's perturbed rig).
      std::optional<Rigid3d> pose =
          world_from_base ? *world_from_base * view.camera->base_from_camera
                          : seq.world_from_camera(i, static_cast<int>(c));
      if (!pose) return NoPose(tick, *view.camera, ports);
      view.world_from_camera = *pose;
      out.views.push_back(view);
    }
  }
  std::sort(out.views.begin(), out.views.end(),
            [](const View& a, const View& b) { return a.key < b.key; });
  std::sort(out.unplaced_ticks.begin(), out.unplaced_ticks.end());
  ReportUnplaced(ctx, out);
  if (out.views.empty() && !out.unplaced_ticks.empty()) {
    return NotFoundError(
        std::string(ports.trajectory.name()) + ": none of the " +
        std::to_string(out.num_frames) + " frames has a pose within " +
        GapText() +
        " of its timestamp (SfM placed none, or the trajectory is of "
        "another sequence)");
  }
  return out;
}

}  // namespace rir
