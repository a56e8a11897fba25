// place/SelectKeyframes — the rig frames of the training sequence that
// together see the place's surface, written as PLACE/keyframes/ (design §1
// step 6; engine/vision/place/keyframes.h has the algorithm and format).
//
// Inputs:  SEQUENCE, RIG, TRAJECTORY (side, frame_views.h) the training
//          frames and their (SfM) poses; frames without a pose are
//          unplaced and never keyframes
//          LABELS (side, optional) rir.Artifacts of kinds labels and
//          instances (annotation/PropagateLabels' ARTIFACTS): the label maps
//          stored with each keyframe image (an image without a map is
//          stored without, counted as images_without_labels); unconnected:
//          the frames' ground-truth labels (simulator, datasets)
// Outputs: ARTIFACTS (side) rir.Artifacts: kind keyframes (dir, count =
//          keyframes), once the folder is complete
// Params:  dir (path, required) the keyframe folder (PLACE/keyframes); an
//          earlier keyframe folder there is replaced, any other non-empty
//          folder refused
//          coverage_target (0..1, default 0.995), max_keyframes (default 0
//          = no limit), voxel_size_m (m, default 0.02), min_points,
//          pixel_stride, max_depth_diff_m, max_relative_depth_diff: see
//          keyframes.h
//
// Example:
//   - name: keyframes
//     type: place/SelectKeyframes
//     inputs: {SEQUENCE: sequence, RIG: rig, TRAJECTORY: world_from_base,
//              LABELS: label_files}
//     outputs: {ARTIFACTS: keyframe_files}
//     params: {dir: "${output}/keyframes"}

#include <algorithm>
#include <filesystem>
#include <optional>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/param_binding.h"
#include "engine/vision/io/artifacts.h"
#include "engine/vision/io/frame_views.h"
#include "engine/vision/place/keyframes.h"
#include "engine/vision/place/place_labels.h"

namespace rir::place {
namespace {

struct SelectKeyframesOptions {
  std::string dir;
  KeyframeSelectionOptions selection;
};

const ParamBinding<SelectKeyframesOptions>& SelectKeyframesParams() {
  static const ParamBinding<SelectKeyframesOptions> b = [] {
    using O = SelectKeyframesOptions;
    using S = KeyframeSelectionOptions;
    using V = VisibilityOptions;
    ParamBinding<O> p;
    p.Bind("dir", &O::dir, "the keyframe folder (PLACE/keyframes)")
        .Required()
        .OutputFolder();
    p.Bind("coverage_target", Field(&O::selection, &S::coverage_target),
           "stop once this share of the coverable surface is covered")
        .Range(1e-6, 1.0);
    p.Bind("max_keyframes", Field(&O::selection, &S::max_keyframes),
           "stop after this many keyframes; 0: no limit")
        .Range(0, 65535);
    p.Bind("voxel_size_m", Field(&O::selection, &S::voxel_size_m),
           "surface voxel size of the coverage count")
        .Range(1e-3, 10.0)
        .Units("m");
    p.Bind("min_points", Field(&O::selection, &S::min_points),
           "points a surface voxel holds at least")
        .Range(1, 255);
    p.Bind("pixel_stride", Field(&O::selection, &S::pixel_stride),
           "back-project every n-th pixel per axis (surface pass)")
        .Range(1, 64)
        .Units("px");
    p.Bind("max_depth_diff_m",
           Field(&O::selection, &S::visibility, &V::max_depth_diff_m),
           "seen: image and voxel depth agree within this")
        .Range(0.0, 10.0)
        .Units("m");
    p.Bind("max_relative_depth_diff",
           Field(&O::selection, &S::visibility, &V::max_relative_depth_diff),
           "seen: or within this fraction of the depth")
        .Range(0.0, 1.0);
    return p;
  }();
  return b;
}

class SelectKeyframes : public Node {
 public:
  static constexpr SideIn<ArtifactList> kLabels{
      "LABELS",
      "records of the propagated label maps and instances; unconnected: "
      "ground-truth labels",
      kOptionalPort};
  static constexpr SideOut<ArtifactList> kArtifacts{
      "ARTIFACTS", "the keyframe folder's record, once written"};

  static NodeContract Contract() {
    NodeContract c("place/SelectKeyframes",
                   "Fewest rig frames covering the surface, as keyframes/.");
    AddViewPorts(c);
    c.Input(kLabels.Spec().Artifacts({"labels", "instances"}));
    c.Output(kArtifacts.Spec().Artifacts({"keyframes"}));
    SelectKeyframesParams().AddTo(&c.params);
    return c;
  }

  Status Process(NodeContext& ctx) override {
    const SelectKeyframesOptions p =
        SelectKeyframesParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(FrameViews views, CollectViews(ctx));
    // Keyframes are what testing localises against: a frame whose pose
    // is interpolated across a gap may be off by a whole turn when the rig
    // turned on the spot, so only frames with their own pose are
    // candidates.
    const size_t before = views.views.size();
    views.views.erase(std::remove_if(views.views.begin(), views.views.end(),
                                     [](const View& v) { return v.interpolated; }),
                      views.views.end());
    ctx.AddCounter("interpolated_views_left_out",
                   static_cast<double>(before - views.views.size()));
    RIR_ASSIGN_OR_RETURN(std::optional<PlaceLabels> labels,
                         OpenLabelsInput(ctx, kLabels, views.camera_names));
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(p.dir + "/rig.yaml", ec) &&
        !fs::exists(p.dir + "/keyframes.yaml", ec)) {
      return InvalidArgumentError(
          "dir " + p.dir +
          " holds a rig sequence that is not a keyframe folder; refusing to "
          "replace it");
    }
    RIR_ASSIGN_OR_RETURN(KeyframeSelection selection,
                         ::rir::SelectKeyframes(views, p.selection));
    RIR_ASSIGN_OR_RETURN(
        KeyframeWriteStats stats,
        WriteKeyframes(p.dir, views, selection, labels ? &*labels : nullptr,
                       p.selection, "place/SelectKeyframes",
                       /*overwrite=*/true));
    const auto count = static_cast<int64_t>(selection.frames.size());
    ctx.AddCounter("keyframes", static_cast<double>(count));
    ctx.AddCounter("candidate_frames",
                   static_cast<double>(selection.candidate_frames));
    ctx.AddCounter("surface_voxels",
                   static_cast<double>(selection.surface_voxels));
    ctx.AddCounter("coverage", selection.coverage());
    ctx.AddCounter("images_without_labels",
                   static_cast<double>(stats.images - stats.labelled_images));
    ctx.SetStatus(std::to_string(count) + " keyframes of " +
                  std::to_string(selection.candidate_frames) +
                  " frames cover " +
                  std::to_string(selection.coverage() * 100.0).substr(0, 5) +
                  " % of the surface");
    ArtifactList files;
    files.items.push_back(
        {"keyframes", p.dir, true,
         "keyframe rig frames: rig sequence (PNG colour, depth, labels; "
         "groundtruth.txt = SfM world_from_base) + keyframes.yaml",
         "place/SelectKeyframes", count});
    return ctx.Emit(kArtifacts, std::move(files));
  }
};

}  // namespace

Status RegisterSelectKeyframes(NodeRegistry& registry) {
  return registry.Register<SelectKeyframes>();
}

}  // namespace rir::place
