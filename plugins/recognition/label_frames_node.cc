// recognition/LabelFrames — every localised test frame labelled (paper
// §5.1-5.2, pipeline/label_frame.h): keyframe warps for the background and
// the movable objects that stayed, object recognition against the library
// for the rest, one vote per pixel.
//
// Inputs:  LOCALIZED (stream, rir.recognition.LocalizedFrame).
// Outputs: LABELLED (stream, rir.recognition.LabelledFrame), for
//          recognition/ConservativePropagation.
// Params:  place (as recognition/Localize's), background (keyframes,
//          render or both: where the unmovable labels come from; the
//          render loads the place's OctoMap), the thresholds of
//          label_frame.h. Parallel: frames are independent once localised.

#include "engine/runtime/node.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/ports.h"
#include "plugins/recognition/recognition_nodes.h"

namespace rir::recognition {
namespace {

struct LabelNodeOptions {
  std::string place;
  LabelFrameOptions label;
};

const ParamBinding<LabelNodeOptions>& Params() {
  static const ParamBinding<LabelNodeOptions> b = [] {
    using O = LabelNodeOptions;
    using L = LabelFrameOptions;
    ParamBinding<O> p;
    p.Bind("place", &O::place, "the place directory (place.yaml)")
        .Path()
        .Required();
    p.BindEnum("background", Field(&O::label, &L::background),
               {{"keyframes", BackgroundSource::kKeyframes},
                {"render", BackgroundSource::kRender},
                {"both", BackgroundSource::kBoth}},
               "unmovable labels from the keyframe warps, the background "
               "model's render (OctoMap), or both");
    p.Bind("render_votes", Field(&O::label, &L::render_votes),
           "votes of the render's label (background render or both)")
        .Range(1, 1000);
    p.Bind("max_keyframes", Field(&O::label, &L::max_keyframes),
           "keyframe images warped per test camera")
        .Range(1, 1000);
    p.Bind("max_relative_depth_diff",
           Field(&O::label, &L::max_relative_depth_diff),
           "warp: largest depth difference, relative to the nearer depth")
        .Range(0.001, 1.0);
    p.Bind("max_color_diff", Field(&O::label, &L::max_color_diff),
           "warp: largest mean absolute BGR difference")
        .Range(0.0, 255.0);
    p.Bind("correct_lighting", Field(&O::label, &L::correct_lighting),
           "warp: match the keyframe's colours to the test light first");
    p.Bind("lighting_window", Field(&O::label, &L::lighting_window),
           "warp: gain window, fraction of the image width")
        .Range(0.01, 1.0);
    p.Bind("recognize_objects", Field(&O::label, &L::recognize_objects),
           "match the rest against the object library");
    p.Bind("min_object_inliers", Field(&O::label, &L::min_object_inliers),
           "RANSAC inliers an object match needs")
        .Range(3, 10000);
    p.Bind("object_votes", Field(&O::label, &L::object_votes),
           "votes of a recognised object's mask pixel")
        .Range(1, 1000);
    p.Bind("box_margin_m", Field(&O::label, &L::box_margin_m),
           "growth of an object's box for its mask")
        .Range(0.0, 0.5)
        .Units("m");
    p.Bind("stay_min_share", Field(&O::label, &L::stay_min_share),
           "share of the frame the warps label with a recognised object at "
           "its training place that says it stayed")
        .Range(0.0, 1.0);
    p.Bind("stay_max_moved_m", Field(&O::label, &L::stay_max_moved_m),
           "largest recognised motion of an object that stayed; more is "
           "dropped as a wrong match")
        .Range(0.0, 100.0)
        .Units("m");
    p.Bind("model_free_space", Field(&O::label, &L::model_free_space),
           "unlabelled pixels in the background model's known-free space "
           "are new or moved objects (background render or both)");
    p.Bind("free_margin_voxels", Field(&O::label, &L::free_margin_voxels),
           "known free: the point's voxel and this many around it, per axis, "
           "carved in training and none occupied")
        .Range(0, 5);
    p.Bind("free_step_px", Field(&O::label, &L::free_step_px),
           "one free-space query per block of this size")
        .Range(1, 16)
        .Units("px");
    return p;
  }();
  return b;
}

class LabelFrames : public Node {
 public:
  static constexpr StreamIn<LocalizedFrame> kLocalized{
      "LOCALIZED", "localised test frames (recognition/Localize)"};
  static constexpr StreamOut<LabelledFrame> kLabelled{
      "LABELLED", "the frame with its labels, recognised objects and times"};

  static NodeContract Contract() {
    NodeContract c("recognition/LabelFrames",
                   "Background subtraction, objects that stayed and object "
                   "recognition, one vote per pixel (paper 5.1-5.2).");
    c.Input(kLocalized).Output(kLabelled);
    Params().AddTo(&c.params);
    c.concurrency = Concurrency::kParallel;
    return c;
  }

  Status Open(NodeContext& ctx) override {
    o_ = Params().Apply(ctx.params());
    StatusOr<std::shared_ptr<const TestPlace>> place =
        SharedTestPlace(o_.place);
    if (!place.ok()) return place.status().WithContext("param place");
    place_ = *place;
    if (o_.label.background != BackgroundSource::kKeyframes) {
      StatusOr<std::shared_ptr<const PlaceBackground>> bg =
          SharedPlaceBackground(o_.place);
      if (!bg.ok()) return bg.status().WithContext("param background");
      background_ = *bg;
    }
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const LocalizedFrame* in, ctx.Input(kLocalized));
    LabelledFrame out;
    RIR_ASSIGN_OR_RETURN(
        out.labelling,
        LabelFrame(*place_, in->frame.images, in->features,
                   in->localization.world_from_base, o_.label,
                   background_ ? background_->renderer.get() : nullptr));
    out.localized = *in;  // shares the images' pixels
    ctx.AddCounter("objects_recognized",
                   static_cast<double>(out.labelling.objects.size()));
    ctx.AddCounter("objects_contradicted",
                   static_cast<double>(out.labelling.contradicted_objects));
    ctx.AddCounter("free_space_pixels",
                   static_cast<double>(out.labelling.free_pixels));
    ctx.AddCounter("model_free_space_pixels",
                   static_cast<double>(out.labelling.model_free_pixels));
    return ctx.Emit(kLabelled, std::move(out));
  }

 private:
  LabelNodeOptions o_;
  std::shared_ptr<const TestPlace> place_;
  std::shared_ptr<const PlaceBackground> background_;  // when rendered
};

}  // namespace

Status RegisterLabelFrames(NodeRegistry& registry) {
  return registry.Register<LabelFrames>();
}

}  // namespace rir::recognition
