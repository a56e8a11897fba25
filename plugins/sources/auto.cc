// sources/Auto — Reads any supported dataset folder, its format detected by
// its marker files (DetectDatasetFormat in engine/vision/io/dataset.h).
//
// Inputs:  none.
// Outputs: FRAMES (stream, rir.RigFrame), RIG (side, rir.Rig),
//          TRUE_RIG (side, rir.Rig: the rig that took the images),
//          INSTANCES (side, rir.InstanceTable, when present),
//          GROUNDTRUTH (side, rir.Trajectory, when present).
// Params:  path (required), first, last, stride, cameras — see
//          dataset_source.h and README.md.
// For graphs meant to run on whatever dataset `--set input=` names (e.g.
// graphs/eval_propagation.yaml). A folder that matches no format fails in
// Open with the list of marker files that were looked for.
//
// Example:
//   - name: frames
//     type: sources/Auto
//     outputs: {FRAMES: rig_frames, RIG: rig, INSTANCES: gt_instances}
//     params: {path: "${input}"}

#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

class Auto : public DatasetSource {
 public:
  static NodeContract Contract() {
    return MakeContract(
        "sources/Auto",
        "Reads any supported dataset folder, format detected from its files.");
  }
  Auto() : DatasetSource("auto") {}
};

}  // namespace

Status RegisterAuto(NodeRegistry& registry) {
  return registry.Register<Auto>();
}

}  // namespace rir::sources
