// sources/Icl — Reads an ICL-NUIM / Open3D folder (image/, depth/, .log poses).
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
//     type: sources/Icl
//     outputs: {FRAMES: rig_frames, RIG: rig}
//     params: {path: data/livingroom1, stride: 2}

#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

class Icl : public DatasetSource {
 public:
  static NodeContract Contract() {
    return MakeContract(
        "sources/Icl",
        "Reads an ICL-NUIM / Open3D folder (image/, depth/, .log poses).");
  }
  Icl() : DatasetSource("icl") {}
};

}  // namespace

Status RegisterIcl(NodeRegistry& registry) { return registry.Register<Icl>(); }

}  // namespace rir::sources
