// sources/TumRgbd — Reads a TUM RGB-D sequence (rgb/depth association, depth /
// 5000, GT interpolated).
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
//     type: sources/TumRgbd
//     outputs: {FRAMES: rig_frames, RIG: rig}
//     params: {path: data/rgbd_dataset_freiburg1_desk, stride: 2}

#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

class TumRgbd : public DatasetSource {
 public:
  static NodeContract Contract() {
    return MakeContract("sources/TumRgbd",
                        "Reads a TUM RGB-D sequence (rgb/depth association, "
                        "depth / 5000, GT interpolated).");
  }
  TumRgbd() : DatasetSource("tum") {}
};

}  // namespace

Status RegisterTumRgbd(NodeRegistry& registry) {
  return registry.Register<TumRgbd>();
}

}  // namespace rir::sources
