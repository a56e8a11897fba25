// sfm/PanoramicSfm — the whole SfM over the collected keypoint stream.
//
// Inputs:  KEYPOINTS (stream, collect, rir.sfm.FrameKeypoints),
//          RIG (side, rir.Rig: the nominal rig).
// Outputs: TRAJECTORY (side, rir.Trajectory: world_from_base, placed ticks
//          only: a flagged frame has no entry, and the later stages skip
//          it; counter flagged_frames and a node status name them),
//          CALIBRATED_RIG (side, rir.Rig), REPORT (side, std.string: JSON
//          diagnostics), CLOUD (side, rir.ColoredCloud: sparse map).
//
// Example:
//   - name: sfm
//     type: sfm/PanoramicSfm
//     inputs: {KEYPOINTS: keypoints, RIG: rig}
//     outputs: {TRAJECTORY: world_from_base, CALIBRATED_RIG: calibrated_rig,
//               REPORT: sfm_report, CLOUD: sparse_map}
//     params: {planar: true, segment_frames: 1000}

#include "engine/runtime/node.h"
#include "plugins/sfm/pipeline/keypoints.h"
#include "plugins/sfm/nodes.h"
#include "plugins/sfm/pipeline/panoramic_sfm.h"

namespace rir::sfm {
namespace {

// Every param is a field of SfmOptions (panoramic_sfm.h), whose initial
// values are the defaults. A field of a nested options struct takes the
// struct's name as prefix (depth_check_min_agree_fraction is
// depth_check.min_agree_fraction; depth_check is depth_check.enabled).
const ParamBinding<SfmOptions>& SfmParams() {
  static const ParamBinding<SfmOptions> b = [] {
    using O = SfmOptions;
    ParamBinding<O> p;
    p.Bind("planar", &O::planar,
           "base (x, y, yaw) at a fixed height; false: 6 DoF");
    p.Bind("base_height_m", &O::base_height_m, "fixed base height (planar)")
        .Units("m");
    p.Bind("optimize_extrinsics",
           Field(&O::bundle, &BundleOptions::optimize_extrinsics),
           "adjust base_from_camera (planar)");
    p.Bind("segment_frames", &O::segment_frames, "frames per segment")
        .Range(2, 1e9)
        .Units("frames");
    p.Bind("max_back_frames", &O::max_back_frames,
           "consecutive-alignment fallback depth")
        .Range(1, 100)
        .Units("frames");
    p.Bind("neighbour_candidates", &O::neighbour_candidates,
           "extra sequential pairs per image: best bag-of-words images of "
           "any camera within max_back_frames")
        .Range(0, 100);
    p.Bind("global_matches_per_pair", &O::global_matches_per_pair,
           "long sequences (more than segment_frames): matches per pair in "
           "the adjustment of all segments together (0: all kept)")
        .Range(0, 100000);
    p.Bind("loop_closure", &O::loop_closure, "bag-of-words loop candidates");
    p.Bind("vocabulary_words", &O::vocabulary_words, "k-means words")
        .Range(2, 100000);
    p.Bind("loop_candidates_per_image", &O::loop_candidates_per_image,
           "loop pairs verified per image")
        .Range(0, 100);
    p.Bind("min_loop_score", &O::min_loop_score,
           "tf-idf cosine similarity threshold")
        .Range(0, 1);
    // RANSAC's generic max_error, in metres here.
    p.Bind("inlier_threshold_m",
           Field(&O::pairwise, &PairwiseOptions::ransac,
                 &RansacOptions::max_error),
           "RANSAC inlier distance")
        .Range(1e-4, 1)
        .Units("m");
    p.Bind("min_inliers", Field(&O::pairwise, &PairwiseOptions::min_inliers),
           "inliers to accept a pair")
        .Range(3, 100000);
    p.Bind("anisotropic_noise", &O::anisotropic_noise,
           "BA residual whitened by the depth-along-ray / pixel-across-ray "
           "noise model (false: isotropic, depth-noise weight)");
    p.Bind("pixel_sigma_px", &O::pixel_sigma_px,
           "image noise across the ray (BA model)")
        .Range(1e-3, 100)
        .Units("px");
    p.Bind("loss", Field(&O::bundle, &BundleOptions::loss), "BA robust loss")
        .Choices({"huber", "cauchy", "none"});
    p.Bind("loss_scale_m", Field(&O::bundle, &BundleOptions::loss_scale_m),
           "BA robust loss scale")
        .Range(1e-5, 10)
        .Units("m");
    p.Bind("max_pair_median_error_m", &O::max_pair_median_error_m,
           "a pair whose matches' median distance after BA exceeds this is "
           "dropped as a false alignment, then BA runs again")
        .Range(1e-4, 10)
        .Units("m");
    p.Bind("sequential_consensus_m", &O::sequential_consensus_m,
           "per frame, sequential pairs predicting a base pose this far "
           "from the best-supported group of >= 2 pairs are dropped "
           "(0: off)")
        .Range(0, 100)
        .Units("m");
    p.Bind("pose_graph", &O::pose_graph,
           "adjust a pose graph of the pairs' relative poses before every "
           "bundle adjustment (loops robust, odometry stiff) and drop the "
           "pairs it contradicts grossly");
    p.Bind("pose_graph_max_error_m", &O::pose_graph_max_error_m,
           "a pair this far from the adjusted pose graph is dropped")
        .Range(1e-3, 100)
        .Units("m");
    p.Bind("pose_graph_max_error_deg", &O::pose_graph_max_error_deg,
           "a pair turned this far from the adjusted pose graph is dropped")
        .Range(1e-3, 180)
        .Units("deg");
    using Gate = LoopGateOptions;
    p.Bind("loop_gate", Field(&O::loop_gate, &Gate::enabled),
           "with pose_graph: admit loops in order of frame gap, each "
           "against the pose graph of the shorter ones (refuses a twin "
           "that contradicts the odometry between its frames)");
    p.Bind("loop_gate_first_gap_frames",
           Field(&O::loop_gate, &Gate::first_gap_frames),
           "loops of up to this frame gap are judged against the graph of "
           "the sequential pairs alone; the gap doubles per stage")
        .Range(1, 1000000);
    p.Bind("loop_gate_tolerance_m", Field(&O::loop_gate, &Gate::tolerance_m),
           "a loop is admitted within this plus loop_gate_tolerance_per_m "
           "times the path between its frames of the graph of the shorter "
           "loops")
        .Range(1e-3, 100)
        .Units("m");
    p.Bind("loop_gate_tolerance_per_m",
           Field(&O::loop_gate, &Gate::tolerance_per_m),
           "allowed drift per metre of path between a loop's frames "
           "(loop gate)")
        .Range(0, 10);
    p.Bind("loop_gate_tolerance_deg",
           Field(&O::loop_gate, &Gate::tolerance_deg),
           "a loop turned further than this from the graph of the shorter "
           "loops is refused")
        .Range(1e-3, 180)
        .Units("deg");
    p.Bind("loop_gate_bridge_margin",
           Field(&O::loop_gate, &Gate::bridge_margin),
           "a part of the scan that only loops join to the rest is moved "
           "by the move its loops' inliers support most once that has "
           "this many times the support of any disagreeing move; "
           "otherwise it is left unplaced (loop gate)")
        .Range(1, 1000);
    p.Bind("debug_dir", &O::debug_dir,
           "when set, the base trajectory after each stage (chain, pose "
           "graph, adjustment, per rejection round) as TUM files here");
    using Depth = DepthCheckOptions;
    p.Bind("depth_check", Field(&O::depth_check, &Depth::enabled),
           "check every aligned pair densely with the two coarse depth "
           "maps (agreement and free space) and reject it when it fails");
    p.Bind("depth_check_min_agree_fraction",
           Field(&O::depth_check, &Depth::min_agree_fraction),
           "fraction of warped depth cells that must agree with the "
           "other image's depth")
        .Range(0, 1);
    p.Bind("depth_check_max_violation_fraction",
           Field(&O::depth_check, &Depth::max_violation_fraction),
           "fraction of warped depth cells allowed in front of the other "
           "image's observed surface (in its free space)")
        .Range(0, 1);
    using RigC = RigCheckOptions;
    p.Bind("rig_check", Field(&O::rig_check, &RigC::enabled),
           "check every aligned pair against the other cameras of its two "
           "frames: their coarse depth under the base motion the pair "
           "implies must agree (catches slides along periodic surfaces)");
    p.Bind("rig_check_min_agree_fraction",
           Field(&O::rig_check, &RigC::min_agree_fraction),
           "fraction of the other camera pairs' warped depth cells that "
           "must agree (rig check)")
        .Range(0, 1);
    p.Bind("rig_check_max_violation_fraction",
           Field(&O::rig_check, &RigC::max_violation_fraction),
           "fraction of the other camera pairs' warped depth cells allowed "
           "in free space (rig check)")
        .Range(0, 1);
    // `threads`, as every node's worker-thread param is named.
    p.Bind("threads", &O::num_threads,
           "worker threads of pairwise alignment and BA")
        .Range(1, 256);
    return p;
  }();
  return b;
}

class PanoramicSfmNode : public Node {
 public:
  static constexpr CollectIn<FrameKeypoints> kKeypoints{"KEYPOINTS",
                                                        "keypoints per frame"};
  static constexpr SideIn<Rig> kRig{"RIG", "nominal rig"};
  static constexpr SideOut<Trajectory> kTrajectory{"TRAJECTORY",
                                                   "world_from_base per tick"};
  static constexpr SideOut<Rig> kCalibratedRig{"CALIBRATED_RIG",
                                               "rig with adjusted extrinsics"};
  static constexpr SideOut<std::string> kReport{"REPORT", "diagnostics (JSON)"};
  static constexpr SideOut<ColoredCloud> kCloud{"CLOUD", "sparse map points"};

  static NodeContract Contract() {
    NodeContract c("sfm/PanoramicSfm",
                   "Panoramic RGB-D SfM: trajectory and calibrated rig.");
    c.Input(kKeypoints).Input(kRig);
    c.Output(kTrajectory).Output(kCalibratedRig).Output(kReport).Output(kCloud);
    SfmParams().AddTo(&c.params);
    c.cacheable = true;  // rir run --resume may reuse its side outputs
    return c;
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input(kRig));
    // Pointers into the collected packets, which outlive this call: no
    // copies of the keypoints.
    RIR_ASSIGN_OR_RETURN(std::vector<const FrameKeypoints*> frames,
                         ctx.Input(kKeypoints));
    SfmOptions o = SfmParams().Apply(ctx.params());
    // The stages after the streams end take most of a long run's time.
    o.on_stage = [&ctx](const std::string& stage) { ctx.SetStatus(stage); };
    RIR_ASSIGN_OR_RETURN(SfmResult r, RunPanoramicSfm(*rig, frames, o));

    Trajectory trajectory;
    std::string flagged;  // the first flagged ticks, for the status
    int named = 0;
    for (size_t n = 0; n < frames.size(); ++n) {
      if (r.world_from_base[n]) {
        trajectory.entries.push_back(
            {frames[n]->timestamp_s, *r.world_from_base[n]});
      } else if (named++ < 10) {
        flagged += (named > 1 ? ", " : "") + std::to_string(frames[n]->tick);
      }
    }
    ctx.AddCounter("frames", static_cast<double>(frames.size()));
    ctx.AddCounter("flagged_frames", r.num_flagged());
    if (r.num_flagged() > 0) {
      // The later stages skip these frames; say so where the run is read.
      ctx.SetStatus(std::to_string(r.num_flagged()) + " of " +
                    std::to_string(frames.size()) +
                    " frames flagged (not placed, left out of TRAJECTORY; "
                    "reasons in REPORT flagged_frames): ticks " +
                    flagged + (r.num_flagged() > 10 ? ", ..." : ""));
    }
    ColoredCloud cloud{r.map_points_world, r.map_colors};
    RIR_RETURN_IF_ERROR(ctx.Emit(kTrajectory, std::move(trajectory)));
    RIR_RETURN_IF_ERROR(ctx.Emit(kCalibratedRig, r.calibrated_rig));
    RIR_RETURN_IF_ERROR(ctx.Emit(kReport, r.ReportJson()));
    return ctx.Emit(kCloud, std::move(cloud));
  }
};

}  // namespace

Status RegisterPanoramicSfmNode(NodeRegistry& registry) {
  return registry.Register<PanoramicSfmNode>();
}

}  // namespace rir::sfm
