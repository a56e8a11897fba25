// annotation/ReadSfm — the result of a finished SfM run, read back from the
// folder sfm/WriteSfm wrote, on the ports sfm/PanoramicSfm emits it: the
// annotation chain then runs on those poses without running SfM again
// (graphs/train_from_sfm.yaml).
//
// Inputs:  SEQUENCE (side, rir.FrameSequence, optional) the frames the
//          poses are for (a source's SEQUENCE); when connected, the folder
//          is checked against them (see below), and the outputs descend
//          from that source, as `rir validate` wants of a TRAJECTORY
//          combined with that SEQUENCE downstream.
// Outputs: TRAJECTORY (side, rir.Trajectory) world_from_base, DIR/
//          trajectory.txt (TUM lines "t tx ty tz qx qy qz qw", design §5;
//          the placed frames only, as SfM emits it)
//          CALIBRATED_RIG (side, rir.Rig) DIR/rig.yaml (design §5)
// Params:  dir (path, required) the SfM folder (sfm/WriteSfm's `dir`)
// Errors name the file and line (the TUM and rig readers do), and, with
// SEQUENCE: the rig must have the sequence's cameras (names and image
// sizes, in order), and at least one pose must be at a frame's timestamp,
// else the folder belongs to another sequence. Frames of SEQUENCE that get
// no pose the way the annotation nodes look it up (interpolated, at most
// kMaxTrajectoryGapS from a pose, annotation_types.h) are the frames SfM did
// not place: the annotation nodes skip them; here they are counted and named
// (node status and stderr: "trajectory.txt: no pose for 2 of 8 frames of
// SEQ (stride 1, 8 frames) (unplaced, skipped downstream): ticks 6 (t =
// 0.2 s), 7 (...)").
// Counters: poses, and with SEQUENCE frames_with_pose (a pose at the
// frame's own timestamp), frames_interpolated and frames_unplaced.
//
// Example:
//   - name: sfm
//     type: annotation/ReadSfm
//     inputs: {SEQUENCE: sequence}
//     outputs: {TRAJECTORY: world_from_base, CALIBRATED_RIG: rig}
//     params: {dir: "${sfm}"}

#include <cmath>
#include <iostream>

#include "engine/vision/io/dataset.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "plugins/annotation/annotation_nodes.h"
#include "plugins/annotation/read_checks.h"

namespace rir::annotation {
// A trajectory written by WriteTumTrajectory keeps 6 decimals of the
// frames' timestamps: "the same timestamp" within 10 µs (a frame is 33 ms).
namespace {
constexpr double kSameStampS = 1e-5;
}  // namespace

Status CheckRigAgainst(const Rig& rig, const Rig& sequence_rig,
                       const std::string& rig_path,
                       const std::string& sequence) {
  if (rig.cameras.size() != sequence_rig.cameras.size()) {
    return InvalidArgumentError(
        rig_path + ": " + std::to_string(rig.cameras.size()) +
        " cameras, but the rig of " + sequence + " has " +
        std::to_string(sequence_rig.cameras.size()));
  }
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    const Camera& a = rig.cameras[c];
    const Camera& b = sequence_rig.cameras[c];
    const std::string where =
        rig_path + ": cameras[" + std::to_string(c) + "] (" + a.name + "): ";
    if (a.name != b.name) {
      return InvalidArgumentError(where + "the rig of " + sequence +
                                  " has camera '" + b.name + "' there");
    }
    if (a.width != b.width || a.height != b.height) {
      return InvalidArgumentError(where + std::to_string(a.width) + "x" +
                                  std::to_string(a.height) + " images, but " +
                                  sequence + " has " + std::to_string(b.width) +
                                  "x" + std::to_string(b.height));
    }
  }
  return Status::Ok();
}

// Which frames of `frames` get a pose as CollectViews looks it up.
Status CheckPosesAgainst(const Trajectory& trajectory,
                         const FrameSequence& frames,
                         const std::string& trajectory_path, NodeContext& ctx) {
  const std::string sequence = frames.Describe();
  int64_t exact = 0, unplaced = 0;
  std::string named;  // the first unplaced ticks
  size_t next = 0;    // both sequences are in increasing time
  for (int64_t i = 0; i < frames.size(); ++i) {
    const double t = frames.timestamp_s(i);
    if (!PlacedPose(trajectory, t)) {
      if (++unplaced <= 5) {
        named += std::string(unplaced > 1 ? ", " : "") +
                 std::to_string(frames.tick(i)) + " (t = " + std::to_string(t) +
                 " s, dataset frame " + std::to_string(frames.source_index(i)) +
                 ")";
      }
      continue;
    }
    while (next < trajectory.entries.size() &&
           trajectory.entries[next].timestamp_s < t - kSameStampS) {
      ++next;
    }
    exact += next < trajectory.entries.size() &&
             std::abs(trajectory.entries[next].timestamp_s - t) <= kSameStampS;
  }
  if (exact == 0) {
    return InvalidArgumentError(trajectory_path + ": none of its " +
                                std::to_string(trajectory.entries.size()) +
                                " timestamps is the timestamp of a frame of " +
                                sequence + ": the SfM ran on another sequence");
  }
  ctx.AddCounter("frames_with_pose", static_cast<double>(exact));
  ctx.AddCounter("frames_interpolated",
                 static_cast<double>(frames.size() - exact - unplaced));
  ctx.AddCounter("frames_unplaced", static_cast<double>(unplaced));
  if (unplaced > 0) {
    const std::string text =
        trajectory_path + ": no pose for " + std::to_string(unplaced) + " of " +
        std::to_string(frames.size()) + " frames of " + sequence +
        " (unplaced, skipped downstream): ticks " + named +
        (unplaced > 5 ? ", ..." : "");
    ctx.SetStatus(text);
    std::cerr << ctx.node_name() << ": " << text << "\n";
  }
  return Status::Ok();
}

namespace {

class ReadSfm : public Node {
 public:
  static constexpr SideIn<FrameSequence> kSequence{
      "SEQUENCE", "the frames the poses are for (checked)", kOptionalPort};
  static constexpr SideOut<Trajectory> kTrajectory{"TRAJECTORY",
                                                   "world_from_base per tick"};
  static constexpr SideOut<Rig> kCalibratedRig{"CALIBRATED_RIG",
                                               "the SfM's calibrated rig"};

  static NodeContract Contract() {
    NodeContract c("annotation/ReadSfm",
                   "Reads a finished SfM run (trajectory.txt, rig.yaml) as "
                   "sfm/PanoramicSfm's outputs.");
    c.Input(kSequence).Output(kTrajectory).Output(kCalibratedRig);
    c.params.Path("dir", "", "sfm/WriteSfm's folder").Required();
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const Params& p = ctx.params();
    const std::string dir = p.GetString("dir");
    const std::string trajectory_path = dir + "/trajectory.txt";
    const std::string rig_path = dir + "/rig.yaml";
    StatusOr<Trajectory> trajectory = ReadTumTrajectory(trajectory_path);
    if (!trajectory.ok()) return trajectory.status().WithContext("param dir");
    if (trajectory->entries.empty()) {
      return InvalidArgumentError(trajectory_path + ": no poses");
    }
    StatusOr<Rig> rig = ReadRigYaml(rig_path);
    if (!rig.ok()) return rig.status().WithContext("param dir");
    if (ctx.IsConnected(kSequence)) {
      // Connected: a value is required (the typed Input would give nullptr).
      RIR_ASSIGN_OR_RETURN(const FrameSequence* frames,
                           ctx.Input<FrameSequence>(kSequence.name()));
      RIR_RETURN_IF_ERROR(
          CheckRigAgainst(*rig, frames->rig(), rig_path, frames->Describe()));
      RIR_RETURN_IF_ERROR(
          CheckPosesAgainst(*trajectory, *frames, trajectory_path, ctx));
    }
    ctx.AddCounter("poses", static_cast<double>(trajectory->entries.size()));
    RIR_RETURN_IF_ERROR(ctx.Emit(kTrajectory, std::move(trajectory).value()));
    return ctx.Emit(kCalibratedRig, std::move(rig).value());
  }
};

}  // namespace

Status RegisterReadSfm(NodeRegistry& registry) {
  return registry.Register<ReadSfm>();
}

}  // namespace rir::annotation
