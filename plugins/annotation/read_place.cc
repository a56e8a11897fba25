// annotation/ReadPlace — a finished place directory read back through its
// place.yaml (engine/vision/place/place_manifest.h), on the ports the
// training nodes emit it: graphs/build_place_model.yaml builds the place
// model (keyframes, background, object library, dense cloud) of an existing
// place without running SfM, annotation and propagation again.
//
// Outputs: TRAJECTORY (side, rir.Trajectory) the `trajectory` entry
//          CALIBRATED_RIG (side, rir.Rig) the `rig` entry
//          LABELS (side, rir.Artifacts) records of the `labels` and
//                 `instances` entries, as annotation/PropagateLabels emits
//                 them
//          FILES (side, rir.Artifacts) records of every other entry except
//                 the place-model ones the graph writes again (keyframes,
//                 cloud, background, background_labels, objects): what
//                 annotation/PlaceManifest lists beside the new model
// With SEQUENCE connected the rig and trajectory are checked against the
// frames as annotation/ReadSfm checks them; a SEQUENCE of another selection
// than place.yaml's `frames:` (stride, range) is an error, since the label
// maps are named by the training run's ticks; a `sequence:` of place.yaml
// naming another folder is reported (node status, stderr). With `rebuild`
// the node removes place.yaml once everything is read: the graph is about to
// change files it lists, so the place is unfinished until PlaceManifest
// writes the new manifest (place_manifest.h).

#include <filesystem>
#include <iostream>
#include <set>

#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_sequence.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "engine/vision/place/place_manifest.h"
#include "plugins/annotation/annotation_nodes.h"
#include "plugins/annotation/read_checks.h"

namespace rir::annotation {
namespace {

namespace fs = std::filesystem;

// The entries the place-model builders write (their artifact kinds).
const std::set<std::string>& ModelKinds() {
  static const std::set<std::string> kinds = {
      "keyframes", "cloud", "background", "background_labels", "objects"};
  return kinds;
}

Artifact ToArtifact(const PlaceEntry& e, const std::string& dir) {
  return {e.name, dir + "/" + e.path, e.is_dir, e.what, e.made_by, e.count};
}

class ReadPlace : public Node {
 public:
  static constexpr SideIn<FrameSequence> kSequence{
      "SEQUENCE", "the training frames of the place (checked)", kOptionalPort};
  static constexpr SideOut<Trajectory> kTrajectory{
      "TRAJECTORY", "training world_from_base (the place's trajectory.txt)"};
  static constexpr SideOut<Rig> kCalibratedRig{"CALIBRATED_RIG",
                                               "the place's calibrated rig"};
  static constexpr SideOut<ArtifactList> kLabels{
      "LABELS", "records of the label maps and the instance table"};
  static constexpr SideOut<ArtifactList> kFiles{
      "FILES", "records of the other entries, place model excluded"};

  static NodeContract Contract() {
    NodeContract c("annotation/ReadPlace",
                   "Reads a place directory (place.yaml) back: trajectory, "
                   "rig, label records, the other entries.");
    c.Input(kSequence).Output(kTrajectory).Output(kCalibratedRig);
    c.Output(kLabels.Spec().Artifacts({"labels", "instances"}));
    c.Output(kFiles);
    c.params.Path("dir", "", "the place directory").Required();
    c.params.Bool("rebuild", false,
                  "remove place.yaml once read: the graph rewrites the "
                  "place's model and annotation/PlaceManifest writes the new "
                  "manifest last");
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const std::string dir = ctx.params().GetString("dir");
    RIR_ASSIGN_OR_RETURN(const PlaceManifestFile place, ReadPlaceManifest(dir));
    const std::string hint = "graphs/train.yaml writes it";
    RIR_ASSIGN_OR_RETURN(const std::string rig_path,
                         place.Require("rig", hint));
    RIR_ASSIGN_OR_RETURN(const std::string trajectory_path,
                         place.Require("trajectory", hint));
    RIR_RETURN_IF_ERROR(place.Require("labels", hint).status());
    RIR_RETURN_IF_ERROR(place.Require("instances", hint).status());
    RIR_ASSIGN_OR_RETURN(Trajectory trajectory,
                         ReadTumTrajectory(trajectory_path));
    if (trajectory.entries.empty()) {
      return InvalidArgumentError(trajectory_path + ": no poses");
    }
    RIR_ASSIGN_OR_RETURN(Rig rig, ReadRigYaml(rig_path));
    if (ctx.IsConnected(kSequence)) {
      RIR_ASSIGN_OR_RETURN(const FrameSequence* frames,
                           ctx.Input<FrameSequence>(kSequence.name()));
      RIR_RETURN_IF_ERROR(
          CheckRigAgainst(rig, frames->rig(), rig_path, frames->Describe()));
      RIR_RETURN_IF_ERROR(
          CheckPosesAgainst(trajectory, *frames, trajectory_path, ctx));
      if (place.frames.recorded() && frames->size() > 0 &&
          (frames->size() != place.frames.count ||
           frames->source_index(0) != place.frames.first ||
           frames->source_index(frames->size() - 1) != place.frames.last)) {
        // The label maps are named by the training run's ticks: another
        // selection pairs them with other frames.
        return InvalidArgumentError(
            dir + "/place.yaml: the place's label maps are of " +
            std::to_string(place.frames.count) + " frames (dataset frames " +
            std::to_string(place.frames.first) + ".." +
            std::to_string(place.frames.last) + "); SEQUENCE is " +
            frames->Describe() + ", dataset frames " +
            std::to_string(frames->source_index(0)) + ".." +
            std::to_string(frames->source_index(frames->size() - 1)) +
            ": read the sequence with the stride and range of training");
      }
      std::error_code ec;
      if (!place.sequence.empty() && !frames->path().empty() &&
          !fs::equivalent(place.sequence, frames->path(), ec)) {
        const std::string note = dir + "/place.yaml: trained on " +
                                 place.sequence + ", SEQUENCE is " +
                                 frames->Describe();
        ctx.SetStatus(note);
        std::cerr << "read_place: " << note << "\n";
      }
    }
    ArtifactList labels, files;
    for (const PlaceEntry& e : place.entries) {
      if (e.name == "labels" || e.name == "instances") {
        labels.items.push_back(ToArtifact(e, dir));
      } else if (ModelKinds().count(e.name) == 0) {
        files.items.push_back(ToArtifact(e, dir));
      }
    }
    ctx.AddCounter("entries", static_cast<double>(place.entries.size()));
    if (ctx.params().GetBool("rebuild")) {
      RIR_RETURN_IF_ERROR(RemovePlaceManifest(dir));
    }
    RIR_RETURN_IF_ERROR(ctx.Emit(kTrajectory, std::move(trajectory)));
    RIR_RETURN_IF_ERROR(ctx.Emit(kCalibratedRig, std::move(rig)));
    RIR_RETURN_IF_ERROR(ctx.Emit(kLabels, std::move(labels)));
    return ctx.Emit(kFiles, std::move(files));
  }
};

}  // namespace

Status RegisterReadPlace(NodeRegistry& registry) {
  return registry.Register<ReadPlace>();
}

}  // namespace rir::annotation
