#pragma once
// The test scene of the place plugin's tests: a 6 x 6 x 3 m room (floor,
// ceiling, four walls with their own ids) of the annotation test scene
// (plugins/annotation/test_scene.h), seen by its 160 x 120 camera from the
// room's middle, and FrameViews over frames held in memory with their
// ground-truth poses (what CollectViews gives a node without TRAJECTORY).

#include <memory>
#include <vector>

#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/frame_views.h"
#include "plugins/annotation/test_scene.h"

namespace rir::place::testing {

using annotation::testing::Box;
using annotation::testing::LookAt;
using annotation::testing::RenderFrame;
using annotation::testing::TestRig;

// Ids: 1 floor, 2 ceiling, 3 wall +x, 4 wall -x, 5 wall +y, 6 wall -y.
inline std::vector<Box> BoxRoom() {
  return {Box{{-3, -3, -0.1}, {3, 3, 0}, 1, {90, 90, 90}},
          Box{{-3, -3, 3}, {3, 3, 3.1}, 2, {220, 220, 220}},
          Box{{3, -3, 0}, {3.1, 3, 3}, 3, {40, 120, 200}},
          Box{{-3.1, -3, 0}, {-3, 3, 3}, 4, {200, 120, 40}},
          Box{{-3, 3, 0}, {3, 3.1, 3}, 5, {40, 200, 120}},
          Box{{-3, -3.1, 0}, {3, -3, 3}, 6, {120, 40, 200}}};
}

// Camera at the room's middle, 1.5 m up, looking at `target`.
inline Rigid3d Looking(const Eigen::Vector3d& target) {
  return LookAt({0, 0, 1.5}, target);
}

inline InstanceTable RoomInstances() {
  InstanceTable t;
  const char* names[] = {"floor", "ceiling", "wall", "wall", "wall", "wall"};
  for (int id = 1; id <= 6; ++id) {
    t.instances[id] = InstanceInfo{id, names[id - 1], false, {0, 0, 0}, ""};
  }
  return t;
}

// FrameViews over `frames` with their ground-truth poses.
inline FrameViews ViewsOf(const Rig& rig, const std::vector<RigFrame>& frames) {
  std::vector<std::shared_ptr<const RigFrame>> held;
  for (const RigFrame& f : frames)
    held.push_back(std::make_shared<RigFrame>(f));
  FrameViews views;
  views.rig = rig;
  views.sequence = InMemoryFrameSequence::Create(rig, held).value();
  for (const Camera& c : views.rig.cameras)
    views.camera_names.push_back(c.name);
  views.num_frames = static_cast<int64_t>(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    for (size_t c = 0; c < views.rig.cameras.size(); ++c) {
      View v;
      v.key = ImageKey{frames[i].tick, static_cast<int>(c)};
      v.camera = &views.rig.cameras[c];
      v.world_from_camera = *frames[i].world_from_camera[c];
      v.index = static_cast<int64_t>(i);
      views.views.push_back(v);
    }
  }
  return views;
}

}  // namespace rir::place::testing
