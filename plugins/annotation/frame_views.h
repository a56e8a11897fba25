#pragma once
// The images of a collected rig-frame stream with their camera poses, as the
// annotation nodes see them. Poses come from a trajectory side input
// (world_from_base, e.g. SfM's, interpolated at the frame timestamp) when one
// is connected, else from the frames' ground truth (datasets, simulator).

#include <string>
#include <vector>

#include "engine/runtime/node.h"
#include "engine/vision/annotation_types.h"
#include "engine/vision/types.h"

namespace rir::annotation {

struct View {
  ImageKey key;
  const RgbdImage* image = nullptr;  // owned by the frame packet
  const LabelMap* truth = nullptr;   // ground-truth labels, or nullptr
  const Camera* camera = nullptr;    // owned by FrameViews::rig
  Rigid3d world_from_camera;
};

struct FrameViews {
  FrameViews() = default;
  // Views point into `rig` and `frames`: moving keeps them valid, copying
  // would not.
  FrameViews(const FrameViews&) = delete;
  FrameViews& operator=(const FrameViews&) = delete;
  FrameViews(FrameViews&&) = default;
  FrameViews& operator=(FrameViews&&) = default;

  Rig rig;
  std::vector<Packet> frames;  // keeps the payloads alive
  std::vector<View> views;     // by (tick, camera)
  std::vector<std::string> camera_names;
  // The view of `key`, or nullptr.
  const View* Find(const ImageKey& key) const;
};

// Reads ports FRAMES (collected rir.RigFrame), RIG (side rir.Rig) and
// TRAJECTORY (optional side rir.Trajectory). Fails naming the frame when a
// pose is missing (no trajectory entry near its timestamp and no ground
// truth) or a frame's images do not match the rig.
StatusOr<FrameViews> CollectViews(NodeContext& ctx);

// Ports CollectViews reads, for node contracts.
void AddViewPorts(NodeContract& c);

}  // namespace rir::annotation
