// sources/FrameFolder — Reads a 7-Scenes / 3DMatch / SUN3D frame folder
// (frame-NNNNNN.*).
//
// Inputs:  none.
// Outputs: FRAMES (stream, rir.RigFrame), RIG (side, rir.Rig),
//          TRUE_RIG (side, rir.Rig: the rig that took the images),
//          INSTANCES (side, rir.InstanceTable, when present),
//          GROUNDTRUTH (side, rir.Trajectory, when present).
// Params:  path (required), first, last, stride, cameras — see
//          dataset_source.h and README.md.
//
// Example:
//   - name: frames
//     type: sources/FrameFolder
//     outputs: {FRAMES: rig_frames, RIG: rig}
//     params: {path: data/7scenes/redkitchen/seq-01, stride: 2}

#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

class FrameFolder : public DatasetSource {
 public:
  static NodeContract Contract() {
    return MakeContract(
        "sources/FrameFolder",
        "Reads a 7-Scenes / 3DMatch / SUN3D frame folder (frame-NNNNNN.*).");
  }
  FrameFolder() : DatasetSource("frame_folder") {}
};

}  // namespace

Status RegisterFrameFolder(NodeRegistry& registry) {
  return registry.Register<FrameFolder>();
}

}  // namespace rir::sources
