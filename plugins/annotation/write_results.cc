// annotation/WriteResults — writes what the annotation stage produced into
// a folder (design §5/§6 layout).
//
// Inputs:  FRAMES (stream, collected, optional) unused: makes this node a
//          collector, so its side inputs may come from other collectors
//          LABELS (side, optional) rir.LabelMapSet ->
//                 DIR/labels/<camera>/NNNNNN.png + DIR/instances.yaml
//          ASSOCIATION (side, optional) rir.InstanceAssociation ->
//                 DIR/local_to_global.yaml
//          ANNOTATIONS (side, optional) rir.AnnotationSet ->
//                 DIR/annotations/<camera>/NNNNNN.json (LabelMe) +
//                 DIR/annotations/coco.json
//          SELECTION (side, optional) rir.ImageSelection ->
//                 DIR/selection.yaml (images in pick order with coverage)
// Params:  path (path, required) the folder
// Every file is written atomically. At least one input must be connected.
//
// Example:
//   - name: write
//     type: annotation/WriteResults
//     inputs: {LABELS: labels, ASSOCIATION: association}
//     params: {path: "${output}"}

#include <yaml-cpp/yaml.h>

#include "engine/runtime/report.h"
#include "engine/vision/labelme.h"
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
  static NodeContract Contract() {
    NodeContract c("annotation/WriteResults",
                   "Writes labels, instances, associations, annotations.");
    c.Input(StreamPort<RigFrame>("FRAMES", "unused; makes this a collector")
                .Collect()
                .Optional());
    c.Input(SidePort<LabelMapSet>("LABELS", "label maps").Optional());
    c.Input(SidePort<InstanceAssociation>("ASSOCIATION", "local -> global")
                .Optional());
    c.Input(
        SidePort<AnnotationSet>("ANNOTATIONS", "LabelMe documents").Optional());
    c.Input(
        SidePort<ImageSelection>("SELECTION", "selected images").Optional());
    c.params.Path("path", "", "output folder").Required();
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const std::string& dir = ctx.params().GetString("path");
    if (dir.empty()) return InvalidArgumentError("path must not be empty");
    bool any = false;
    std::vector<std::string> cameras;
    if (ctx.IsConnected("LABELS")) {
      RIR_ASSIGN_OR_RETURN(const LabelMapSet* set,
                           ctx.Input<LabelMapSet>("LABELS"));
      RIR_RETURN_IF_ERROR(WriteLabelMapSet(*set, dir));
      ctx.AddCounter("label_maps", static_cast<double>(set->ids.size()));
      cameras = set->camera_names;
      any = true;
    }
    if (ctx.IsConnected("ASSOCIATION")) {
      RIR_ASSIGN_OR_RETURN(const InstanceAssociation* a,
                           ctx.Input<InstanceAssociation>("ASSOCIATION"));
      RIR_RETURN_IF_ERROR(
          WriteLocalToGlobal(*a, dir + "/local_to_global.yaml"));
      cameras = a->camera_names;
      any = true;
    }
    if (ctx.IsConnected("ANNOTATIONS")) {
      RIR_ASSIGN_OR_RETURN(const AnnotationSet* set,
                           ctx.Input<AnnotationSet>("ANNOTATIONS"));
      for (const auto& [key, doc] : set->images) {
        const std::string name = ImageKeyName(key, set->camera_names);
        RIR_RETURN_IF_ERROR(
            WriteLabelMe(doc, dir + "/annotations/" + name + ".json"));
      }
      RIR_RETURN_IF_ERROR(WriteCocoJson(*set, dir + "/annotations/coco.json"));
      cameras = set->camera_names;
      any = true;
    }
    if (ctx.IsConnected("SELECTION")) {
      RIR_ASSIGN_OR_RETURN(const ImageSelection* sel,
                           ctx.Input<ImageSelection>("SELECTION"));
      RIR_RETURN_IF_ERROR(
          WriteSelection(*sel, cameras, dir + "/selection.yaml"));
      any = true;
    }
    if (!any) {
      return FailedPreconditionError(
          "nothing to write: connect LABELS, ASSOCIATION, ANNOTATIONS or "
          "SELECTION");
    }
    return Status::Ok();
  }
};

}  // namespace

Status RegisterWriteResults(NodeRegistry& registry) {
  return registry.Register<WriteResults>();
}

}  // namespace rir::annotation
