#include "plugins/annotation/frame_views.h"

#include <algorithm>

#include "engine/vision/dataset.h"

namespace rir::annotation {

const View* FrameViews::Find(const ImageKey& key) const {
  auto it = std::lower_bound(
      views.begin(), views.end(), key,
      [](const View& v, const ImageKey& k) { return v.key < k; });
  return it != views.end() && it->key == key ? &*it : nullptr;
}

void AddViewPorts(NodeContract& c) {
  c.Input(
      StreamPort<RigFrame>("FRAMES", "RGB-D frames of the place").Collect());
  c.Input(SidePort<Rig>("RIG", "the rig the frames were taken with"));
  c.Input(SidePort<Trajectory>(
              "TRAJECTORY",
              "world_from_base per frame (e.g. SfM); unconnected: the "
              "frames' ground-truth poses")
              .Optional());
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
  out.frames = ctx.Collected("FRAMES");
  for (const Packet& packet : out.frames) {
    RIR_ASSIGN_OR_RETURN(const RigFrame* frame, packet.Get<RigFrame>());
    const std::string where = "FRAMES tick " + std::to_string(frame->tick);
    if (frame->images.size() != out.rig.cameras.size()) {
      return InvalidArgumentError(
          where + ": " + std::to_string(frame->images.size()) +
          " images for a rig of " + std::to_string(out.rig.cameras.size()) +
          " cameras");
    }
    std::optional<Rigid3d> world_from_base;
    if (trajectory != nullptr) {
      // A frame far from every trajectory pose was not reconstructed: a
      // pose made up from distant neighbours would warp labels wrongly.
      world_from_base = trajectory->Interpolate(frame->timestamp_s, 0.2);
      if (!world_from_base) {
        return NotFoundError(where +
                             ": no trajectory pose within 0.2 s of t = " +
                             std::to_string(frame->timestamp_s) + " s");
      }
    }
    for (size_t c = 0; c < frame->images.size(); ++c) {
      View view;
      view.key = ImageKey{frame->tick, static_cast<int>(c)};
      view.image = &frame->images[c];
      view.camera = &out.rig.cameras[c];
      if (c < frame->labels.size() && frame->labels[c]) {
        view.truth = &*frame->labels[c];
      }
      std::optional<Rigid3d> pose;
      if (world_from_base) {
        pose = *world_from_base * view.camera->base_from_camera;
      } else {
        pose = WorldFromCamera(*frame, out.rig, static_cast<int>(c));
      }
      if (!pose) {
        return FailedPreconditionError(
            where + ", camera " + view.camera->name +
            ": no pose (connect TRAJECTORY or use a dataset with ground-truth "
            "poses)");
      }
      view.world_from_camera = *pose;
      out.views.push_back(view);
    }
  }
  std::sort(out.views.begin(), out.views.end(),
            [](const View& a, const View& b) { return a.key < b.key; });
  return out;
}

}  // namespace rir::annotation
