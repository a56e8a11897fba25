#pragma once
// Panoramic RGB-D SfM (paper §4.3), from the lifted keypoints of every image
// to a calibrated, globally adjusted trajectory:
//  1. sequential pairs: each image is aligned to the same camera's previous
//     frame (falling back up to `max_back_frames` frames when a pair fails)
//     and to the `neighbour_candidates` images of any camera within those
//     `max_back_frames` frames that score best by bag of words. The rig
//     turns 50-90 deg between frames, so a camera's own previous image often
//     does not overlap while a neighbouring camera's does; these
//     cross-camera pairs are also what makes the extrinsics observable;
//  2. initial base poses chain those alignments through the nominal rig,
//     taking per frame the camera with the most inliers; a frame no camera
//     can link is flagged, never guessed;
//  3. loop candidates: bag-of-words (tf-idf) scores across all cameras and
//     times, the best `loop_candidates_per_image` per image verified by
//     pairwise alignment (which may also place a flagged frame);
//  4. segments of `segment_frames`: each adjusted alone, re-linked to its
//     predecessor through a boundary alignment, then all adjusted together;
//  5. pairs whose matches do not fit the adjusted poses are dropped (false
//     alignments), the frames re-placed and adjusted again;
//  6. frames whose matches do not fit after adjustment are flagged.
// Memory: holds keypoints, never images. Descriptors may live in a
// FeatureStore (FrameKeypoints::store): they are read through it when a pair
// is aligned and when the vocabulary is trained, never all at once. Each
// pair keeps at most `max_matches_per_pair` inliers (BA and the sparse map);
// long sequences (more than `segment_frames` frames) adjust globally with at
// most `global_matches_per_pair` of them per pair, after each segment has
// been adjusted with all of them.

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/features/pairwise_alignment.h"
#include "engine/vision/features/sift.h"
#include "engine/vision/types.h"
#include "plugins/sfm/pipeline/bundle_adjustment.h"
#include "engine/vision/geometry/depth_check.h"
#include "plugins/sfm/pose_graph/pose_graph.h"

namespace rir {
class FeatureStore;  // engine/vision/features/feature_store.h
}  // namespace rir

namespace rir::sfm {

// The keypoints of one rig frame (the payload of sfm/Keypoints).
struct FrameKeypoints {
  int64_t tick = 0;
  double timestamp_s = 0;
  std::vector<LiftedFeatures> images;          // one per rig camera
  std::vector<std::vector<cv::Vec3b>> colors;  // BGR per keypoint, per image
  // Per image, for the dense check of pairs (depth_check.h); empty when the
  // image had no depth.
  std::vector<CoarseDepth> coarse_depth;
  // When set, image c's descriptors and cv::KeyPoints are in `store` under
  // id store_ids[c] (-1: no keypoints) and images[c] holds only its
  // points_camera and num_detected (SpillToStore, keypoints.h); when
  // coarse_depth_id >= 0 the coarse depth maps are in `store` under that id
  // (FeatureStore::GetCoarseDepth) and `coarse_depth` is empty.
  std::shared_ptr<FeatureStore> store;
  std::vector<int64_t> store_ids;
  int64_t coarse_depth_id = -1;
};

struct SfmOptions {
  bool planar = true;  // base (x, y, yaw) at base_height_m
  double base_height_m = 0.0;
  int max_back_frames = 3;  // sequential window and fallback depth (>= 1)
  // Extra sequential pairs per image: the best bag-of-words matches among
  // all cameras' images of the previous `max_back_frames` frames (>= 0).
  int neighbour_candidates = 2;
  int segment_frames = 1000;  // frames per segment (>= 2)
  bool loop_closure = true;
  int vocabulary_words = 500;  // >= 2
  int loop_candidates_per_image = 2;
  double min_loop_score = 0.05;    // tf-idf cosine similarity
  int min_loop_frame_gap = 5;      // same-camera pairs closer are not loops
  int max_matches_per_pair = 150;  // inliers kept per pair for BA
  // Long sequences only (num_frames > segment_frames): matches per pair in
  // the adjustment of all segments together, an evenly spread subset of the
  // pair's kept inliers (each segment is first adjusted with all of them).
  // Bounds that adjustment's memory (Ceres ~0.7 KB per residual: the tea
  // area's ~200k pairs x 150 would need ~20 GB). 0 = max_matches_per_pair.
  int global_matches_per_pair = 15;
  // BA residual noise model: true = anisotropic (depth noise along the ray,
  // `pixel_sigma_px` across it, MatchWhitening); false = isotropic,
  // weighted by the depth noise alone (MatchWeight).
  bool anisotropic_noise = true;
  double pixel_sigma_px = 1.0;
  // After adjustment a pair whose matches' median distance exceeds a
  // threshold is dropped as a false alignment, the frames re-placed from the
  // remaining pairs and adjusted again: max_rejection_rounds rounds with
  // thresholds 2^(rounds-1), ..., 2, 1 times max_pair_median_error_m.
  double max_pair_median_error_m = 0.02;
  int max_rejection_rounds = 3;
  // After adjustment a frame whose matches' median distance exceeds this is
  // flagged (its pose is not trusted).
  double max_frame_median_error_m = 0.03;
  // Sequential consensus: per frame, the sequential pairs' predictions of
  // its base pose are grouped (within these tolerances, which cover the
  // nominal rig's mounting error); when at least two agree, the pairs
  // outside the best-supported group are dropped. 0 m disables it.
  double sequential_consensus_m = 0.2;
  double sequential_consensus_deg = 10.0;
  // Pose-graph initialisation (pose_graph.h) before every bundle
  // adjustment: the chained poses are first adjusted to the accepted pairs'
  // relative poses (through the nominal rig), then a pair that still
  // contradicts them by more than pose_graph_max_error_m or _deg is dropped
  // as a false alignment (true pairs stay within a few cm and degrees: the
  // nominal rig's mounting error), and the frames are re-chained and the
  // graph adjusted again. false: bundle adjustment starts from the chain.
  bool pose_graph = true;
  PoseGraphOptions pose_graph_options;  // planar / height set from above
  double pose_graph_max_error_m = 0.25;
  double pose_graph_max_error_deg = 8.0;
  // The loop gate of the first pose-graph solve (pose_graph_init.h): loops
  // admitted in order of frame gap against the graph of the shorter ones,
  // so that a coherent twin (repeated furniture) is refused by the odometry
  // between its frames. Only with pose_graph.
  LoopGateOptions loop_gate;
  // When set, a folder that receives the base trajectory after each stage,
  // as TUM files named by round: chain_R.txt, pose_graph_R.txt,
  // adjusted_R.txt (placed frames only; for rir_eval_sfm or plotting).
  std::string debug_dir;
  PairwiseOptions pairwise;
  // Dense check of every aligned pair with the coarse depth maps; when
  // disabled the figures are still computed and reported.
  DepthCheckOptions depth_check;
  // Rig consistency of every aligned pair (depth_check.h): the other
  // cameras' coarse depth under the transform the pair implies; when
  // disabled the figures are still computed and reported.
  RigCheckOptions rig_check;
  BundleOptions bundle;  // planar / base_height_m are set from above
  int num_threads = 2;
  // Called with a one-line description as each stage starts ("sequential
  // pairs of 21175 frames", "bundle adjustment round 0: segment 3 of 22",
  // ...), from the calling thread; empty: nobody is told. sfm/PanoramicSfm
  // passes NodeContext::SetStatus, so the progress line and the run report
  // show where a long run is.
  std::function<void(const std::string&)> on_stage;

  Status Check() const;
};

// The check that dropped a pair, in the order the pipeline runs them
// (kNone while the pair is accepted). report.json names it in each aligned
// pair's `rejected_by`, so that a tool replaying one stage
// (rir_sfm_pose_graph) can tell the pairs the stage saw from those refused
// before it without parsing `failure` messages.
enum class PairStage : uint8_t {
  kNone,
  kAlignment,            // pairwise alignment failed (too few inliers, ...)
  kDepthCheck,           // the dense depth check (depth_check.h)
  kRigCheck,             // the other cameras' depth (CheckRigConsistency)
  kSequentialConsensus,  // outvoted by its frame's other sequential pairs
  kLoopGate,             // refused by the loop gate (pose_graph_init.h)
  kPoseGraph,            // contradicted by the adjusted pose graph
  kBundle,               // median error after a bundle adjustment
};
// "", "alignment", "depth_check", "rig_check", "sequential_consensus",
// "loop_gate", "pose_graph", "bundle".
const char* PairStageName(PairStage stage);

struct PairRecord {
  int frame_a, camera_a, frame_b, camera_b;
  bool loop = false;  // a loop candidate (else consecutive or link)
  bool accepted = false;
  int inliers = 0;
  double rmse_m = 0;
  double score = 0;     // bag-of-words score (0 when not chosen by it)
  std::string failure;  // why a pair was rejected (PairwiseAlignment)
  PairStage rejected_by = PairStage::kNone;  // set with `failure`
  // Pairwise alignment succeeded (a_from_b is its estimate); `accepted`
  // may still be false when a later check dropped the pair.
  bool aligned = false;
  Rigid3d a_from_b;        // camera a from camera b, when aligned
  DepthCheckResult depth;  // the dense check of a_from_b, when aligned
  RigCheckResult rig;      // the other cameras' check, when aligned

  // Drops an accepted pair: the one place that keeps accepted, rejected_by
  // and failure in step.
  void Reject(PairStage stage, std::string why) {
    accepted = false;
    rejected_by = stage;
    failure = std::move(why);
  }
};

struct SfmResult {
  // world_from_base per frame; nullopt for a flagged frame.
  std::vector<std::optional<Rigid3d>> world_from_base;
  std::vector<std::string> flag_reason;  // per frame, "" when placed
  std::vector<int64_t> ticks;            // per frame, the input's tick
  std::vector<double> timestamps_s;      // per frame, the input's stamp
  Rig calibrated_rig;
  std::vector<PairRecord> pairs;
  std::vector<BundleSummary> segment_summaries;
  std::vector<int> rejected_pairs_per_round;  // pairs dropped after each BA
  int sequential_disagreeing_rejected = 0;    // by the sequential consensus
  std::vector<PoseGraphSummary> pose_graph_summaries;  // one per solve
  int pose_graph_rejected = 0;  // pairs dropped by the pose graph
  int loop_gate_rejected = 0;   // loops the loop gate refused
  int loop_gate_stages = 0;     // pose-graph solves of the gate
  std::vector<BridgeDecision> loop_gate_bridges;  // parts only loops join
  BundleSummary global_summary;
  // Sparse map: world points of the matched keypoints with their colour.
  std::vector<Eigen::Vector3d> map_points_world;
  std::vector<cv::Vec3b> map_colors;
  double time_vocabulary_s = 0, time_pairwise_s = 0, time_loops_s = 0;
  double time_bundle_s = 0;

  int num_flagged() const;
  // report.json contents (pairs tried/accepted, loop pairs, summaries, and
  // `aligned_pairs`: every pair pairwise alignment accepted, with its
  // ticks, final status and estimated a_from_b, for rir_eval_sfm --pairs).
  std::string ReportJson() const;
};

StatusOr<SfmResult> RunPanoramicSfm(const Rig& rig,
                                    const std::vector<FrameKeypoints>& frames,
                                    const SfmOptions& options);
// The same on frames held elsewhere (e.g. collected packets: no copies).
StatusOr<SfmResult> RunPanoramicSfm(
    const Rig& rig, const std::vector<const FrameKeypoints*>& frames,
    const SfmOptions& options);

// The loop gate's decisions on parts of the scan (report.json
// `loop_gate.bridges`, the replay's `replay.bridges`): one object per
// decision with the fields of BridgeDecision.
nlohmann::json BridgeDecisionsJson(const std::vector<BridgeDecision>& bridges);

}  // namespace rir::sfm
