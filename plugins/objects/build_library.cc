// objects/BuildLibrary — the object library of a place (paper §5.2):
// SIFT clusters per movable instance merged by 3-point RANSAC, colour and
// normal distributions, oriented boxes, look-alikes
// (engine/vision/place/object_library.h).
//
// Inputs:  SEQUENCE, RIG, TRAJECTORY (frame_views.h: placed frames only)
//          LABELS (side) rir.Artifacts of kinds labels + instances
//          (annotation/PropagateLabels' ARTIFACTS)
// Outputs: ARTIFACTS (side) rir.Artifacts: DIR (kind objects, count =
//          objects), once library.yaml and clusters.bin are written
// Params:  dir (output folder), frame_stride, thresholds (the table in
//          README.md)
// Images without a label map are skipped and counted (images_without_labels).
// Memory: the per-image keypoint sets of every object (128 floats each)
// and one 1 cm voxel map per object; images are read one at a time.

#include <chrono>
#include <iostream>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/read_ahead.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/place/object_library.h"
#include "engine/vision/place/place_labels.h"

namespace rir::objects {
namespace {

struct BuildLibraryOptions {
  ObjectLibraryOptions library;
  int frame_stride = 1;
  std::string dir;
};

const ParamBinding<BuildLibraryOptions>& BuildLibraryParams() {
  static const ParamBinding<BuildLibraryOptions> b = [] {
    using O = BuildLibraryOptions;
    using L = ObjectLibraryOptions;
    using C = ClusterOptions;
    using P = PairwiseOptions;
    using R = RansacOptions;
    using S = SiftOptions;
    ParamBinding<O> p;
    p.Bind("dir", &O::dir, "write library.yaml + clusters.bin here")
        .OutputFolder();
    p.Bind("frame_stride", &O::frame_stride, "use every n-th placed frame")
        .Range(1, 100000);
    p.Bind("min_inliers",
           Field(&O::library, &L::clustering, &C::pairwise, &P::min_inliers),
           "RANSAC inliers a merge needs")
        .Range(3, 100000);
    p.Bind(
         "min_inlier_ratio",
         Field(&O::library, &L::clustering, &C::pairwise, &P::min_inlier_ratio),
         "inliers / descriptor matches a merge needs")
        .Range(0.0, 1.0);
    p.Bind("inlier_distance_m",
           Field(&O::library, &L::clustering, &C::pairwise, &P::ransac,
                 &R::max_error),
           "RANSAC inlier distance")
        .Range(1e-4, 1.0)
        .Units("m");
    p.Bind("max_rmse_m",
           Field(&O::library, &L::clustering, &C::pairwise, &P::max_rmse_m),
           "inlier RMSE a merge allows")
        .Range(1e-5, 1.0)
        .Units("m");
    p.Bind("distinctive_ratio",
           Field(&O::library, &L::clustering, &C::distinctive_ratio),
           "a merge's inliers must pass the ratio test over both sets "
           "(repeated texture), 0 = off")
        .Range(0.0, 1.0);
    p.Bind("min_keypoints_per_image",
           Field(&O::library, &L::min_keypoints_per_image),
           "keypoints an object needs in an image to form a set")
        .Range(3, 100000);
    p.Bind("mask_erosion_px", Field(&O::library, &L::mask_erosion_px),
           "keypoints this far inside the label mask")
        .Range(0, 50)
        .Units("px");
    p.Bind("min_cluster_points", Field(&O::library, &L::min_cluster_points),
           "smaller clusters are dropped")
        .Range(3, 100000);
    p.Bind("max_features", Field(&O::library, &L::sift, &S::max_features),
           "SIFT keypoints per image (on the objects), 0 = all")
        .Range(0, 100000);
    p.Bind("max_keypoint_depth_m", Field(&O::library, &L::max_keypoint_depth_m),
           "keypoints deeper than this are not used (depth noise ~ z^2)")
        .Range(0.1, 100.0)
        .Units("m");
    p.Bind("voxel_size_m", Field(&O::library, &L::voxel_size_m),
           "voxel filter of the box and normal statistics")
        .Range(1e-4, 1.0)
        .Units("m");
    p.Bind("look_alikes", Field(&O::library, &L::detect_look_alikes),
           "record instances whose clusters align (twins)");
    return p;
  }();
  return b;
}

constexpr const char* kObjectsWhat =
    "object library: library.yaml (rir.object_library v1) + clusters.bin "
    "(SIFT clusters, plugins/objects/README.md)";

class BuildLibrary : public Node {
 public:
  static constexpr SideIn<ArtifactList> kLabels{
      "LABELS", "propagated labels and instance table (PropagateLabels)"};
  static constexpr SideOut<ArtifactList> kArtifacts{
      "ARTIFACTS", "DIR (kind objects), once written"};

  static NodeContract Contract() {
    NodeContract c("objects/BuildLibrary",
                   "SIFT-cluster object library of the movable instances.");
    AddViewPorts(c);
    c.Input(kLabels.Spec().Artifacts({"labels", "instances"}));
    c.Output(kArtifacts.Spec().Artifacts({"objects"}));
    BuildLibraryParams().AddTo(&c.params);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const BuildLibraryOptions p = BuildLibraryParams().Apply(ctx.params());
    if (p.dir.empty()) {
      return InvalidArgumentError("objects/BuildLibrary: param `dir` is empty");
    }
    RIR_RETURN_IF_ERROR(p.library.Check());
    RIR_ASSIGN_OR_RETURN(FrameViews views, CollectViews(ctx));
    RIR_ASSIGN_OR_RETURN(std::optional<PlaceLabels> opened,
                         OpenLabelsInput(ctx, kLabels, views.camera_names));
    if (!opened) {
      return FailedPreconditionError(
          "objects/BuildLibrary: LABELS is not connected");
    }
    const PlaceLabels& labels = *opened;
    ObjectLibraryBuilder builder(labels.instances(), p.library);
    const auto start = std::chrono::steady_clock::now();
    int64_t without_labels = 0, used = 0;
    const size_t n = views.views.size();
    // The views used: every frame_stride-th frame's, with a label map.
    std::vector<size_t> chosen;
    for (size_t i = 0; i < n; ++i) {
      const View& view = views.views[i];
      if (view.index % p.frame_stride != 0) continue;
      if (!labels.Has(view.key)) {
        ++without_labels;
        continue;
      }
      chosen.push_back(i);
    }
    // Decoding an image and its labels runs on a second thread while this
    // one extracts and lifts the keypoints of the image before it.
    ReadAhead<LabelledView> ahead(
        static_cast<int64_t>(chosen.size()), 2, [&](int64_t k) {
          return LoadLabelledView(views,
                                  views.views[chosen[static_cast<size_t>(k)]],
                                  &labels, ViewLabels::kPlaceRequired);
        });
    for (const size_t i : chosen) {
      const View& view = views.views[i];
      LabelledView loaded = ahead.Next();
      RIR_RETURN_IF_ERROR(loaded.status);
      Status s = builder.AddImage(
          view.key, *view.camera, view.world_from_camera,
          loaded.images.image->color, loaded.images.image->depth, loaded.ids);
      if (!s.ok()) return s.WithContext("objects/BuildLibrary");
      if (++used % 100 == 0) {
        std::cerr << "objects: " << used << " images, "
                  << builder.stats().point_sets << " keypoint sets (" << i + 1
                  << " of " << n << " views)\n";
      }
    }
    std::cerr << "objects: clustering " << builder.stats().point_sets
              << " keypoint sets of " << used << " images\n";
    RIR_ASSIGN_OR_RETURN(ObjectLibrary library, builder.Finish());
    library.made_by = "objects/BuildLibrary";
    RIR_RETURN_IF_ERROR(SaveObjectLibrary(library, p.dir));
    const ObjectLibrarySummary sum = Summarize(library);
    const ObjectLibraryBuildStats& st = builder.stats();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    std::cerr << "objects: " << sum.objects << " objects, " << sum.clusters
              << " clusters, " << sum.points << " points, "
              << sum.look_alike_pairs << " look-alike pairs in " << seconds
              << " s -> " << p.dir << "\n";
    ctx.AddCounter("images", static_cast<double>(used));
    ctx.AddCounter("images_without_labels",
                   static_cast<double>(without_labels));
    ctx.AddCounter("objects", sum.objects);
    ctx.AddCounter("clusters", sum.clusters);
    ctx.AddCounter("keypoints", static_cast<double>(st.keypoints));
    ctx.AddCounter("cluster_points", static_cast<double>(sum.points));
    ctx.AddCounter("small_sets", st.small_sets);
    ctx.AddCounter("alignments", st.alignments);
    ctx.AddCounter("merges_refused_by_pose", st.refused_by_pose);
    ctx.AddCounter("merges_refused_repeated", st.refused_repeated);
    ctx.AddCounter("look_alike_pairs", sum.look_alike_pairs);
    if (without_labels > 0) {
      ctx.SetStatus(std::to_string(without_labels) +
                    " images without a label map skipped");
    }
    ArtifactList out;
    out.items.push_back({"objects", p.dir, true, kObjectsWhat,
                         "objects/BuildLibrary", sum.objects});
    return ctx.Emit(kArtifacts, std::move(out));
  }
};

}  // namespace

Status RegisterBuildLibrary(NodeRegistry& registry) {
  return registry.Register<BuildLibrary>();
}

}  // namespace rir::objects
