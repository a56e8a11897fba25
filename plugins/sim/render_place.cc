// sim/RenderPlace — renders a simulated place on the fly, one rig frame per
// tick, with full ground truth (so the large places need no disk).
//
// Inputs:  none.
// Outputs: FRAMES (stream, rir.RigFrame): one image per camera of the TRUE
//          rig, world_from_base, world_from_camera and instance label maps.
// Params:  place      (string)  built-in place name or place file
//          phase      (enum train|test, default train)
//          seed       (int, default 1) rig perturbation and sensor noise
//          stride     (int, frames, >= 1, default 1) keep every k-th frame
//          resolution (string WxH, default 640x480)
//          noise      (bool, default true) sensor model on/off
//          threads    (int, >= 1, default 1) cameras rendered in parallel
//          max_frames (int, default 0 = all) stop after this many frames
//
// Example:
//   - name: frames
//     type: sim/RenderPlace
//     outputs: {FRAMES: rig_frames}
//     params: {place: kitchen, phase: test, stride: 10}

#include "plugins/sim/render_place.h"

#include "engine/runtime/node.h"
#include "plugins/sim/simulator.h"

namespace rir::sim {
namespace {

class RenderPlace : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("sim/RenderPlace",
                   "Renders a simulated place's rig frames with ground truth.");
    c.Output(StreamPort<RigFrame>("FRAMES", "rig frames with GT poses and labels"));
    c.params.String("place", "demo", "built-in place (demo, kitchen, office, "
                                     "tea_area, meeting_place) or a place file");
    c.params.Enum("phase", "train", {"train", "test"}, "scan to render");
    c.params.Int("seed", 1, "seed of the rig perturbation and sensor noise").Min(0);
    c.params.Int("stride", 1, "keep every stride-th frame of the path")
        .Min(1).Units("frames");
    c.params.String("resolution", "640x480", "image size WIDTHxHEIGHT");
    c.params.Bool("noise", true, "apply the Kinect/Xtion sensor model");
    c.params.Int("threads", 1, "cameras of one frame rendered in parallel").Range(1, 64);
    c.params.Int("max_frames", 0, "stop after this many frames (0 = all)").Min(0);
    return c;
  }

  Status Open(NodeContext& ctx) override {
    const Params& p = ctx.params();
    RIR_ASSIGN_OR_RETURN(const std::string path, ResolvePlacePath(p.GetString("place")));
    RIR_ASSIGN_OR_RETURN(const Place place, LoadPlace(path));
    SimOptions opt;
    opt.phase = p.GetString("phase") == "test" ? Phase::kTest : Phase::kTrain;
    opt.seed = static_cast<uint32_t>(p.GetInt("seed"));
    opt.stride = static_cast<int>(p.GetInt("stride"));
    opt.threads = static_cast<int>(p.GetInt("threads"));
    RIR_RETURN_IF_ERROR(ParseResolution(p.GetString("resolution"), &opt.rig.width,
                                        &opt.rig.height)
                            .WithContext("param resolution"));
    if (!p.GetBool("noise")) opt.sensor = SensorOptions::Ideal();
    RIR_ASSIGN_OR_RETURN(sim_, Simulator::Create(place, opt));
    frames_ = sim_->NumFrames();
    if (p.GetInt("max_frames") > 0) frames_ = std::min<int64_t>(frames_, p.GetInt("max_frames"));
    ctx.SetExpectedTicks(frames_);
    return Status::Ok();
  }

  Status Process(NodeContext& ctx) override {
    const int64_t tick = ctx.tick();
    if (tick >= frames_) return Status::Stop();
    RIR_ASSIGN_OR_RETURN(RigFrame frame, sim_->RenderFrame(tick));
    const double stamp = frame.timestamp_s;
    return ctx.EmitAt<RigFrame>("FRAMES", std::move(frame), tick, stamp);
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
