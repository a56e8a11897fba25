// sources/Apc — Reads a Princeton APC 2016 scene (bit-rotated depth, GT
// labels).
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
//     type: sources/Apc
//     outputs: {FRAMES: rig_frames, RIG: rig}
//     params: {path: data/apc/scene-0000, stride: 2}

#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

class Apc : public DatasetSource {
 public:
  static NodeContract Contract() {
    return MakeContract(
        "sources/Apc",
        "Reads a Princeton APC 2016 scene (bit-rotated depth, GT labels).");
  }
  Apc() : DatasetSource("apc") {}
};

}  // namespace

Status RegisterApc(NodeRegistry& registry) { return registry.Register<Apc>(); }

}  // namespace rir::sources
