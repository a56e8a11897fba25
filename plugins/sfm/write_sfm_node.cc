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
#include "engine/vision/ply_writer.h"
#include "engine/vision/rig_io.h"
#include "engine/vision/trajectory_io.h"
#include "plugins/sfm/nodes.h"

namespace rir::sfm {
namespace {

class WriteSfmNode : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("sfm/WriteSfm",
                   "Writes trajectory.txt, rig.yaml, cloud.ply, report.json.");
    c.Input(SidePort<Trajectory>("TRAJECTORY", "world_from_base"));
    c.Input(SidePort<Rig>("RIG", "calibrated rig"));
    c.Input(SidePort<std::string>("REPORT", "diagnostics JSON").Optional());
    c.Input(SidePort<ColoredCloud>("CLOUD", "sparse map").Optional());
    c.Output(SidePort<ArtifactList>("ARTIFACTS", "the folder's record")
                 .Artifacts({"sfm"}));
    c.params.Path("dir", "", "output folder").Required().OutputFolder();
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const std::string dir = ctx.params().GetString("dir");
    RIR_ASSIGN_OR_RETURN(const Trajectory* t,
                         ctx.Input<Trajectory>("TRAJECTORY"));
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input<Rig>("RIG"));
    RIR_RETURN_IF_ERROR(WriteTumTrajectory(*t, dir + "/trajectory.txt",
                                           "world_from_base (rir sfm)"));
    RIR_RETURN_IF_ERROR(WriteRigYaml(*rig, dir + "/rig.yaml"));
    if (!ctx.InputPacket("CLOUD").IsEmpty()) {
      RIR_ASSIGN_OR_RETURN(const ColoredCloud* cloud,
                           ctx.Input<ColoredCloud>("CLOUD"));
      RIR_RETURN_IF_ERROR(WritePly(dir + "/cloud.ply", *cloud));
    }
    if (!ctx.InputPacket("REPORT").IsEmpty()) {
      RIR_ASSIGN_OR_RETURN(const std::string* report,
                           ctx.Input<std::string>("REPORT"));
      RIR_RETURN_IF_ERROR(WriteFileAtomically(dir + "/report.json", *report));
    }
    ArtifactList files;
    files.items.push_back({"sfm", dir, true,
                           "SfM outputs: trajectory.txt, rig.yaml, cloud.ply "
                           "(sparse map), report.json (diagnostics)",
                           "sfm/WriteSfm", -1});
    return ctx.Emit("ARTIFACTS", std::move(files));
  }
};

}  // namespace

Status RegisterWriteSfmNode(NodeRegistry& registry) {
  return registry.Register<WriteSfmNode>();
}

}  // namespace rir::sfm
