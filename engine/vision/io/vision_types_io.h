#pragma once
// Registers every payload type of types.h with a TypeRegistry: its human
// name and save/load functions, so generic writers and caches can persist
// any vision payload.
//
// On-disk forms (path is what TypeRegistry::Save/Load get):
//   rir.Rigid3d       YAML file {translation_m, quaternion_xyzw}
//   rir.Pose2d        YAML file {x_m, y_m, yaw_rad}
//   rir.Camera        YAML file, one camera entry of rig.yaml
//   rir.Rig           rig.yaml (design §5)
//   rir.RgbdImage     folder: color.png, depth.png (mm), rgbd.yaml
//   rir.LabelMap      16-bit PNG file
//   rir.RigFrame      folder: frame.yaml (tick, timestamp, poses),
//                     color_<i>.png, depth_<i>.png, labels_<i>.png
//   rir.Trajectory    TUM text file
//   rir.InstanceTable instances.yaml
// Depth is stored in millimetres, so save/load of depth rounds to 1 mm.
//
// Idempotent: calling it again (every plugin that uses vision types does)
// re-registers identical entries, which the registry accepts.

#include "engine/runtime/status.h"
#include "engine/runtime/type_registry.h"

namespace rir {

Status RegisterVisionTypes(TypeRegistry& registry);

}  // namespace rir
