// background/BuildBackground — the OctoMap background model of a place
// (paper §5.1, design §6): the unmovable structure seen by the training
// images, with a side table of instance, category and mean colour per
// occupied leaf (engine/vision/place/background_model.h).
//
// Inputs:  SEQUENCE (side) rir.FrameSequence, RIG (side) rir.Rig,
//          TRAJECTORY (side, optional) world_from_base: the views
//          (engine/vision/io/frame_views.h)
//          LABELS (side, optional) rir.Artifacts of kinds "labels" and
//          "instances" (annotation/PropagateLabels' ARTIFACTS): structure
//          is what an unmovable instance labels. A training image without
//          a label map is skipped (counter skipped_unlabelled_images).
//          Unconnected: the frames' ground-truth labels when the sequence
//          has an instance table (simulator, datasets; a frame without
//          them is skipped and counted the same way), else every pixel is
//          structure (a place without labels, e.g. 7-Scenes).
// Outputs: ARTIFACTS (side) rir.Artifacts: kinds "background" (the .bt,
//          count = occupied leaves) and "background_labels" (the side
//          table, count = its records), once both files are written
// Params:  bt_path (file) the octree, octomap's binary format
//          labels_path (file, default: bt_path with "_labels.bin" for
//                     ".bt") the side table
//          resolution_m (default 0.02), pixel_stride (default 2),
//          max_range_m (default 4.5), min_depth_m (default 0: pixels
//          nearer are skipped), unlabelled_is_structure (default
//          false), frame_stride (default 1: every placed frame),
//          progress_every (images, default 200: a stderr line)
// Memory: the octree and one accumulator per structure voxel (about 1.3
// GB per 10^7 leaves), and up to three images in flight (the next two are
// read and their rays traced on a second thread while one is applied).
//
// Example:
//   - name: background
//     type: background/BuildBackground
//     inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base,
//              LABELS: label_files}
//     outputs: {ARTIFACTS: background_files}
//     params: {bt_path: "${output}/background.bt"}

#include <chrono>
#include <filesystem>
#include <iostream>
#include <vector>

#include "engine/runtime/node.h"
#include "engine/runtime/node_registry.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/read_ahead.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/place/background_model.h"
#include "engine/vision/place/place_labels.h"

namespace rir::background {
namespace {

struct BuildBackgroundOptions {
  BackgroundOptions model;
  std::string bt_path;
  std::string labels_path;
  int progress_every = 200;
  int64_t frame_stride = 1;
};

const ParamBinding<BuildBackgroundOptions>& BuildBackgroundParams() {
  static const ParamBinding<BuildBackgroundOptions> b = [] {
    using O = BuildBackgroundOptions;
    using M = BackgroundOptions;
    ParamBinding<O> p;
    p.Bind("bt_path", &O::bt_path,
           "the octree (octomap binary .bt; octovis opens it)")
        .OutputFile()
        .Required();
    p.Bind("labels_path", &O::labels_path,
           "the label side table; default: bt_path with _labels.bin for .bt")
        .OutputFile();
    p.Bind("resolution_m", Field(&O::model, &M::resolution_m), "leaf edge")
        .Range(0.001, 1.0)
        .Units("m");
    p.Bind("pixel_stride", Field(&O::model, &M::pixel_stride),
           "every n-th pixel in x and y casts a ray")
        .Range(1, 64);
    p.Bind("max_range_m", Field(&O::model, &M::max_range_m),
           "rays are cut here and carve only")
        .Range(0.1, 100.0)
        .Units("m");
    p.Bind("min_depth_m", Field(&O::model, &M::min_depth_m),
           "pixels nearer are skipped (the robot's own parts in view)")
        .Range(0.0, 100.0)
        .Units("m");
    p.Bind("unlabelled_is_structure",
           Field(&O::model, &M::unlabelled_is_structure),
           "label 0 counts as structure (else it only carves free space)");
    p.Bind("frame_stride", &O::frame_stride,
           "use every k-th placed frame (a dense trajectory: the model "
           "needs views, not every frame)")
        .Range(1, 1000000);
    p.Bind("progress_every", &O::progress_every,
           "a stderr line every this many images")
        .Range(1, 1000000);
    return p;
  }();
  return b;
}

std::string LabelsPathFor(const std::string& bt_path) {
  const std::string ext = ".bt";
  if (bt_path.size() > ext.size() &&
      bt_path.compare(bt_path.size() - ext.size(), ext.size(), ext) == 0) {
    return bt_path.substr(0, bt_path.size() - ext.size()) + "_labels.bin";
  }
  return bt_path + "_labels.bin";
}

class BuildBackground : public Node {
 public:
  static constexpr SideIn<ArtifactList> kLabels{
      "LABELS",
      "propagated label maps and instances (PropagateLabels' ARTIFACTS); "
      "unconnected: the frames' ground-truth labels if the sequence has "
      "instances.yaml, else every pixel is structure",
      kOptionalPort};
  static constexpr SideOut<ArtifactList> kArtifacts{
      "ARTIFACTS", "background.bt and its label side table, once written"};

  static NodeContract Contract() {
    NodeContract c("background/BuildBackground",
                   "OctoMap of the unmovable structure with a label side "
                   "table.");
    AddViewPorts(c);
    c.Input(kLabels.Spec().Artifacts({"labels", "instances"}));
    c.Output(kArtifacts.Spec().Artifacts({"background", "background_labels"}));
    BuildBackgroundParams().AddTo(&c.params);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const BuildBackgroundOptions p =
        BuildBackgroundParams().Apply(ctx.params());
    const std::string labels_path =
        p.labels_path.empty() ? LabelsPathFor(p.bt_path) : p.labels_path;
    RIR_ASSIGN_OR_RETURN(FrameViews views, CollectViews(ctx));
    RIR_ASSIGN_OR_RETURN(std::optional<PlaceLabels> labels,
                         OpenLabelsInput(ctx, kLabels, views.camera_names));
    // LABELS unconnected: the frames' ground-truth labels when the
    // sequence has an instance table (simulator, datasets), else every
    // pixel is structure (7-Scenes).
    std::optional<InstanceTable> truth_table;
    if (!labels && !views.sequence->path().empty()) {
      const std::string path = views.sequence->path() + "/instances.yaml";
      if (std::filesystem::exists(path)) {
        RIR_ASSIGN_OR_RETURN(InstanceTable table, ReadInstanceTable(path));
        truth_table = std::move(table);
        std::cerr << ctx.node_name()
                  << ": LABELS unconnected: the frames' ground-truth labels ("
                  << path << ")\n";
      }
    }
    RIR_ASSIGN_OR_RETURN(
        BackgroundBuilder builder,
        BackgroundBuilder::Create(p.model, labels        ? labels->instances()
                                           : truth_table ? *truth_table
                                                         : InstanceTable()));
    // Reading an image and its rays (Prepare) run on a second thread while
    // this one applies the image before it to the octree (Apply), in order.
    struct Prepared {
      Status status;
      bool skipped = false;
      BackgroundUpdate update;
    };
    std::vector<const View*> chosen;  // of every frame_stride-th frame
    int64_t frame_number = -1, last_index = -1;
    for (const View& view : views.views) {
      if (view.index != last_index) ++frame_number, last_index = view.index;
      if (frame_number % p.frame_stride == 0) chosen.push_back(&view);
    }
    const int64_t total = static_cast<int64_t>(chosen.size());
    const ViewLabels from = labels        ? ViewLabels::kPlaceRequired
                            : truth_table ? ViewLabels::kTruth
                                          : ViewLabels::kNone;
    ReadAhead<Prepared> ahead(total, 2, [&](int64_t i) {
      const View& view = *chosen[static_cast<size_t>(i)];
      Prepared out;
      LabelledView loaded =
          LoadLabelledView(views, view, labels ? &*labels : nullptr, from);
      out.status = loaded.status;
      // A view without its map (or without ground truth) is skipped.
      out.skipped =
          loaded.no_map || (from == ViewLabels::kTruth && loaded.ids.empty());
      if (!out.status.ok() || out.skipped) return out;
      StatusOr<BackgroundUpdate> update = builder.Prepare(
          *view.camera, view.world_from_camera, loaded.images.image->depth,
          loaded.images.image->color, loaded.ids);
      if (!update.ok()) {
        out.status = update.status().WithContext(
            "image " + ImageKeyName(view.key, views.camera_names));
        return out;
      }
      out.update = std::move(*update);
      return out;
    });
    const auto start = std::chrono::steady_clock::now();
    int64_t skipped = 0, done = 0;
    for (int64_t i = 0; i < total; ++i) {
      Prepared prepared = ahead.Next();
      RIR_RETURN_IF_ERROR(prepared.status);
      if (prepared.skipped) {
        ++skipped;
        continue;
      }
      builder.Apply(std::move(prepared.update));
      if (++done % p.progress_every == 0) {
        const double secs = std::chrono::duration<double>(
                                std::chrono::steady_clock::now() - start)
                                .count();
        std::cerr << ctx.node_name() << ": " << done << "/" << total
                  << " images, " << builder.rays() << " rays, " << secs
                  << " s\n";
        ctx.SetStatus("inserted " + std::to_string(done) + "/" +
                      std::to_string(total) + " images");
      }
    }
    if (builder.images() == 0) {
      return FailedPreconditionError(
          "no training image has a label map (LABELS: " +
          std::to_string(skipped) + " images without one)");
    }
    ctx.SetStatus("writing " + p.bt_path);
    const BackgroundModel model = builder.Finish("background/BuildBackground");
    RIR_RETURN_IF_ERROR(model.Write(p.bt_path, labels_path));
    const BackgroundSummary summary = model.Summary();
    std::cerr << ctx.node_name() << ": " << summary.ToString() << "\n";
    ctx.AddCounter("images", static_cast<double>(builder.images()));
    ctx.AddCounter("skipped_unlabelled_images", static_cast<double>(skipped));
    ctx.AddCounter("rays", static_cast<double>(builder.rays()));
    ctx.AddCounter("occupied_leaves",
                   static_cast<double>(summary.occupied_leaves));
    ctx.AddCounter("labelled_leaves",
                   static_cast<double>(summary.labelled_leaves));
    ctx.AddCounter("octree_nodes", static_cast<double>(summary.octree_nodes));
    ArtifactList files;
    files.items.push_back(
        {"background", p.bt_path, false,
         "OctoMap OcTree of the unmovable structure (octomap binary .bt, "
         "resolution " +
             std::to_string(summary.resolution_m) + " m)",
         "background/BuildBackground", summary.occupied_leaves});
    files.items.push_back(
        {"background_labels", labels_path, false,
         "instance, category, mean BGR and hits per occupied leaf and face "
         "(RIRBGLBL v2 binary, plugins/background/README.md)",
         "background/BuildBackground", summary.occupied_leaves});
    return ctx.Emit(kArtifacts, std::move(files));
  }
};

}  // namespace

Status RegisterBuildBackground(NodeRegistry& registry) {
  return registry.Register<BuildBackground>();
}

}  // namespace rir::background
