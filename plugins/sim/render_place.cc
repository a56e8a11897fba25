// sim/RenderPlace — renders a simulated place on the fly, one rig frame per
// tick, with full ground truth (so the large places need no disk).
//
// Inputs:  none.
// Outputs: FRAMES (stream, rir.RigFrame): one image per camera of the TRUE
//          rig, world_from_base, world_from_camera and instance label maps.
//          RIG (side, rir.Rig): the NOMINAL rig, what the robot believes and
//          what SfM starts from (rig.yaml of `rir sim`).
//          TRUE_RIG (side, rir.Rig): the perturbed rig that renders the
//          images (rig_groundtruth.yaml of `rir sim`).
//          TRUTH (side, rir.Trajectory): ground-truth world_from_base of
//          every frame FRAMES will carry, with the same timestamps (after
//          stride and max_frames; groundtruth.txt of `rir sim`). Known from
//          the path before anything is rendered, so all three side outputs
//          are set in Open and a graph can write the truth next to an SfM
//          run without keeping images (graphs/train_sfm_sim.yaml).
// Params: the binding below (`rir describe sim/RenderPlace` prints them).
//
// Example:
//   - name: frames
//     type: sim/RenderPlace
//     outputs: {FRAMES: rig_frames, RIG: rig, TRUTH: truth}
//     params: {place: kitchen, phase: test, stride: 10}

#include "plugins/sim/render_place.h"

#include "engine/runtime/node.h"
#include "plugins/sim/simulator.h"

namespace rir::sim {
namespace {

struct RenderPlaceOptions {
  // Built-in place name or place file (ResolvePlacePath).
  std::string place = "demo";
  std::string variant;  // test_variants entry; "" = test_changes
  SimOptions sim;
  std::string resolution = "640x480";  // WIDTHxHEIGHT, into sim.rig
  bool noise = true;                   // false: SensorOptions::Ideal()
  int64_t max_frames = 0;              // 0: all
};

const ParamBinding<RenderPlaceOptions>& RenderPlaceParams() {
  static const ParamBinding<RenderPlaceOptions> b = [] {
    using O = RenderPlaceOptions;
    ParamBinding<O> p;
    p.Bind("place", &O::place,
           "built-in place (demo, kitchen, office, tea_area, meeting_place) "
           "or a place file");
    p.Bind("variant", &O::variant,
           "test phase: the place file's test_variants entry (e.g. mild); "
           "empty: its test_changes");
    p.BindEnum("phase", Field(&O::sim, &SimOptions::phase),
               {{"train", Phase::kTrain}, {"test", Phase::kTest}},
               "scan to render");
    p.Bind("seed", Field(&O::sim, &SimOptions::seed),
           "seed of the rig perturbation and sensor noise");
    p.Bind("stride", Field(&O::sim, &SimOptions::stride),
           "keep every stride-th frame of the path")
        .Min(1)
        .Units("frames");
    p.Bind("resolution", &O::resolution, "image size WIDTHxHEIGHT");
    p.Bind("noise", &O::noise, "apply the Kinect/Xtion sensor model");
    p.Bind("threads", Field(&O::sim, &SimOptions::threads),
           "cameras of one frame rendered in parallel")
        .Range(1, 64);
    p.Bind("max_frames", &O::max_frames,
           "stop after this many frames (0 = all)")
        .Min(0);
    return p;
  }();
  return b;
}

class RenderPlace : public Node {
 public:
  static constexpr StreamOut<RigFrame> kFrames{
      "FRAMES", "rig frames with GT poses and labels"};
  static constexpr SideOut<Rig> kRig{
      "RIG", "nominal rig (rig.yaml of rir sim), what SfM starts from"};
  static constexpr SideOut<Rig> kTrueRig{
      "TRUE_RIG",
      "perturbed rig that rendered the images (rig_groundtruth.yaml)"};
  static constexpr SideOut<Trajectory> kTruth{
      "TRUTH",
      "ground-truth world_from_base of every emitted frame (groundtruth.txt)"};

  static NodeContract Contract() {
    NodeContract c("sim/RenderPlace",
                   "Renders a simulated place's rig frames with ground truth.");
    c.Output(kFrames).Output(kRig).Output(kTrueRig).Output(kTruth);
    RenderPlaceParams().AddTo(&c.params);
    return c;
  }

  Status Open(NodeContext& ctx) override {
    RenderPlaceOptions o = RenderPlaceParams().Apply(ctx.params());
    RIR_ASSIGN_OR_RETURN(const std::string path, ResolvePlacePath(o.place));
    RIR_ASSIGN_OR_RETURN(const Place place, LoadPlace(path, o.variant));
    SimOptions& opt = o.sim;
    RIR_RETURN_IF_ERROR(
        ParseResolution(o.resolution, &opt.rig.width, &opt.rig.height)
            .WithContext("param resolution"));
    if (!o.noise) opt.sensor = SensorOptions::Ideal();
    RIR_ASSIGN_OR_RETURN(sim_, Simulator::Create(place, opt));
    frames_ = sim_->NumFrames();
    if (o.max_frames > 0) frames_ = std::min<int64_t>(frames_, o.max_frames);
    ctx.SetExpectedTicks(frames_);
    // Side values must be set in Open to reach stream nodes (scheduler.h).
    RIR_RETURN_IF_ERROR(ctx.Emit(kRig, sim_->nominal_rig()));
    RIR_RETURN_IF_ERROR(ctx.Emit(kTrueRig, sim_->true_rig()));
    Trajectory truth;
    truth.entries.reserve(static_cast<size_t>(frames_));
    for (int64_t t = 0; t < frames_; ++t) {
      truth.entries.push_back({sim_->Timestamp(t), sim_->WorldFromBase(t)});
    }
    return ctx.Emit(kTruth, std::move(truth));
  }

  Status Process(NodeContext& ctx) override {
    const int64_t tick = ctx.tick();
    if (tick >= frames_) return Status::Stop();
    RIR_ASSIGN_OR_RETURN(RigFrame frame, sim_->RenderFrame(tick));
    const double stamp = frame.timestamp_s;
    return ctx.EmitAt(kFrames, std::move(frame), tick, stamp);
  }

 private:
  std::unique_ptr<Simulator> sim_;
  int64_t frames_ = 0;
};

}  // namespace

Status RegisterRenderPlace(NodeRegistry& registry) {
  return registry.Register<RenderPlace>();
}

}  // namespace rir::sim
