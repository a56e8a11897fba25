// sources/WriteTrajectory — writes a trajectory as TUM text
// ("timestamp tx ty tz qx qy qz qw", one pose per line), atomically.
//
// Inputs:  TRAJECTORY (side, rir.Trajectory), e.g. world_from_base.
// Outputs: none (the file).
// Params:  path (path, required) output file, e.g. out/trajectory.txt;
//          comment (string) a header comment line; empty: none.
//
// Example:
//   - name: save_trajectory
//     type: sources/WriteTrajectory
//     inputs: {TRAJECTORY: world_from_base}
//     params: {path: out/trajectory.txt}

#include "engine/vision/io/trajectory_io.h"
#include "plugins/sources/dataset_source.h"

namespace rir::sources {
namespace {

class WriteTrajectory : public Node {
 public:
  static constexpr SideIn<Trajectory> kTrajectory{"TRAJECTORY",
                                                  "poses to write"};

  static NodeContract Contract() {
    NodeContract c("sources/WriteTrajectory",
                   "Writes a trajectory as a TUM text file.");
    c.Input(kTrajectory);
    c.params.Path("path", "", "output file (TUM format)")
        .Required()
        .OutputFile();
    c.params.String("comment", "", "header comment line");
    return c;
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Trajectory* t, ctx.Input(kTrajectory));
    ctx.AddCounter("poses_written", static_cast<double>(t->entries.size()));
    return WriteTumTrajectory(*t, ctx.params().GetString("path"),
                              ctx.params().GetString("comment"));
  }
};

}  // namespace

Status RegisterWriteTrajectory(NodeRegistry& registry) {
  return registry.Register<WriteTrajectory>();
}

}  // namespace rir::sources
