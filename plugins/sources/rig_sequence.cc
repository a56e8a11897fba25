// sources/RigSequence — Reads a rig sequence (design §5): all cameras, GT
// poses, labels.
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
//     type: sources/RigSequence
//     outputs: {FRAMES: rig_frames, RIG: rig}
//     params: {path: data/kitchen/train, stride: 2}

#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

class RigSequenceSource : public DatasetSource {
 public:
  static NodeContract Contract() {
    return MakeContract(
        "sources/RigSequence",
        "Reads a rig sequence (design §5): all cameras, GT poses, labels.");
  }
  RigSequenceSource() : DatasetSource("rig_sequence") {}
};

}  // namespace

Status RegisterRigSequence(NodeRegistry& registry) {
  return registry.Register<RigSequenceSource>();
}

}  // namespace rir::sources
