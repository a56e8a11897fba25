#pragma once
// Internal to plugins/sfm: the state and stages of RunPanoramicSfm
// (panoramic_sfm.h), shared by panoramic_sfm.cc (pairs, loops, the run) and
// sfm_adjust.cc (bundle adjustment, segments, rejection, flagging).

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "plugins/sfm/pipeline/bundle_adjustment.h"
#include "plugins/sfm/pipeline/pair_checks.h"
#include "plugins/sfm/pipeline/panoramic_sfm.h"
#include "engine/vision/features/vocabulary.h"

namespace rir::sfm::internal {

using Clock = std::chrono::steady_clock;
inline double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

struct Edge {
  PairRecord record;
  // At most ~max_matches_per_pair of the pair's inliers, evenly spread:
  // what BA uses (all other inliers were never used) and the sparse map.
  std::vector<std::pair<int, int>> inliers;
};

using FeaturesPtr = std::shared_ptr<const LiftedFeatures>;

inline Rigid3d ProjectPlanar(const Rigid3d& pose, double height_m) {
  return Pose2d{pose.translation.x(), pose.translation.y(),
                YawOf(pose.rotation)}
      .ToRigid3d(height_m);
}

class Pipeline {
 public:
  Pipeline(const Rig& rig, const std::vector<const FrameKeypoints*>& frames,
           const SfmOptions& options)
      : rig_(rig), frames_(frames), options_(options) {
    num_frames_ = static_cast<int>(frames.size());
    num_cameras_ = static_cast<int>(rig.cameras.size());
  }

  StatusOr<SfmResult> Run();

 private:
  // An image's descriptors and points: from the frame, or read through its
  // FeatureStore (a cache hit for recent images).
  StatusOr<FeaturesPtr> Features(int frame, int camera) const;
  // A frame's coarse depth maps (one per camera, or none): from the frame,
  // or read through its FeatureStore.
  StatusOr<std::shared_ptr<const std::vector<CoarseDepth>>> CoarseDepths(
      int frame) const;
  // An image's 3D points (always held by the frame).
  const std::vector<Eigen::Vector3d>& Points(int frame, int camera) const {
    return frames_[frame]->images[camera].points_camera;
  }
  bool Stored(int frame) const { return frames_[frame]->store != nullptr; }
  StatusOr<Edge> Align(int fa, int ca, int fb, int cb, bool loop) const;
  Status BuildBagOfWords();
  Status ConsecutivePairs();
  void ChainInitialPoses();
  void PlaceFrames();
  Status LoopPairs();
  Rigid3d Predict(const Edge& e, const Rigid3d& world_from_base_a) const;
  BasePredictor Predictor() const {
    return {rig_, options_.planar, options_.base_height_m};
  }
  std::vector<PairRecord*> Records();
  // The BA matches of accepted edges between placed frames in [first,
  // last]; `edge_of_match` (optional) receives each match's edge index.
  // At most `per_pair` per edge (0: all kept inliers).
  std::vector<PointMatch> Matches(int first, int last,
                                  std::vector<int>* edge_of_match = nullptr,
                                  int per_pair = 0) const;
  // The BA matches of one accepted edge between placed frames (frame
  // indices global), appended to `out`.
  void EdgeMatches(const Edge& e, int first, int per_pair,
                   std::vector<PointMatch>* out) const;
  // Pose-graph initialisation of poses_ (SfmOptions::pose_graph,
  // pose_graph_init.h), with the loop gate on the first call and the
  // rejection of the pairs the graph contradicts (sfm_initialise.cc).
  Status InitialisePoses();
  // Writes poses_ (or the adjusted state when `adjusted`) to
  // SfmOptions::debug_dir/NAME.txt; no-op when debug_dir is empty.
  Status DumpStage(const std::string& name, bool adjusted) const;
  // Writes the pairs as they stand to debug_dir/NAME.json, in report.json's
  // form (aligned_pairs with stamps), so that rir_sfm_pose_graph can replay
  // the stages after it without the run reaching its end; no-op when
  // debug_dir is empty.
  Status DumpPairs(const std::string& name) const;
  Status Adjust();
  // Long sequences: the transform that carries segment [s0, s1], adjusted
  // alone into `local` (indices from s0), into the frame of the others.
  Rigid3d SegmentCorrection(int s0, int s1, const BundleState& local) const;
  int RejectInconsistentEdges(double threshold_m);
  void FlagBadFrames();

  // Tells options_.on_stage, if set, that a stage starts.
  void Stage(const std::string& text) const {
    if (options_.on_stage) options_.on_stage(text);
  }

  const Rig& rig_;
  const std::vector<const FrameKeypoints*>& frames_;
  SfmOptions options_;
  int num_frames_ = 0, num_cameras_ = 0;
  std::vector<Edge> edges_;
  BowMatrix bow_;  // tf-idf per image (frame * cameras + camera)
  std::vector<std::optional<Rigid3d>> poses_;
  std::vector<std::string> reasons_;
  BundleState state_;
  SfmResult result_;
  bool loops_gated_ = false;
  int round_ = 0;  // the bundle adjustment / rejection round running
};

}  // namespace rir::sfm::internal
