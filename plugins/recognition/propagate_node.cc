// recognition/ConservativePropagation — the labels of every test frame
// shrunk and grown back conservatively (paper §5.3,
// pipeline/conservative_propagation.h), then encoded for WriteTestRun.
//
// Inputs:  LABELLED (stream, rir.recognition.LabelledFrame).
// Outputs: RESULTS (stream, rir.recognition.TestFrameResult).
// Params:  place (as recognition/Localize's), enabled (false passes the
//          votes' labels through: the paper's "bg+fgwarp+SIFT" column), the
//          thresholds of conservative_propagation.h, min_request_area
//          (unexplained_regions.h). Parallel.
//
// After propagation, each view's large unexplained regions are found
// (unexplained_regions.h); a frame with any is an annotation request, and
// its views' colour images go along for WriteTestRun's task bundle.
//
// A movable instance's box is posed where recognition found it in this
// frame, else where training saw it (an object that stayed).

#include <algorithm>
#include <chrono>

#include "engine/runtime/node.h"
#include "engine/runtime/param_binding.h"
#include "engine/runtime/ports.h"
#include "engine/vision/io/image_io.h"
#include "plugins/recognition/recognition_nodes.h"

namespace rir::recognition {
namespace {

struct PropagateNodeOptions {
  std::string place;
  bool enabled = true;
  PropagationOptions propagation;
  RegionOptions regions;
};

const ParamBinding<PropagateNodeOptions>& Params() {
  static const ParamBinding<PropagateNodeOptions> b = [] {
    using O = PropagateNodeOptions;
    using P = PropagationOptions;
    ParamBinding<O> p;
    p.Bind("place", &O::place, "the place directory (place.yaml)")
        .Path()
        .Required();
    p.Bind("enabled", &O::enabled,
           "propagate; false passes the votes' labels through");
    p.Bind("erosion_radius_px", Field(&O::propagation, &P::erosion_radius_px),
           "shrinking disk's radius at 640 px width (scaled with the width)")
        .Range(0.0, 50.0)
        .Units("px");
    p.Bind("min_color_share", Field(&O::propagation, &P::min_color_share),
           "share of an instance's pixels a colour needs to be possible")
        .Range(0.0, 1.0);
    p.Bind("min_normal_share", Field(&O::propagation, &P::min_normal_share),
           "share of an instance's pixels a normal needs to be possible")
        .Range(0.0, 1.0);
    p.Bind("box_margin_m", Field(&O::propagation, &P::box_margin_m),
           "growth of a movable instance's posed box")
        .Range(0.0, 0.5)
        .Units("m");
    p.Bind("max_color_step", Field(&O::propagation, &P::max_color_step),
           "largest mean absolute BGR step between neighbours")
        .Range(0.1, 255.0);
    p.Bind("max_normal_step_deg",
           Field(&O::propagation, &P::max_normal_step_deg),
           "largest normal angle between neighbours")
        .Range(0.1, 180.0)
        .Units("deg");
    p.Bind("max_depth_step", Field(&O::propagation, &P::max_depth_step),
           "largest relative depth step between neighbours")
        .Range(0.0001, 1.0);
    p.Bind("min_request_area",
           Field(&O::regions, &RegionOptions::min_area_fraction),
           "smallest unexplained region that makes an annotation request, "
           "as a fraction of the image")
        .Range(0.0001, 1.0);
    p.Bind("min_request_free_share",
           Field(&O::regions, &RegionOptions::min_free_share),
           "share of a region in known-free space that makes it a request "
           "(0: every large unexplained region)")
        .Range(0.0, 1.0);
    return p;
  }();
  return b;
}

class ConservativePropagation : public Node {
 public:
  static constexpr StreamIn<LabelledFrame> kLabelled{
      "LABELLED", "labelled test frames (recognition/LabelFrames)"};
  static constexpr StreamOut<TestFrameResult> kResults{
      "RESULTS", "final labels, recognised objects and stage times per frame"};

  static NodeContract Contract() {
    NodeContract c("recognition/ConservativePropagation",
                   "Shrinks the labels and grows them back along colour, "
                   "normal and depth within each object's possible pixels "
                   "(paper 5.3).");
    c.Input(kLabelled).Output(kResults);
    Params().AddTo(&c.params);
    c.concurrency = Concurrency::kParallel;
    return c;
  }

  Status Open(NodeContext& ctx) override {
    o_ = Params().Apply(ctx.params());
    RIR_RETURN_IF_ERROR(o_.propagation.Check());
    StatusOr<std::shared_ptr<const TestPlace>> place =
        SharedTestPlace(o_.place);
    if (!place.ok()) return place.status().WithContext("param place");
    place_ = *place;
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const LabelledFrame* in, ctx.Input(kLabelled));
    const LocalizedFrame& f = in->localized;
    const FrameLabelling& l = in->labelling;
    TestFrameResult r;
    r.tick = f.frame.tick;
    r.timestamp_s = f.frame.timestamp_s;
    r.predicted = f.predicted;
    r.localization = f.localization;
    if (!f.frame.world_from_camera.empty() && f.frame.world_from_camera[0]) {
      r.truth_world_from_camera0 = f.frame.world_from_camera[0];
    }
    const auto start = std::chrono::steady_clock::now();
    const PropagationPriors priors = Priors(l.objects);
    const Rig& rig = place_->rig;
    for (size_t c = 0; c < l.labels.size(); ++c) {
      cv::Mat labels = l.labels[c];
      if (o_.enabled) {
        const Camera& cam = rig.cameras[c];
        StatusOr<cv::Mat> grown = PropagateConservatively(
            cam, f.localization.world_from_base * cam.base_from_camera,
            f.frame.images[c], l.labels[c], l.free_space[c], priors,
            o_.propagation, &r.propagation);
        if (!grown.ok()) {
          return grown.status().WithContext("tick " + std::to_string(r.tick) +
                                            " camera " + cam.name);
        }
        labels = *std::move(grown);
      }
      r.final_unlabelled_pixels += Unlabelled(labels, f.frame.images[c].depth);
      RegionOptions ro = o_.regions;
      ro.opening_radius_px = ErosionRadiusPx(o_.propagation, 640);
      std::vector<UnexplainedRegion> regions =
          FindUnexplainedRegions(labels, f.frame.images[c].depth,
                                 l.free_space[c], static_cast<int>(c), ro);
      const bool requests =
          std::any_of(regions.begin(), regions.end(),
                      [](const UnexplainedRegion& g) { return g.request; });
      r.request_color.push_back(requests ? f.frame.images[c].color : cv::Mat());
      for (UnexplainedRegion& region : regions) {
        r.regions.push_back(std::move(region));
      }
      RIR_ASSIGN_OR_RETURN(
          std::string png,
          EncodeLabelPng(labels, "tick " + std::to_string(r.tick) + " camera " +
                                     std::to_string(c)));
      r.label_png.push_back(std::move(png));
    }
    const auto done = std::chrono::steady_clock::now();
    r.propagate_s = std::chrono::duration<double>(done - start).count();
    r.done_s = std::chrono::duration<double>(done.time_since_epoch()).count();
    r.objects = l.objects;
    r.background_pixels = l.background_pixels;
    r.stayed_pixels = l.stayed_pixels;
    r.object_pixels = l.object_pixels;
    r.unlabelled_pixels = l.unlabelled_pixels;
    r.features_s = f.features_s;
    r.localize_s = f.localize_s;
    r.warp_s = l.warp_s;
    r.objects_s = l.objects_s;
    ctx.AddCounter("grown_pixels",
                   static_cast<double>(r.propagation.grown_pixels));
    ctx.AddCounter(
        "request_frames",
        std::any_of(r.regions.begin(), r.regions.end(),
                    [](const UnexplainedRegion& g) { return g.request; })
            ? 1.0
            : 0.0);
    return ctx.Emit(kResults, std::move(r));
  }

 private:
  // Posed boxes of the place's movable objects (recognised now, else as
  // in training) and the unmovable ids.
  PropagationPriors Priors(
      const std::vector<RecognizedObject>& recognised) const {
    PropagationPriors p;
    for (const ObjectModel& m : place_->library.objects) {
      if (!(m.box.size_m.array() > 0).all()) continue;
      p.boxes[m.id] = PosedBox{m.box.world_from_object, m.box.size_m};
    }
    for (const RecognizedObject& r : recognised) {
      auto it = p.boxes.find(r.id);
      if (it != p.boxes.end())
        it->second.world_from_object = r.world_from_object;
    }
    for (const auto& [id, info] : place_->instances.instances) {
      if (!info.movable) p.unmovable.insert(id);
    }
    return p;
  }

  static int64_t Unlabelled(const cv::Mat& labels, const cv::Mat& depth) {
    int64_t n = 0;
    for (int v = 0; v < labels.rows; ++v) {
      const int32_t* id = labels.ptr<int32_t>(v);
      const float* d = depth.ptr<float>(v);
      for (int u = 0; u < labels.cols; ++u) n += id[u] == 0 && d[u] > 0.0f;
    }
    return n;
  }

  PropagateNodeOptions o_;
  std::shared_ptr<const TestPlace> place_;
};

}  // namespace

Status RegisterConservativePropagation(NodeRegistry& registry) {
  return registry.Register<ConservativePropagation>();
}

}  // namespace rir::recognition
