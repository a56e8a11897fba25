// sim/WriteGroundTruth — writes the ground truth of a run as the index files
// of a rig sequence WITHOUT images (a "truth folder"), so an SfM run on frames
// rendered on the fly can be scored afterwards by
// `rir_eval_sfm TRUTH_DIR RESULT_DIR`, which opens it like any rig sequence
// and never reads an image.
//
// Inputs:  RIG (side, rir.Rig): the nominal rig -> DIR/rig.yaml;
//          TRUE_RIG (side, rir.Rig, optional) -> DIR/rig_groundtruth.yaml;
//          TRUTH (side, rir.Trajectory): world_from_base per frame ->
//          DIR/groundtruth.txt, and DIR/frames.txt with ticks 0, 1, 2, ...
//          in the trajectory's order (the ticks sim/RenderPlace emits).
// Outputs: none (the files).
// Params:  dir (path, required) the truth folder (created).
//
// The files are byte-identical to the ones `rir sim` writes for the same
// place, seed, stride and frames (render_place_test.cc checks it). Every
// file is written atomically. The node refuses a folder that holds camera
// images (a real rig sequence), whose index files it would falsify, and a
// TRUE_RIG whose camera count differs from RIG's.
//
// Example (graphs/train_sfm_sim.yaml):
//   - name: write_truth
//     type: sim/WriteGroundTruth
//     inputs: {RIG: rig, TRUE_RIG: true_rig, TRUTH: truth}
//     params: {dir: "${output}/truth"}

#include <filesystem>

#include "engine/runtime/node.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/rig_sequence_writer.h"
#include "plugins/sim/render_place.h"

namespace rir::sim {
namespace {

namespace fs = std::filesystem;

class WriteGroundTruth : public Node {
 public:
  static constexpr SideIn<Rig> kRig{"RIG", "nominal rig"};
  static constexpr SideIn<Rig> kTrueRig{"TRUE_RIG", "true rig", kOptionalPort};
  static constexpr SideIn<Trajectory> kTruth{"TRUTH",
                                             "ground-truth world_from_base"};

  static NodeContract Contract() {
    NodeContract c("sim/WriteGroundTruth",
                   "Writes rig.yaml, rig_groundtruth.yaml, groundtruth.txt and "
                   "frames.txt (a rig sequence without images).");
    c.Input(kRig).Input(kTrueRig).Input(kTruth);
    c.params.Path("dir", "", "truth folder").Required().OutputFolder();
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const std::string dir = ctx.params().GetString("dir");
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    RIR_ASSIGN_OR_RETURN(const Trajectory* truth, ctx.Input(kTruth));
    if (truth->entries.empty()) {
      return InvalidArgumentError(
          "input TRUTH is empty: no frame to write for " + dir);
    }
    RIR_ASSIGN_OR_RETURN(const Rig* true_rig, ctx.Input(kTrueRig));
    if (true_rig != nullptr) {
      if (true_rig->cameras.size() != rig->cameras.size()) {
        return InvalidArgumentError(
            "TRUE_RIG has " + std::to_string(true_rig->cameras.size()) +
            " cameras, RIG " + std::to_string(rig->cameras.size()));
      }
    }
    std::error_code ec;
    for (const Camera& cam : rig->cameras) {
      if (fs::is_directory(fs::path(dir) / cam.name / "color", ec)) {
        return FailedPreconditionError(
            dir + " holds a rig sequence with images (" + cam.name +
            "/color); writing its index files would falsify it: choose "
            "another param dir");
      }
    }
    fs::create_directories(dir, ec);
    if (ec) {
      return InternalError("cannot create " + dir + ": " + ec.message());
    }
    RIR_RETURN_IF_ERROR(WriteRigYaml(*rig, dir + "/rig.yaml"));
    if (true_rig != nullptr) {
      RIR_RETURN_IF_ERROR(
          WriteRigYaml(*true_rig, dir + "/rig_groundtruth.yaml"));
    } else {
      fs::remove(fs::path(dir) / "rig_groundtruth.yaml", ec);
    }
    // Fails on non-increasing stamps, before frames.txt is written.
    RIR_RETURN_IF_ERROR(WriteGroundTruthTxt(*truth, dir + "/groundtruth.txt"));
    std::vector<double> stamps_s;
    for (const Trajectory::Entry& e : truth->entries) {
      stamps_s.push_back(e.timestamp_s);
    }
    RIR_RETURN_IF_ERROR(WriteFramesTxt(stamps_s, dir + "/frames.txt"));
    ctx.AddCounter("frames_written",
                   static_cast<double>(truth->entries.size()));
    return Status::Ok();
  }
};

}  // namespace

Status RegisterWriteGroundTruth(NodeRegistry& registry) {
  return registry.Register<WriteGroundTruth>();
}

}  // namespace rir::sim
