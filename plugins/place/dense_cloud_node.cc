// place/DenseCloud — the place's dense labelled point cloud, cloud.ply
// (engine/vision/place/dense_cloud.h: voxel filter with mean colour and
// majority label; engine/vision/io/ply_writer.h: the file layout).
//
// Inputs:  SEQUENCE, RIG, TRAJECTORY (side, frame_views.h) the training
//          frames and their (SfM) poses; unplaced frames are skipped
//          LABELS (side, optional) rir.Artifacts of kinds labels and
//          instances (annotation/PropagateLabels' ARTIFACTS); an image
//          without a map adds unlabelled points (counted as
//          images_without_labels); unconnected: ground-truth labels when
//          the frames carry them
// Outputs: ARTIFACTS (side) rir.Artifacts: kind cloud (file, count =
//          points), once written
// Params:  path (path, required) the PLY file (PLACE/cloud.ply)
//          voxel_size_m (m, default 0.02) voxel filter size
//          frame_stride (default 1) use every k-th placed frame
//          pixel_stride (px, default 2) every n-th pixel per axis
//
// Example:
//   - name: cloud
//     type: place/DenseCloud
//     inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base,
//              LABELS: label_files}
//     outputs: {ARTIFACTS: cloud_file}
//     params: {path: "${output}/cloud.ply"}

#include <optional>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/read_ahead.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/io/ply_writer.h"
#include "engine/vision/place/dense_cloud.h"
#include "engine/vision/place/place_labels.h"

namespace rir::place {
namespace {

struct DenseCloudNodeOptions {
  std::string path;
  DenseCloudOptions cloud;
  int64_t frame_stride = 1;
};

const ParamBinding<DenseCloudNodeOptions>& DenseCloudParams() {
  static const ParamBinding<DenseCloudNodeOptions> b = [] {
    using O = DenseCloudNodeOptions;
    using C = DenseCloudOptions;
    ParamBinding<O> p;
    p.Bind("path", &O::path, "the PLY file (PLACE/cloud.ply)")
        .Required()
        .OutputFile();
    p.Bind("voxel_size_m", Field(&O::cloud, &C::voxel_size_m),
           "voxel filter size")
        .Range(1e-4, 10.0)
        .Units("m");
    p.Bind("frame_stride", &O::frame_stride, "use every k-th placed frame")
        .Range(1, 1000000);
    p.Bind("pixel_stride", Field(&O::cloud, &C::pixel_stride),
           "every n-th pixel per axis")
        .Range(1, 64)
        .Units("px");
    return p;
  }();
  return b;
}

class DenseCloud : public Node {
 public:
  static constexpr SideIn<ArtifactList> kLabels{
      "LABELS",
      "records of the propagated label maps and instances; unconnected: "
      "ground-truth labels",
      kOptionalPort};
  static constexpr SideOut<ArtifactList> kArtifacts{
      "ARTIFACTS", "the cloud's record, once written"};

  static NodeContract Contract() {
    NodeContract c("place/DenseCloud",
                   "Voxel-filtered coloured, labelled cloud.ply of a place.");
    AddViewPorts(c);
    c.Input(kLabels.Spec().Artifacts({"labels", "instances"}));
    c.Output(kArtifacts.Spec().Artifacts({"cloud"}));
    DenseCloudParams().AddTo(&c.params);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const DenseCloudNodeOptions p = DenseCloudParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(FrameViews views, CollectViews(ctx));
    RIR_ASSIGN_OR_RETURN(std::optional<PlaceLabels> labels,
                         OpenLabelsInput(ctx, kLabels, views.camera_names));
    InstanceTable instances;
    if (labels) {
      instances = labels->instances();
    } else if (!views.sequence->path().empty()) {
      StatusOr<InstanceTable> table =
          ReadInstanceTable(views.sequence->path() + "/instances.yaml");
      if (table.ok()) instances = *table;
    }
    RIR_ASSIGN_OR_RETURN(DenseCloudBuilder builder,
                         DenseCloudBuilder::Create(p.cloud));
    // The views of every frame_stride-th placed frame.
    std::vector<const View*> chosen;
    int64_t frame_number = -1, last_index = -1;
    for (const View& view : views.views) {
      if (view.index != last_index) ++frame_number, last_index = view.index;
      if (frame_number % p.frame_stride == 0) chosen.push_back(&view);
    }
    // Decoding an image and its labels runs on a second thread while this
    // one adds the image before it to the grid (in order: the vote is
    // order-dependent).
    const ViewLabels from =
        labels ? ViewLabels::kPlaceIfAny : ViewLabels::kTruth;
    ReadAhead<LabelledView> ahead(
        static_cast<int64_t>(chosen.size()), 2, [&](int64_t i) {
          return LoadLabelledView(views, *chosen[static_cast<size_t>(i)],
                                  labels ? &*labels : nullptr, from);
        });
    int64_t images = 0, unlabelled = 0;
    for (const View* view : chosen) {
      LabelledView loaded = ahead.Next();
      RIR_RETURN_IF_ERROR(loaded.status);
      unlabelled += loaded.ids.empty();
      ++images;
      Status added = builder.Add(*view->camera, view->world_from_camera,
                                 *loaded.images.image, loaded.ids);
      if (!added.ok()) {
        return added.WithContext("tick " + std::to_string(view->key.tick));
      }
    }
    const LabelledCloud cloud = builder.Finish(instances);
    RIR_RETURN_IF_ERROR(WriteLabelledPly(p.path, cloud));
    const auto n = static_cast<int64_t>(cloud.points.size());
    ctx.AddCounter("images", static_cast<double>(images));
    ctx.AddCounter("images_without_labels", static_cast<double>(unlabelled));
    ctx.AddCounter("points_added",
                   static_cast<double>(builder.num_points_added()));
    ctx.AddCounter("points", static_cast<double>(n));
    ArtifactList files;
    files.items.push_back(
        {"cloud", p.path, false,
         "dense labelled cloud: binary PLY, float x y z, uchar red green "
         "blue, int instance, ushort category",
         "place/DenseCloud", n});
    return ctx.Emit(kArtifacts, std::move(files));
  }
};

}  // namespace

Status RegisterDenseCloud(NodeRegistry& registry) {
  return registry.Register<DenseCloud>();
}

}  // namespace rir::place
