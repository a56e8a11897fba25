#pragma once
// Rig and Camera YAML (design §5, rig.yaml):
//
//   depth_png_scale: 1000          # PNG units per metre
//   cameras:
//     - name: cam0                 # also the folder name
//       width: 640
//       height: 480
//       fx: 570.3
//       fy: 570.3
//       cx: 319.5
//       cy: 239.5
//       depth_min_m: 0.5
//       depth_max_m: 4.5
//       base_from_camera:          # x_base = R * x_camera + t
//         translation_m: [0.0, 0.0, 1.4]
//         quaternion_xyzw: [-0.5, 0.5, -0.5, 0.5]
//
// A single Camera file is the mapping of one camera entry. Readers check
// every field (present, numeric, in range: sizes in 1..100000 px, focal lengths
// > 0, 0 <= depth_min_m < depth_max_m, unit quaternion, unique camera names
// that are valid folder names) and report "file:line: cameras[1].fx: ...".
// Writers write atomically and round-trip exactly (17 significant digits).

#include <yaml-cpp/yaml.h>

#include <string>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

StatusOr<Rig> ParseRigYaml(const std::string& text, const std::string& source);
StatusOr<Rig> ReadRigYaml(const std::string& path);
std::string FormatRigYaml(const Rig& rig);
Status WriteRigYaml(const Rig& rig, const std::string& path);

StatusOr<Camera> ReadCameraYaml(const std::string& path);
Status WriteCameraYaml(const Camera& camera, const std::string& path);

// Checks a rig in memory with the same rules as the reader.
Status CheckRig(const Rig& rig);

// Node-level helpers shared with other YAML readers (instances.yaml).
// `where` prefixes messages ("rig.yaml:12: cameras[0]").
StatusOr<Camera> CameraFromYaml(const YAML::Node& node,
                                const std::string& where);
void CameraToYaml(const Camera& camera, YAML::Emitter& out);
StatusOr<Rigid3d> Rigid3dFromYaml(const YAML::Node& node,
                                  const std::string& where);
void Rigid3dToYaml(const Rigid3d& pose, YAML::Emitter& out);

// "source:LINE: " for a node (yaml-cpp marks are 0-based).
std::string YamlWhere(const std::string& source, const YAML::Node& node);

}  // namespace rir
