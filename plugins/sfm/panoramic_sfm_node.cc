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
#include "plugins/sfm/keypoints.h"
#include "plugins/sfm/nodes.h"
#include "plugins/sfm/panoramic_sfm.h"

namespace rir::sfm {
namespace {

class PanoramicSfmNode : public Node {
 public:
  static NodeContract Contract() {
    NodeContract c("sfm/PanoramicSfm",
                   "Panoramic RGB-D SfM: trajectory and calibrated rig.");
    c.Input(StreamPort<FrameKeypoints>("KEYPOINTS", "keypoints per frame")
                .Collect());
    c.Input(SidePort<Rig>("RIG", "nominal rig"));
    c.Output(SidePort<Trajectory>("TRAJECTORY", "world_from_base per tick"));
    c.Output(SidePort<Rig>("CALIBRATED_RIG", "rig with adjusted extrinsics"));
    c.Output(SidePort<std::string>("REPORT", "diagnostics (JSON)"));
    c.Output(SidePort<ColoredCloud>("CLOUD", "sparse map points"));
    auto& p = c.params;
    p.Bool("planar", true, "base (x, y, yaw) at a fixed height; false: 6 DoF");
    p.Double("base_height_m", 0.0, "fixed base height (planar)").Units("m");
    p.Bool("optimize_extrinsics", true, "adjust base_from_camera (planar)");
    p.Int("segment_frames", 1000, "frames per segment")
        .Range(2, 1e9)
        .Units("frames");
    p.Int("max_back_frames", 3, "consecutive-alignment fallback depth")
        .Range(1, 100)
        .Units("frames");
    p.Int("neighbour_candidates", 2,
          "extra sequential pairs per image: best bag-of-words images of "
          "any camera within max_back_frames")
        .Range(0, 100);
    p.Int("global_matches_per_pair", 15,
          "long sequences (more than segment_frames): matches per pair in "
          "the adjustment of all segments together (0: all kept)")
        .Range(0, 100000);
    p.Bool("loop_closure", true, "bag-of-words loop candidates");
    p.Int("vocabulary_words", 500, "k-means words").Range(2, 100000);
    p.Int("loop_candidates_per_image", 2, "loop pairs verified per image")
        .Range(0, 100);
    p.Double("min_loop_score", 0.05, "tf-idf cosine similarity threshold")
        .Range(0, 1);
    p.Double("inlier_threshold_m", 0.03, "RANSAC inlier distance")
        .Range(1e-4, 1)
        .Units("m");
    p.Int("min_inliers", 20, "inliers to accept a pair").Range(3, 100000);
    p.Bool("anisotropic_noise", true,
           "BA residual whitened by the depth-along-ray / pixel-across-ray "
           "noise model (false: isotropic, depth-noise weight)");
    p.Double("pixel_sigma_px", 1.0, "image noise across the ray (BA model)")
        .Range(1e-3, 100)
        .Units("px");
    p.Enum("loss", "huber", {"huber", "cauchy", "none"}, "BA robust loss");
    p.Double("loss_scale_m", 0.02, "BA robust loss scale")
        .Range(1e-5, 10)
        .Units("m");
    p.Double("max_pair_median_error_m", 0.02,
             "a pair whose matches' median distance after BA exceeds this is "
             "dropped as a false alignment, then BA runs again")
        .Range(1e-4, 10)
        .Units("m");
    p.Double("sequential_consensus_m", 0.2,
             "per frame, sequential pairs predicting a base pose this far "
             "from the best-supported group of >= 2 pairs are dropped "
             "(0: off)")
        .Range(0, 100)
        .Units("m");
    p.Bool("pose_graph", true,
           "adjust a pose graph of the pairs' relative poses before every "
           "bundle adjustment (loops robust, odometry stiff) and drop the "
           "pairs it contradicts grossly");
    p.Double("pose_graph_max_error_m", 0.25,
             "a pair this far from the adjusted pose graph is dropped")
        .Range(1e-3, 100)
        .Units("m");
    p.Double("pose_graph_max_error_deg", 8.0,
             "a pair turned this far from the adjusted pose graph is "
             "dropped")
        .Range(1e-3, 180)
        .Units("deg");
    p.Bool("loop_gate", true,
           "with pose_graph: admit loops in order of frame gap, each "
           "against the pose graph of the shorter ones (refuses a twin "
           "that contradicts the odometry between its frames)");
    p.Int("loop_gate_first_gap_frames", 50,
          "loops of up to this frame gap are judged against the graph of "
          "the sequential pairs alone; the gap doubles per stage")
        .Range(1, 1000000);
    p.Double("loop_gate_tolerance_m", 0.25,
             "a loop is admitted within this plus loop_gate_per_m times the "
             "path between its frames of the graph of the shorter loops")
        .Range(1e-3, 100)
        .Units("m");
    p.Double("loop_gate_per_m", 0.1,
             "allowed drift per metre of path between a loop's frames "
             "(loop gate)")
        .Range(0, 10);
    p.Double("loop_gate_tolerance_deg", 8.0,
             "a loop turned further than this from the graph of the shorter "
             "loops is refused")
        .Range(1e-3, 180)
        .Units("deg");
    p.Double("loop_gate_bridge_margin", 2.0,
             "a part of the scan that only loops join to the rest is moved "
             "by the move its loops' inliers support most once that has "
             "this many times the support of any disagreeing move; "
             "otherwise it is left unplaced (loop gate)")
        .Range(1, 1000);
    p.String("debug_dir", "",
             "when set, the base trajectory after each stage (chain, pose "
             "graph, adjustment, per rejection round) as TUM files here");
    p.Bool("depth_check", true,
           "check every aligned pair densely with the two coarse depth "
           "maps (agreement and free space) and reject it when it fails");
    p.Double("depth_check_min_agree", 0.5,
             "fraction of warped depth cells that must agree with the "
             "other image's depth")
        .Range(0, 1);
    p.Double("depth_check_max_free_space", 0.1,
             "fraction of warped depth cells allowed in front of the other "
             "image's observed surface")
        .Range(0, 1);
    p.Bool("rig_check", true,
           "check every aligned pair against the other cameras of its two "
           "frames: their coarse depth under the base motion the pair "
           "implies must agree (catches slides along periodic surfaces)");
    p.Double("rig_check_min_agree", 0.5,
             "fraction of the other camera pairs' warped depth cells that "
             "must agree (rig check)")
        .Range(0, 1);
    p.Double("rig_check_max_free_space", 0.25,
             "fraction of the other camera pairs' warped depth cells allowed "
             "in free space (rig check)")
        .Range(0, 1);
    p.Int("threads", 2, "worker threads of pairwise alignment and BA")
        .Range(1, 256);
    c.cacheable = true;  // rir run --resume may reuse its side outputs
    return c;
  }

  Status Process(NodeContext& ctx) override {
    RIR_ASSIGN_OR_RETURN(const Rig* rig, ctx.Input<Rig>("RIG"));
    // Pointers into the collected packets, which outlive this call: no
    // copies of the keypoints.
    std::vector<const FrameKeypoints*> frames;
    for (const Packet& p : ctx.Collected("KEYPOINTS")) {
      RIR_ASSIGN_OR_RETURN(const FrameKeypoints* k, p.Get<FrameKeypoints>());
      frames.push_back(k);
    }
    const Params& params = ctx.params();
    SfmOptions o;
    o.planar = params.GetBool("planar");
    o.base_height_m = params.GetDouble("base_height_m");
    o.bundle.optimize_extrinsics = params.GetBool("optimize_extrinsics");
    o.segment_frames = static_cast<int>(params.GetInt("segment_frames"));
    o.global_matches_per_pair =
        static_cast<int>(params.GetInt("global_matches_per_pair"));
    o.max_back_frames = static_cast<int>(params.GetInt("max_back_frames"));
    o.neighbour_candidates =
        static_cast<int>(params.GetInt("neighbour_candidates"));
    o.anisotropic_noise = params.GetBool("anisotropic_noise");
    o.pixel_sigma_px = params.GetDouble("pixel_sigma_px");
    o.loop_closure = params.GetBool("loop_closure");
    o.vocabulary_words = static_cast<int>(params.GetInt("vocabulary_words"));
    o.loop_candidates_per_image =
        static_cast<int>(params.GetInt("loop_candidates_per_image"));
    o.min_loop_score = params.GetDouble("min_loop_score");
    o.pairwise.ransac.max_error = params.GetDouble("inlier_threshold_m");
    o.pairwise.min_inliers = static_cast<int>(params.GetInt("min_inliers"));
    o.bundle.loss = params.GetString("loss");
    o.bundle.loss_scale_m = params.GetDouble("loss_scale_m");
    o.max_pair_median_error_m = params.GetDouble("max_pair_median_error_m");
    o.sequential_consensus_m = params.GetDouble("sequential_consensus_m");
    o.pose_graph = params.GetBool("pose_graph");
    o.pose_graph_max_error_m = params.GetDouble("pose_graph_max_error_m");
    o.pose_graph_max_error_deg = params.GetDouble("pose_graph_max_error_deg");
    o.loop_gate.enabled = params.GetBool("loop_gate");
    o.loop_gate.first_gap_frames =
        static_cast<int>(params.GetInt("loop_gate_first_gap_frames"));
    o.loop_gate.tolerance_m = params.GetDouble("loop_gate_tolerance_m");
    o.loop_gate.tolerance_per_m = params.GetDouble("loop_gate_per_m");
    o.loop_gate.tolerance_deg = params.GetDouble("loop_gate_tolerance_deg");
    o.loop_gate.bridge_margin = params.GetDouble("loop_gate_bridge_margin");
    o.debug_dir = params.GetString("debug_dir");
    o.depth_check.enabled = params.GetBool("depth_check");
    o.depth_check.min_agree_fraction =
        params.GetDouble("depth_check_min_agree");
    o.depth_check.max_violation_fraction =
        params.GetDouble("depth_check_max_free_space");
    o.rig_check.enabled = params.GetBool("rig_check");
    o.rig_check.min_agree_fraction = params.GetDouble("rig_check_min_agree");
    o.rig_check.max_violation_fraction =
        params.GetDouble("rig_check_max_free_space");
    o.num_threads = static_cast<int>(params.GetInt("threads"));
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
    RIR_RETURN_IF_ERROR(ctx.Emit("TRAJECTORY", std::move(trajectory)));
    RIR_RETURN_IF_ERROR(ctx.Emit("CALIBRATED_RIG", r.calibrated_rig));
    RIR_RETURN_IF_ERROR(ctx.Emit("REPORT", r.ReportJson()));
    return ctx.Emit("CLOUD", std::move(cloud));
  }
};

}  // namespace

Status RegisterPanoramicSfmNode(NodeRegistry& registry) {
  return registry.Register<PanoramicSfmNode>();
}

}  // namespace rir::sfm
