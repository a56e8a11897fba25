// sfm/WriteSfm — writes the SfM outputs into one folder, each atomically:
// DIR/trajectory.txt (TUM, world_from_base), DIR/rig.yaml (calibrated),
// DIR/cloud.ply (sparse map), DIR/report.json.
//
// Inputs:  TRAJECTORY (side, rir.Trajectory), RIG (side, rir.Rig),
//          REPORT (side, std.string, optional), CLOUD (side,
//          rir.ColoredCloud, optional).
// Outputs: ARTIFACTS (side, rir.Artifacts) the record of DIR (kind sfm),
//          once every file is written, for a place manifest.
// Params:  dir (path, required).
//
// Example:
//   - name: write
//     type: sfm/WriteSfm
//     inputs: {TRAJECTORY: world_from_base, RIG: calibrated_rig,
//              REPORT: sfm_report, CLOUD: sparse_map}
//     outputs: {ARTIFACTS: sfm_files}
//     params: {dir: "${output}"}

#include "engine/runtime/node.h"
#include "engine/runtime/report.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/ply_writer.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "plugins/sfm/nodes.h"

namespace rir::sfm {
namespace {

class WriteSfmNode : public Node {
 public:
  static constexpr SideIn<Trajectory> kTrajectory{"TRAJECTORY",
                                                  "world_from_base"};
  static constexpr SideIn<Rig> kRig{"RIG", "calibrated rig"};
  static constexpr SideIn<std::string> kReport{"REPORT", "diagnostics JSON",
                                               kOptionalPort};
  static constexpr SideIn<ColoredCloud> kCloud{"CLOUD", "sparse map",
                                               kOptionalPort};
  static constexpr SideOut<ArtifactList> kArtifacts{"ARTIFACTS",
                                                    "the folder's record"};

  static NodeContract Contract() {
    NodeContract c("sfm/WriteSfm",
                   "Writes trajectory.txt, rig.yaml, cloud.ply, report.json.");
    c.Input(kTrajectory).Input(kRig).Input(kReport).Input(kCloud);
    c.Output(kArtifacts.Spec().Artifacts({"sfm"}));
    c.params.Path("dir", "", "output folder").Required().OutputFolder();
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const std::string dir = ctx.params().GetString("dir");
    RIR_ASSIGN_OR_RETURN(const Trajectory* t, ctx.Input(kTrajectory));
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    RIR_ASSIGN_OR_RETURN(const ColoredCloud* cloud, ctx.Input(kCloud));
    RIR_ASSIGN_OR_RETURN(const std::string* report, ctx.Input(kReport));
    RIR_RETURN_IF_ERROR(WriteTumTrajectory(*t, dir + "/trajectory.txt",
                                           "world_from_base (rir sfm)"));
    RIR_RETURN_IF_ERROR(WriteRigYaml(*rig, dir + "/rig.yaml"));
    if (cloud != nullptr) {
      RIR_RETURN_IF_ERROR(WritePly(dir + "/cloud.ply", *cloud));
    }
    if (report != nullptr) {
      RIR_RETURN_IF_ERROR(WriteFileAtomically(dir + "/report.json", *report));
    }
    ArtifactList files;
    files.items.push_back({"sfm", dir, true,
                           "SfM outputs: trajectory.txt, rig.yaml, cloud.ply "
                           "(sparse map), report.json (diagnostics)",
                           "sfm/WriteSfm", -1});
    return ctx.Emit(kArtifacts, std::move(files));
  }
};

}  // namespace

Status RegisterWriteSfmNode(NodeRegistry& registry) {
  return registry.Register<WriteSfmNode>();
}

}  // namespace rir::sfm
