// annotation/WriteResults — writes what the annotation stage produced into
// a folder: the place directory of design §6, with its place.yaml manifest.
//
// Inputs:  FRAMES (stream, collected, optional) unused: makes this node a
//          collector, so its side inputs may come from other collectors
//          RIG (side, optional) rir.Rig -> DIR/calibrated_rig.yaml (not
//                 rig.yaml: that marks a rig sequence, and a place
//                 directory is not one)
//          TRAJECTORY (side, optional) rir.Trajectory -> DIR/trajectory.txt
//                 (TUM lines, world_from_base)
//          LABELS (side, optional) rir.LabelMapSet ->
//                 DIR/labels/<camera>/NNNNNN.png + DIR/instances.yaml
//          PROPAGATED_DIR (side, optional, std.string) labels already
//                 written by annotation/PropagateLabels into this folder
//                 (must be DIR): listed in place.yaml, not rewritten
//          ASSOCIATION (side, optional) rir.InstanceAssociation ->
//                 DIR/local_to_global.yaml
//          ANNOTATIONS (side, optional) rir.AnnotationSet ->
//                 DIR/annotations/<camera>/NNNNNN.json (LabelMe) +
//                 DIR/annotations/coco.json
//          SELECTION (side, optional) rir.ImageSelection ->
//                 DIR/selection.yaml (images in pick order with coverage)
// Params:  path (path, required) the folder
//          place_manifest (bool, default false) also write DIR/place.yaml
//                 (place_manifest.h) listing every file written here, plus
//          sfm_dir (default "") the folder, relative to DIR, where
//                 sfm/WriteSfm wrote trajectory.txt, rig.yaml, cloud.ply and
//                 report.json, listed as they are (not checked: that node
//                 runs on its own branch of the graph)
//          top_view (default "") a top-view PNG relative to DIR to list
//          made_by (default "") how the place was made, for place.yaml
//          sequence (path, default "") the training sequence folder:
//                 place.yaml `sequence:`, what `rir annotate export PLACE`
//                 makes tasks from
// Every file is written atomically, place.yaml last (an old place.yaml is
// removed before anything is written). Rerun into the same folder, it
// removes the files of its own kind it did not write in this run,
// annotations/<camera>/NNNNNN.json and (with LABELS) labels/<camera>/
// NNNNNN.png, so the folder holds what place.yaml lists; files of other
// names are left alone (place_manifest.h). A folder that is a rig sequence
// (frames.txt or rig.yaml) is refused. At least one input must be connected.
//
// Example:
//   - name: place
//     type: annotation/WriteResults
//     inputs: {RIG: rig, TRAJECTORY: world_from_base,
//              PROPAGATED_DIR: labels_dir, ASSOCIATION: association,
//              ANNOTATIONS: annotations, SELECTION: selection}
//     params: {path: "${output}", place_manifest: true, sfm_dir: sfm}

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

#include "engine/runtime/report.h"
#include "engine/vision/io/labelme.h"
#include "engine/vision/io/rig_io.h"
#include "engine/vision/io/trajectory_io.h"
#include "plugins/annotation/annotation_nodes.h"
#include "plugins/annotation/place_manifest.h"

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

// Label maps DIR/labels/<camera>/NNNNNN.png (other files are not ours).
int64_t CountLabelFiles(const std::string& dir) {
  namespace fs = std::filesystem;
  int64_t n = 0;
  std::error_code ec;
  for (const auto& cam : fs::directory_iterator(dir + "/labels", ec)) {
    if (!cam.is_directory()) continue;
    std::error_code inner;
    for (const auto& f : fs::directory_iterator(cam.path(), inner)) {
      n += f.is_regular_file() &&
           IsNumberedFileName(f.path().filename().string(), ".png");
    }
  }
  return n;
}

const char* kLabelsWhat =
    "propagated label maps: labels/<camera>/NNNNNN.png, 16-bit global "
    "instance ids of instances.yaml, 0 = no label, NNNNNN = tick";
const char* kInstancesWhat =
    "instance table (design §5): global id, category, movable, colour";

class WriteResults : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("annotation/WriteResults",
                   "Writes the place directory of the annotation stage.");
    c.Input(StreamPort<RigFrame>("FRAMES", "unused; makes this a collector")
                .Collect()
                .Optional());
    c.Input(SidePort<Rig>("RIG", "calibrated rig").Optional());
    c.Input(SidePort<Trajectory>("TRAJECTORY", "world_from_base").Optional());
    c.Input(SidePort<LabelMapSet>("LABELS", "label maps").Optional());
    c.Input(SidePort<std::string>("PROPAGATED_DIR",
                                  "folder PropagateLabels wrote labels to")
                .Optional());
    c.Input(SidePort<InstanceAssociation>("ASSOCIATION", "local -> global")
                .Optional());
    c.Input(
        SidePort<AnnotationSet>("ANNOTATIONS", "LabelMe documents").Optional());
    c.Input(
        SidePort<ImageSelection>("SELECTION", "selected images").Optional());
    c.params.Path("path", "", "output folder").Required().OutputFolder();
    c.params.Bool("place_manifest", false, "also write place.yaml");
    c.params.String("sfm_dir", "", "sfm/WriteSfm's folder, relative to path");
    c.params.String("top_view", "", "top-view PNG, relative to path");
    c.params.String("made_by", "", "how the place was made, for place.yaml");
    c.params.Path("sequence", "",
                  "the training sequence, for place.yaml (rir annotate)");
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const Params& p = ctx.params();
    const std::string& dir = p.GetString("path");
    if (dir.empty()) return InvalidArgumentError("path must not be empty");
    RIR_RETURN_IF_ERROR(RefuseRigSequence(dir, "path"));
    RIR_RETURN_IF_ERROR(RemovePlaceManifest(dir));
    int64_t stale = 0;  // files of an earlier run removed
    std::vector<PlaceEntry> entries;
    std::vector<std::string> cameras;
    if (ctx.IsConnected("RIG")) {
      RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input<Rig>("RIG"));
      RIR_RETURN_IF_ERROR(WriteRigYaml(*rig, dir + "/calibrated_rig.yaml"));
      for (const Camera& cam : rig->cameras) cameras.push_back(cam.name);
      entries.push_back({"rig", "calibrated_rig.yaml", false,
                         "the rig as calibrated by training (design §5 "
                         "rig.yaml)",
                         "RIG input", static_cast<int64_t>(cameras.size())});
    }
    if (ctx.IsConnected("TRAJECTORY")) {
      RIR_ASSIGN_OR_RETURN(const Trajectory* t,
                           ctx.Input<Trajectory>("TRAJECTORY"));
      RIR_RETURN_IF_ERROR(
          WriteTumTrajectory(*t, dir + "/trajectory.txt",
                             "world_from_base of the training frames"));
      entries.push_back({"trajectory", "trajectory.txt", false,
                         "training trajectory: TUM lines \"timestamp tx ty tz "
                         "qx qy qz qw\", world_from_base",
                         "TRAJECTORY input",
                         static_cast<int64_t>(t->entries.size())});
    }
    if (ctx.IsConnected("SELECTION")) {
      RIR_ASSIGN_OR_RETURN(const ImageSelection* sel,
                           ctx.Input<ImageSelection>("SELECTION"));
      RIR_RETURN_IF_ERROR(
          WriteSelection(*sel, cameras, dir + "/selection.yaml"));
      entries.push_back({"selection", "selection.yaml", false,
                         "selected views in pick order with surface voxels "
                         "covered after each pick",
                         "annotation/SelectViews",
                         static_cast<int64_t>(sel->images.size())});
    }
    if (ctx.IsConnected("ANNOTATIONS")) {
      RIR_ASSIGN_OR_RETURN(const AnnotationSet* set,
                           ctx.Input<AnnotationSet>("ANNOTATIONS"));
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
      entries.push_back({"annotations", "annotations", true,
                         "LabelMe JSON of the annotated views: "
                         "annotations/<camera>/NNNNNN.json, group_id = "
                         "instance id local to the image",
                         "ANNOTATIONS input",
                         static_cast<int64_t>(set->images.size())});
      entries.push_back({"annotations_coco", "annotations/coco.json", false,
                         "the same annotations as one COCO JSON", "",
                         static_cast<int64_t>(set->images.size())});
    }
    if (ctx.IsConnected("ASSOCIATION")) {
      RIR_ASSIGN_OR_RETURN(const InstanceAssociation* a,
                           ctx.Input<InstanceAssociation>("ASSOCIATION"));
      RIR_RETURN_IF_ERROR(
          WriteLocalToGlobal(*a, dir + "/local_to_global.yaml"));
      entries.push_back({"local_to_global", "local_to_global.yaml", false,
                         "per annotated image: LabelMe group_id -> global "
                         "instance id",
                         "annotation/AssociateInstances",
                         static_cast<int64_t>(a->local_to_global.size())});
    }
    if (ctx.IsConnected("LABELS")) {
      RIR_ASSIGN_OR_RETURN(const LabelMapSet* set,
                           ctx.Input<LabelMapSet>("LABELS"));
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
      entries.push_back({"labels", "labels", true, kLabelsWhat, "LABELS input",
                         static_cast<int64_t>(set->ids.size())});
      entries.push_back(
          {"instances", "instances.yaml", false, kInstancesWhat, "LABELS input",
           static_cast<int64_t>(set->instances.instances.size())});
    }
    if (ctx.IsConnected("PROPAGATED_DIR")) {
      RIR_ASSIGN_OR_RETURN(const std::string* written,
                           ctx.Input<std::string>("PROPAGATED_DIR"));
      std::error_code ec;
      if (!std::filesystem::equivalent(*written, dir, ec)) {
        return InvalidArgumentError("PROPAGATED_DIR: labels were written to '" +
                                    *written + "', not into path '" + dir +
                                    "'");
      }
      entries.push_back({"labels", "labels", true, kLabelsWhat,
                         "annotation/PropagateLabels", CountLabelFiles(dir)});
      entries.push_back({"instances", "instances.yaml", false, kInstancesWhat,
                         "annotation/PropagateLabels", -1});
    }
    ctx.AddCounter("stale_files_removed", static_cast<double>(stale));
    if (entries.empty()) {
      return FailedPreconditionError(
          "nothing to write: connect RIG, TRAJECTORY, LABELS, "
          "PROPAGATED_DIR, ASSOCIATION, ANNOTATIONS or SELECTION");
    }
    if (!p.GetBool("place_manifest")) return Status::Ok();
    const std::string& sfm = p.GetString("sfm_dir");
    if (!sfm.empty()) {
      entries.push_back({"sfm", sfm, true,
                         "SfM outputs: trajectory.txt, rig.yaml, cloud.ply "
                         "(sparse map), report.json (diagnostics)",
                         "sfm/WriteSfm", -1});
    }
    const std::string& top = p.GetString("top_view");
    if (!top.empty()) {
      entries.push_back({"top_view", top, false,
                         "top view of trajectory, selected views, coverage",
                         "annotation/SelectViews", -1});
    }
    return WritePlaceManifest(dir, p.GetString("made_by"),
                              p.GetString("sequence"), entries);
  }
};

}  // namespace

Status RegisterWriteResults(NodeRegistry& registry) {
  return registry.Register<WriteResults>();
}

}  // namespace rir::annotation
