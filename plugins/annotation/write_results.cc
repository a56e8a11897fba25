// annotation/WriteResults — writes what the annotation stage produced into
// the place directory of design §6 and emits the records of the files, for
// annotation/PlaceManifest.
//
// Inputs:  RIG (side, optional) rir.Rig -> DIR/calibrated_rig.yaml (not
//                 rig.yaml: that marks a rig sequence, and a place
//                 directory is not one)
//          TRAJECTORY (side, optional) rir.Trajectory -> DIR/trajectory.txt
//                 (TUM lines, world_from_base)
//          LABELS (side, optional) rir.LabelMapSet ->
//                 DIR/labels/<camera>/NNNNNN.png + DIR/instances.yaml
//          ASSOCIATION (side, optional) rir.InstanceAssociation ->
//                 DIR/local_to_global.yaml
//          ANNOTATIONS (side, optional) rir.AnnotationSet ->
//                 DIR/annotations/<camera>/NNNNNN.json (LabelMe) +
//                 DIR/annotations/coco.json
//          SELECTION (side, optional) rir.ImageSelection ->
//                 DIR/selection.yaml (images in pick order with coverage)
// Outputs: ARTIFACTS (side) rir.Artifacts: a record per file or folder
//                 written (kinds rig, trajectory, selection, annotations,
//                 annotations_coco, local_to_global, labels, instances), in
//                 that order, once every file is written
// Params:  path (path, required) the folder
// Every file is written atomically; an old place.yaml is removed before
// anything is written (its list no longer holds; annotation/PlaceManifest
// writes the new one after this node). Rerun into the same folder, it
// removes the files of its own kind it did not write in this run,
// annotations/<camera>/NNNNNN.json and (with LABELS) labels/<camera>/
// NNNNNN.png, so the folder holds what the records list; files of other
// names are left alone (place_manifest.h). A folder that is a rig sequence
// (frames.txt or rig.yaml) is refused. At least one input must be connected.
//
// Example:
//   - name: place
//     type: annotation/WriteResults
//     inputs: {RIG: rig, TRAJECTORY: world_from_base,
//              ASSOCIATION: association, ANNOTATIONS: annotations,
//              SELECTION: selection}
//     outputs: {ARTIFACTS: place_files}
//     params: {path: "${output}"}

#include <yaml-cpp/yaml.h>

#include <set>

#include "engine/runtime/report.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "engine/vision/place/place_manifest.h"
#include "plugins/annotation/annotation_nodes.h"

namespace rir::annotation {
namespace {

Status WriteSelection(const ImageSelection& sel,
                      const std::vector<std::string>& cameras,
                      const std::string& path) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "total_surface_voxels" << YAML::Value
      << sel.total_surface_voxels << YAML::Key << "images" << YAML::Value
      << YAML::BeginSeq;
  for (size_t i = 0; i < sel.images.size(); ++i) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "image" << YAML::Value
        << ImageKeyName(sel.images[i], cameras) << YAML::Key << "tick"
        << YAML::Value << sel.images[i].tick << YAML::Key << "camera"
        << YAML::Value << sel.images[i].camera << YAML::Key << "covered_after"
        << YAML::Value << sel.covered_after[i] << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return WriteFileAtomically(path, std::string(out.c_str()) + "\n");
}

class WriteResults : public Node {
 public:
  // Optional inputs: each connected one is written (its value required).
  static constexpr SideIn<Rig> kRig{"RIG", "calibrated rig", kOptionalPort};
  static constexpr SideIn<Trajectory> kTrajectory{
      "TRAJECTORY", "world_from_base", kOptionalPort};
  static constexpr SideIn<LabelMapSet> kLabels{"LABELS", "label maps",
                                               kOptionalPort};
  static constexpr SideIn<InstanceAssociation> kAssociation{
      "ASSOCIATION", "local -> global", kOptionalPort};
  static constexpr SideIn<AnnotationSet> kAnnotations{
      "ANNOTATIONS", "LabelMe documents", kOptionalPort};
  static constexpr SideIn<ImageSelection> kSelection{
      "SELECTION", "selected images", kOptionalPort};
  static constexpr SideOut<ArtifactList> kArtifacts{
      "ARTIFACTS", "records of the files written"};

  static NodeContract Contract() {
    NodeContract c("annotation/WriteResults",
                   "Writes the place directory of the annotation stage.");
    c.Input(kRig).Input(kTrajectory).Input(kLabels).Input(kAssociation);
    c.Input(kAnnotations).Input(kSelection);
    c.Output(kArtifacts.Spec().Artifacts(
        {"rig", "trajectory", "selection", "annotations", "annotations_coco",
         "local_to_global", "labels", "instances"}));
    c.params.Path("path", "", "output folder").Required().OutputFolder();
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const Params& p = ctx.params();
    const std::string& dir = p.GetString("path");
    if (dir.empty()) return InvalidArgumentError("path must not be empty");
    RIR_RETURN_IF_ERROR(RefuseRigSequence(dir, "path"));
    RIR_RETURN_IF_ERROR(RemovePlaceManifest(dir));
    int64_t stale = 0;  // files of an earlier run removed
    std::vector<Artifact> entries;
    std::vector<std::string> cameras;
    if (ctx.IsConnected(kRig)) {
      RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input<Rig>(kRig.name()));
      RIR_RETURN_IF_ERROR(WriteRigYaml(*rig, dir + "/calibrated_rig.yaml"));
      for (const Camera& cam : rig->cameras) cameras.push_back(cam.name);
      entries.push_back({"rig", dir + "/calibrated_rig.yaml", false,
                         "the rig as calibrated by training (design §5 "
                         "rig.yaml)",
                         "RIG input", static_cast<int64_t>(cameras.size())});
    }
    if (ctx.IsConnected(kTrajectory)) {
      RIR_ASSIGN_OR_RETURN(const Trajectory* t,
                           ctx.Input<Trajectory>(kTrajectory.name()));
      RIR_RETURN_IF_ERROR(
          WriteTumTrajectory(*t, dir + "/trajectory.txt",
                             "world_from_base of the training frames"));
      entries.push_back({"trajectory", dir + "/trajectory.txt", false,
                         "training trajectory: TUM lines \"timestamp tx ty tz "
                         "qx qy qz qw\", world_from_base",
                         "TRAJECTORY input",
                         static_cast<int64_t>(t->entries.size())});
    }
    if (ctx.IsConnected(kSelection)) {
      RIR_ASSIGN_OR_RETURN(const ImageSelection* sel,
                           ctx.Input<ImageSelection>(kSelection.name()));
      RIR_RETURN_IF_ERROR(
          WriteSelection(*sel, cameras, dir + "/selection.yaml"));
      entries.push_back({"selection", dir + "/selection.yaml", false,
                         "selected views in pick order with surface voxels "
                         "covered after each pick",
                         "annotation/SelectViews",
                         static_cast<int64_t>(sel->images.size())});
    }
    if (ctx.IsConnected(kAnnotations)) {
      RIR_ASSIGN_OR_RETURN(const AnnotationSet* set,
                           ctx.Input<AnnotationSet>(kAnnotations.name()));
      std::set<std::string> written;
      for (const auto& [key, doc] : set->images) {
        const std::string path = dir + "/annotations/" +
                                 ImageKeyName(key, set->camera_names) + ".json";
        RIR_RETURN_IF_ERROR(WriteLabelMe(doc, path));
        written.insert(NormalPath(path));
      }
      RIR_RETURN_IF_ERROR(WriteCocoJson(*set, dir + "/annotations/coco.json"));
      RIR_ASSIGN_OR_RETURN(
          int64_t removed,
          RemoveStaleNumbered(dir + "/annotations", set->camera_names, ".json",
                              written));
      stale += removed;
      entries.push_back({"annotations", dir + "/annotations", true,
                         "LabelMe JSON of the annotated views: "
                         "annotations/<camera>/NNNNNN.json, group_id = "
                         "instance id local to the image",
                         "ANNOTATIONS input",
                         static_cast<int64_t>(set->images.size())});
      entries.push_back({"annotations_coco", dir + "/annotations/coco.json",
                         false, "the same annotations as one COCO JSON", "",
                         static_cast<int64_t>(set->images.size())});
    }
    if (ctx.IsConnected(kAssociation)) {
      RIR_ASSIGN_OR_RETURN(const InstanceAssociation* a,
                           ctx.Input<InstanceAssociation>(kAssociation.name()));
      RIR_RETURN_IF_ERROR(
          WriteLocalToGlobal(*a, dir + "/local_to_global.yaml"));
      entries.push_back({"local_to_global", dir + "/local_to_global.yaml",
                         false,
                         "per annotated image: LabelMe group_id -> global "
                         "instance id",
                         "annotation/AssociateInstances",
                         static_cast<int64_t>(a->local_to_global.size())});
    }
    if (ctx.IsConnected(kLabels)) {
      RIR_ASSIGN_OR_RETURN(const LabelMapSet* set,
                           ctx.Input<LabelMapSet>(kLabels.name()));
      RIR_RETURN_IF_ERROR(WriteLabelMapSet(*set, dir));
      std::set<std::string> written;
      for (const auto& [key, ids] : set->ids) {
        written.insert(NormalPath(
            dir + "/labels/" + ImageKeyName(key, set->camera_names) + ".png"));
      }
      RIR_ASSIGN_OR_RETURN(
          int64_t removed,
          RemoveStaleNumbered(dir + "/labels", set->camera_names, ".png",
                              written));
      stale += removed;
      ctx.AddCounter("label_maps", static_cast<double>(set->ids.size()));
      entries.push_back({"labels", dir + "/labels", true, kLabelsWhat,
                         "LABELS input",
                         static_cast<int64_t>(set->ids.size())});
      entries.push_back(
          {"instances", dir + "/instances.yaml", false, kInstancesWhat,
           "LABELS input",
           static_cast<int64_t>(set->instances.instances.size())});
    }
    ctx.AddCounter("stale_files_removed", static_cast<double>(stale));
    if (entries.empty()) {
      return FailedPreconditionError(
          "nothing to write: connect RIG, TRAJECTORY, LABELS, ASSOCIATION, "
          "ANNOTATIONS or SELECTION");
    }
    ArtifactList files;
    files.items = std::move(entries);
    return ctx.Emit(kArtifacts, std::move(files));
  }
};

}  // namespace

Status RegisterWriteResults(NodeRegistry& registry) {
  return registry.Register<WriteResults>();
}

}  // namespace rir::annotation
