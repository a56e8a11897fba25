// annotation/PropagateLabels — warps the annotated labels into every
// training image (paper §4.4, "Label propagation").
//
// Inputs:  SEQUENCE (side) rir.FrameSequence, a source's frames, read one
//          at a time (frame_views.h)
//          RIG (side) rir.Rig
//          TRAJECTORY (side, optional) world_from_base; unconnected: the
//          frames' ground-truth poses
//          LABELS (side) rir.LabelMapSet: annotated images in global ids
//          (AssociateInstances' LABELS)
// Outputs: PROPAGATED (side) rir.LabelMapSet: one label map per image and
//          the instance table of LABELS; with `output_dir` set only the
//          instance table (the maps are on disk)
//          ARTIFACTS (side) rir.Artifacts: with `output_dir`, the records
//          of DIR/labels (kind labels, count = maps written) and
//          DIR/instances.yaml (kind instances), once every file is
//          written; empty without `output_dir`
// Params (defaults: the options struct below and the README's table):
//          max_relative_depth_diff |d_warped - d| / d
//          max_color_diff (0..255) mean absolute BGR difference
//          min_votes agreeing votes a label needs
//          include_annotated (bool) also output the annotated images (their
//                     own labels); false: only the others
//          max_source_distance_m (m) only warp from annotated images whose
//                     camera is this close; 0: any
//          transfer (lookup | splat) how a source's labels
//                     reach the target: `lookup` looks each target pixel's
//                     3D point up in the source (label_lookup.h); `splat`
//                     forward-warps the source (warp.h; kept
//                     for the ablation: it loses votes on slanted surfaces)
//          output_dir (path) write DIR/labels/<camera>/
//                     NNNNNN.png as each map is made, and DIR/instances.yaml;
//                     DIR/place.yaml is removed first (the maps it counts
//                     change), and label maps NNNNNN.png of an earlier run
//                     there are removed at the end (their ids belong to
//                     another instance table; other files stay); a folder
//                     that is a rig sequence (frames.txt or rig.yaml) is
//                     refused, its labels/ being ground truth
//          Frames without a TRAJECTORY pose are skipped (frame_views.h):
//          they get no map; LABELS of such frames are skipped and counted
//          (skipped_unplaced_images).
// Per target image and annotated source image, a target pixel gets a vote
// for the source's label when the target has valid depth there, the
// source's depth agrees with it (occlusion, moved objects) and so does the
// colour: with `transfer: lookup` the target pixel's point is looked up in
// the source (LookUpLabels); with `splat` the source's depth, colour and
// labels are forward-warped (WarpView) and compared. The label with most
// votes wins; a tie between two labels, or fewer than
// min_votes, leaves the pixel unlabelled (0): precision before recall.
// Memory: the annotated images (depth, colour, labels) plus one target
// image; with `output_dir` it does not grow with the number of frames.
//
// Example:
//   - name: propagate
//     type: annotation/PropagateLabels
//     inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base,
//              LABELS: annotated}
//     outputs: {ARTIFACTS: label_files}
//     params: {output_dir: "${output}"}

#include <cstdlib>
#include <filesystem>
#include <set>

#include "engine/runtime/param_binding.h"
#include "engine/vision/geometry/surface_normals.h"
#include "engine/vision/geometry/warp.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/instance_io.h"
#include "engine/vision/labels/label_lookup.h"
#include "engine/vision/labels/label_vote_params.h"
#include "engine/vision/place/label_map_writer.h"
#include "plugins/annotation/annotation_nodes.h"

namespace rir::annotation {
namespace {

// The node's params (the defaults are the fields' initial values).
struct PropagateLabelsOptions {
  LookupOptions lookup;
  int min_votes = 1;
  bool include_annotated = true;
  double max_source_distance_m = 0.0;
  std::string transfer = "lookup";
  std::string output_dir;
};

const ParamBinding<PropagateLabelsOptions>& PropagateLabelsParams() {
  static const ParamBinding<PropagateLabelsOptions> b = [] {
    using O = PropagateLabelsOptions;
    ParamBinding<O> p;
    BindLabelVoteParams(p, &O::lookup, &O::min_votes);
    p.Bind("include_annotated", &O::include_annotated,
           "also output the annotated images");
    p.Bind("max_source_distance_m", &O::max_source_distance_m,
           "only annotated cameras this close; 0: any")
        .Range(0.0, 1e6)
        .Units("m");
    p.Bind("transfer", &O::transfer,
           "lookup: target points looked up in the source; splat: forward "
           "warp of the source (ablation)")
        .Choices({"lookup", "splat"});
    p.Bind("output_dir", &O::output_dir,
           "write labels/<camera>/NNNNNN.png + instances.yaml here as the "
           "maps are made, instead of keeping them")
        .OutputFolder();
    return p;
  }();
  return b;
}

class PropagateLabels : public Node {
 public:
  static constexpr SideIn<LabelMapSet> kLabels{"LABELS",
                                               "annotated images, global ids"};
  static constexpr SideOut<LabelMapSet> kPropagated{"PROPAGATED",
                                                    "a label map per image"};
  static constexpr SideOut<ArtifactList> kArtifacts{
      "ARTIFACTS", "with output_dir: labels/ and instances.yaml, once written"};

  static NodeContract Contract() {
    NodeContract c("annotation/PropagateLabels",
                   "Warps annotated labels into every image by voting.");
    AddViewPorts(c);
    c.Input(kLabels);
    c.Output(kPropagated);
    c.Output(kArtifacts.Spec().Artifacts({"labels", "instances"}));
    PropagateLabelsParams().AddTo(&c.params);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const PropagateLabelsOptions p =
        PropagateLabelsParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(FrameViews views, CollectViews(ctx));
    RIR_ASSIGN_OR_RETURN(const LabelMapSet* annotated, ctx.Input(kLabels));
    std::vector<const View*> sources;
    // Copies of the annotated images only: holding their whole rig frames
    // would keep the other cameras' images too.
    std::vector<RgbdImage> source_images;
    std::vector<ImageKey> skipped;  // annotated, but the frame is unplaced
    for (const auto& [key, ids] : annotated->ids) {
      const View* v = views.Find(key);
      if (v == nullptr && views.IsUnplaced(key.tick)) {
        skipped.push_back(key);
        continue;
      }
      if (v == nullptr) {
        return InvalidArgumentError("LABELS: image " +
                                    ImageKeyName(key, views.camera_names) +
                                    " is not among the frames");
      }
      RIR_ASSIGN_OR_RETURN(ViewImages images, views.Load(*v));
      if (ids.size() != images.image->depth.size() || ids.type() != CV_32SC1) {
        return InvalidArgumentError(
            "LABELS: " + ImageKeyName(key, views.camera_names) +
            ": label map is not CV_32SC1 of the image's size");
      }
      sources.push_back(v);
      source_images.push_back(*images.image);
    }
    ReportSkippedImages(ctx, "LABELS", skipped, views);
    std::optional<LabelMapWriter> writer;
    if (!p.output_dir.empty()) {
      RIR_ASSIGN_OR_RETURN(
          writer,
          LabelMapWriter::Open(p.output_dir, views.camera_names,
                               "annotation/PropagateLabels", "output_dir"));
    }
    const double max_depth = p.lookup.max_relative_depth_diff;
    const int min_votes = p.min_votes;
    const double max_dist = p.max_source_distance_m;
    LabelMapSet out;
    out.camera_names = views.camera_names;
    out.instances = annotated->instances;
    const bool lookup = p.transfer == "lookup";
    const LookupOptions& lookup_options = p.lookup;
    WarpResult warped;  // splat's scratch
    int64_t labelled = 0;
    for (const View& target : views.views) {
      auto own = annotated->ids.find(target.key);
      if (own != annotated->ids.end()) {
        if (p.include_annotated) {
          RIR_RETURN_IF_ERROR(Keep(target.key, own->second, writer, &out));
        }
        continue;
      }
      RIR_ASSIGN_OR_RETURN(ViewImages images, views.Load(target));
      const cv::Mat& depth = images.image->depth;
      const cv::Mat& color = images.image->color;
      // The facing test's normals once per target, not per source.
      const cv::Mat normals = SurfaceNormals(*target.camera, depth);
      std::vector<cv::Mat> votes;
      for (size_t s = 0; s < sources.size(); ++s) {
        const View* source = sources[s];
        if (max_dist > 0.0 && (source->world_from_camera.translation -
                               target.world_from_camera.translation)
                                      .norm() > max_dist) {
          continue;
        }
        const LookupView from{source->camera, source->world_from_camera,
                              source_images[s].depth, source_images[s].color,
                              annotated->ids.at(source->key)};
        const LookupView to{target.camera, target.world_from_camera,
                            depth,         color,
                            cv::Mat(),     normals};
        cv::Mat vote;
        StatusOr<int64_t> n =
            lookup ? LookUpLabels(from, to, lookup_options, &vote)
                   : SplatLabels(from, to, lookup_options, &warped, &vote);
        if (!n.ok()) {
          return n.status().WithContext(
              "from " + ImageKeyName(source->key, views.camera_names) +
              " into " + ImageKeyName(target.key, views.camera_names));
        }
        if (*n > 0) votes.push_back(vote);
      }
      cv::Mat result;
      labelled += MajorityVote(votes, min_votes, depth.size(), &result);
      RIR_RETURN_IF_ERROR(Keep(target.key, result, writer, &out));
    }
    ctx.AddCounter("images", static_cast<double>(kept_));
    ctx.AddCounter("labelled_pixels", static_cast<double>(labelled));
    ArtifactList files;
    if (writer) {
      int64_t stale = 0;
      RIR_ASSIGN_OR_RETURN(files, writer->Finish(out.instances, &stale));
      ctx.AddCounter("stale_maps_removed", static_cast<double>(stale));
    }
    RIR_RETURN_IF_ERROR(ctx.Emit(kArtifacts, std::move(files)));
    return ctx.Emit(kPropagated, std::move(out));
  }

 private:
  // Writes the map with `writer` when there is one, else keeps it in `out`.
  Status Keep(const ImageKey& key, const cv::Mat& ids,
              std::optional<LabelMapWriter>& writer, LabelMapSet* out) {
    ++kept_;
    if (writer) return writer->Write(key, ids);
    out->ids[key] = ids;
    return Status::Ok();
  }

  int64_t kept_ = 0;
};

}  // namespace

Status RegisterPropagateLabels(NodeRegistry& registry) {
  return registry.Register<PropagateLabels>();
}

}  // namespace rir::annotation
