#include "plugins/sfm/pipeline/panoramic_sfm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <set>

#include "engine/vision/features/feature_store.h"
#include "engine/vision/features/loop_search.h"
#include "plugins/sfm/pipeline/sfm_pipeline.h"

namespace rir::sfm::internal {

StatusOr<FeaturesPtr> Pipeline::Features(int frame, int camera) const {
  const FrameKeypoints& k = *frames_[frame];
  if (k.store == nullptr || k.store_ids[camera] < 0) {
    // Not owned: the frames outlive the pipeline.
    return FeaturesPtr(FeaturesPtr(), &k.images[camera]);
  }
  StatusOr<FeaturesPtr> f = k.store->Get(k.store_ids[camera]);
  if (!f.ok()) {
    return f.status().WithContext("tick " + std::to_string(k.tick) +
                                  " camera " + rig_.cameras[camera].name);
  }
  return f;
}

StatusOr<std::shared_ptr<const std::vector<CoarseDepth>>>
Pipeline::CoarseDepths(int frame) const {
  const FrameKeypoints& k = *frames_[frame];
  if (k.store == nullptr || k.coarse_depth_id < 0) {
    // Not owned: the frames outlive the pipeline.
    return std::shared_ptr<const std::vector<CoarseDepth>>(
        std::shared_ptr<const std::vector<CoarseDepth>>(), &k.coarse_depth);
  }
  auto maps = k.store->GetCoarseDepth(k.coarse_depth_id);
  if (!maps.ok()) {
    return maps.status().WithContext("tick " + std::to_string(k.tick));
  }
  return maps;
}

StatusOr<Edge> Pipeline::Align(int fa, int ca, int fb, int cb,
                               bool loop) const {
  RIR_ASSIGN_OR_RETURN(FeaturesPtr a, Features(fa, ca));
  RIR_ASSIGN_OR_RETURN(FeaturesPtr b, Features(fb, cb));
  RIR_ASSIGN_OR_RETURN(PairwiseAlignment p,
                       AlignPair(*a, *b, options_.pairwise));
  Edge e;
  e.record = {fa,       ca, fb,       cb, loop, p.success, p.num_inliers(),
              p.rmse_m, 0,  p.failure};
  if (!p.success) e.record.rejected_by = PairStage::kAlignment;
  if (p.success) {
    e.record.aligned = true;
    e.record.a_from_b = p.a_from_b;
    const int step = std::max<int>(
        1, static_cast<int>(p.inliers.size()) / options_.max_matches_per_pair);
    e.inliers.reserve((p.inliers.size() + step - 1) / step);
    for (size_t i = 0; i < p.inliers.size(); i += step) {
      e.inliers.push_back(p.inliers[i]);
    }
    RIR_ASSIGN_OR_RETURN(const auto coarse_a, CoarseDepths(fa));
    RIR_ASSIGN_OR_RETURN(const auto coarse_b, CoarseDepths(fb));
    const std::vector<CoarseDepth>& da = *coarse_a;
    const std::vector<CoarseDepth>& db = *coarse_b;
    if (ca < static_cast<int>(da.size()) && cb < static_cast<int>(db.size())) {
      e.record.depth =
          CheckDepthConsistency(rig_.cameras[ca], da[ca], rig_.cameras[cb],
                                db[cb], p.a_from_b, options_.depth_check);
      if (options_.depth_check.enabled && !e.record.depth.passed) {
        e.record.Reject(PairStage::kDepthCheck, e.record.depth.failure);
      }
    }
    e.record.rig = CheckRigConsistency(rig_, da, db, ca, cb, p.a_from_b,
                                       options_.rig_check);
    if (options_.rig_check.enabled && e.record.accepted &&
        !e.record.rig.passed) {
      e.record.Reject(PairStage::kRigCheck, e.record.rig.failure);
    }
    // The checks' messages live on in `failure` when they decided; nothing
    // reads them from the results, and every tried pair is kept.
    std::string().swap(e.record.depth.failure);
    std::string().swap(e.record.rig.failure);
  }
  return e;
}

Status Pipeline::BuildBagOfWords() {
  std::vector<int> rows;
  for (int n = 0; n < num_frames_; ++n) {
    for (int c = 0; c < num_cameras_; ++c) {
      rows.push_back(Stored(n) ? static_cast<int>(Points(n, c).size())
                               : frames_[n]->images[c].descriptors.rows);
    }
  }
  int64_t total = 0;
  for (int r : rows) total += r;
  if (total < options_.vocabulary_words) return Status::Ok();
  // Only the image vectors are kept; the vocabulary itself is not needed
  // once they are computed. Descriptors are fetched image by image.
  const auto source = [&](int image) -> StatusOr<cv::Mat> {
    RIR_ASSIGN_OR_RETURN(FeaturesPtr f,
                         Features(image / num_cameras_, image % num_cameras_));
    return f->descriptors;  // shares the data: valid after f is released
  };
  return Vocabulary::Train(rows, source, options_.vocabulary_words, 20000, 1,
                           nullptr, &bow_)
      .status();
}

Status Pipeline::ConsecutivePairs() {
  // One job per (frame, camera): its fallback chain is sequential.
  std::vector<std::vector<Edge>> per_job(num_frames_ * num_cameras_);
  std::vector<Status> errors(per_job.size());
  const int window = options_.max_back_frames;
  cv::parallel_for_(
      cv::Range(0, static_cast<int>(per_job.size())),
      [&](const cv::Range& range) {
        for (int job = range.start; job < range.end; ++job) {
          const int n = job / num_cameras_, c = job % num_cameras_;
          auto align = [&](int m, int cm, double score) {
            StatusOr<Edge> e = Align(m, cm, n, c, false);
            if (!e.ok()) {
              errors[job] = e.status();
              return false;
            }
            e->record.score = score;
            const bool ok = e->record.accepted;
            per_job[job].push_back(std::move(*e));
            return ok;
          };
          int same_camera_tried = 0;
          for (int back = 1; back <= window && n - back >= 0; ++back) {
            same_camera_tried = back;
            if (align(n - back, c, 0) || !errors[job].ok()) break;
          }
          if (bow_.empty() || options_.neighbour_candidates == 0) continue;
          // The best-scoring images of every camera in the window, except
          // the same-camera ones already tried above.
          std::vector<std::pair<double, int>> scored;
          for (int m = std::max(0, n - window); m < n; ++m) {
            for (int cm = 0; cm < num_cameras_; ++cm) {
              if (cm == c && n - m <= same_camera_tried) continue;
              const double s =
                  BowScore(bow_, m * num_cameras_ + cm, n * num_cameras_ + c);
              if (s >= options_.min_loop_score) {
                scored.emplace_back(s, m * num_cameras_ + cm);
              }
            }
          }
          const size_t k =
              std::min<size_t>(scored.size(), options_.neighbour_candidates);
          std::partial_sort(scored.begin(), scored.begin() + k, scored.end(),
                            std::greater<>());
          for (size_t q = 0; q < k && errors[job].ok(); ++q) {
            align(scored[q].second / num_cameras_,
                  scored[q].second % num_cameras_, scored[q].first);
          }
        }
      },
      options_.num_threads);
  for (const Status& s : errors) RIR_RETURN_IF_ERROR(s);
  for (auto& job : per_job) {
    for (Edge& e : job) edges_.push_back(std::move(e));
  }
  return Status::Ok();
}

Rigid3d Pipeline::Predict(const Edge& e,
                          const Rigid3d& world_from_base_a) const {
  return Predictor().BaseB(e.record, world_from_base_a);
}

std::vector<PairRecord*> Pipeline::Records() {
  std::vector<PairRecord*> out;
  for (Edge& e : edges_) out.push_back(&e.record);
  return out;
}

// Places unplaced frames through accepted edges (either direction) to
// placed ones, best edge (most inliers) first, until nothing changes.
void Pipeline::PlaceFrames() {
  PlaceFramesByPairs(Predictor(), Records(), &poses_);
  for (int n = 0; n < num_frames_; ++n) {
    if (poses_[n]) reasons_[n].clear();
  }
}

void Pipeline::ChainInitialPoses() {
  poses_.assign(num_frames_, std::nullopt);
  reasons_.assign(num_frames_, "");
  // The anchor is the first frame with keypoints in any camera.
  int anchor = -1;
  for (int n = 0; n < num_frames_ && anchor < 0; ++n) {
    for (int c = 0; c < num_cameras_; ++c) {
      if (Points(n, c).size() >= 3) anchor = n;
    }
  }
  for (int n = 0; n < num_frames_; ++n) {
    reasons_[n] = "no camera aligned to a placed frame (consecutive, up to " +
                  std::to_string(options_.max_back_frames) + " back, or loop)";
  }
  if (anchor < 0) return;
  poses_[anchor] =
      Pose2d{}.ToRigid3d(options_.planar ? options_.base_height_m : 0.0);
  reasons_[anchor].clear();
  PlaceFrames();
}

Status Pipeline::LoopPairs() {
  if (bow_.empty()) return Status::Ok();
  std::set<std::tuple<int, int, int, int>> tried;
  for (const Edge& e : edges_) {
    tried.insert({e.record.frame_a, e.record.camera_a, e.record.frame_b,
                  e.record.camera_b});
  }
  struct Candidate {
    int fa, ca, fb, cb;
    double score;
  };
  LoopSearchOptions lo;
  lo.num_cameras = num_cameras_;
  lo.candidates_per_image = options_.loop_candidates_per_image;
  lo.min_score = options_.min_loop_score;
  lo.min_frame_gap = options_.min_loop_frame_gap;
  lo.num_threads = options_.num_threads;
  Stage("loop search over " + std::to_string(bow_.images) + " images");
  RIR_ASSIGN_OR_RETURN(std::vector<LoopCandidate> found,
                       FindLoopCandidates(bow_, lo));
  std::vector<Candidate> candidates;
  for (const LoopCandidate& l : found) {
    const Candidate c{l.image_a / num_cameras_, l.image_a % num_cameras_,
                      l.image_b / num_cameras_, l.image_b % num_cameras_,
                      l.score};
    if (tried.insert({c.fa, c.ca, c.fb, c.cb}).second) candidates.push_back(c);
  }
  std::vector<LoopCandidate>().swap(found);
  Stage("verifying " + std::to_string(candidates.size()) + " loop candidates");
  std::vector<StatusOr<Edge>> verified(candidates.size(),
                                       StatusOr<Edge>(InternalError("unset")));
  cv::parallel_for_(
      cv::Range(0, static_cast<int>(candidates.size())),
      [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i) {
          const Candidate& c = candidates[i];
          verified[i] = Align(c.fa, c.ca, c.fb, c.cb, true);
        }
      },
      options_.num_threads);
  for (size_t i = 0; i < verified.size(); ++i) {
    RIR_RETURN_IF_ERROR(verified[i].status());
    Edge e = std::move(*verified[i]);
    e.record.score = candidates[i].score;
    edges_.push_back(std::move(e));
  }
  // A loop may place frames the chain could not (after a gap).
  PlaceFrames();
  return Status::Ok();
}

StatusOr<SfmResult> Pipeline::Run() {
  RIR_RETURN_IF_ERROR(options_.Check());
  if (num_cameras_ == 0)
    return InvalidArgumentError("RunPanoramicSfm: empty rig");
  for (const FrameKeypoints* f : frames_) {
    if (static_cast<int>(f->images.size()) != num_cameras_) {
      return InvalidArgumentError(
          "RunPanoramicSfm: tick " + std::to_string(f->tick) + " has " +
          std::to_string(f->images.size()) + " keypoint sets, the rig has " +
          std::to_string(num_cameras_) + " cameras");
    }
    if (f->store != nullptr &&
        static_cast<int>(f->store_ids.size()) != num_cameras_) {
      return InvalidArgumentError("RunPanoramicSfm: tick " +
                                  std::to_string(f->tick) + " has " +
                                  std::to_string(f->store_ids.size()) +
                                  " feature store ids, the rig has " +
                                  std::to_string(num_cameras_) + " cameras");
    }
  }
  auto t0 = Clock::now();
  const std::string frames_text = std::to_string(num_frames_) + " frames";
  if (options_.loop_closure || options_.neighbour_candidates > 0) {
    Stage("vocabulary and bag of words of " + frames_text);
    RIR_RETURN_IF_ERROR(BuildBagOfWords());
  }
  result_.time_vocabulary_s = Seconds(t0);
  t0 = Clock::now();
  Stage("sequential pairs of " + frames_text);
  RIR_RETURN_IF_ERROR(ConsecutivePairs());
  result_.sequential_disagreeing_rejected = RejectDisagreeingSequential(
      Predictor(), num_frames_, options_.sequential_consensus_m,
      options_.sequential_consensus_deg, Records());
  ChainInitialPoses();
  result_.time_pairwise_s = Seconds(t0);
  t0 = Clock::now();
  if (options_.loop_closure) RIR_RETURN_IF_ERROR(LoopPairs());
  result_.time_loops_s = Seconds(t0);
  t0 = Clock::now();
  RIR_RETURN_IF_ERROR(DumpStage("chain_0", false));
  RIR_RETURN_IF_ERROR(DumpPairs("pairs_0"));
  RIR_RETURN_IF_ERROR(InitialisePoses());
  RIR_RETURN_IF_ERROR(DumpStage("pose_graph_0", false));
  // Adjust, drop the pairs that the adjusted poses contradict, re-place the
  // frames from the remaining pairs and adjust again.
  for (int round = 0;; ++round) {
    round_ = round;
    result_.segment_summaries.clear();
    RIR_RETURN_IF_ERROR(Adjust());
    RIR_RETURN_IF_ERROR(DumpStage("adjusted_" + std::to_string(round), true));
    if (round == options_.max_rejection_rounds) break;
    // The threshold halves from round to round down to
    // max_pair_median_error_m: a few false pairs can bend a whole region,
    // and a tight first threshold would also drop the true pairs there and
    // disconnect it.
    const double threshold_m =
        options_.max_pair_median_error_m *
        std::pow(2.0, options_.max_rejection_rounds - 1 - round);
    Stage("rejection round " + std::to_string(round));
    const int rejected = RejectInconsistentEdges(threshold_m);
    result_.rejected_pairs_per_round.push_back(rejected);
    if (rejected == 0 && round == options_.max_rejection_rounds - 1) break;
    if (rejected > 0) {
      const std::string next = std::to_string(round + 1);
      ChainInitialPoses();
      RIR_RETURN_IF_ERROR(DumpStage("chain_" + next, false));
      RIR_RETURN_IF_ERROR(InitialisePoses());
      RIR_RETURN_IF_ERROR(DumpStage("pose_graph_" + next, false));
    }
  }
  Stage("flagging frames");
  FlagBadFrames();
  result_.time_bundle_s = Seconds(t0);

  result_.calibrated_rig = rig_;
  for (int c = 0; c < num_cameras_; ++c) {
    if (!state_.base_from_camera.empty()) {
      result_.calibrated_rig.cameras[c].base_from_camera =
          state_.base_from_camera[c];
    }
  }
  result_.world_from_base.assign(num_frames_, std::nullopt);
  for (int n = 0; n < num_frames_; ++n) {
    if (poses_[n]) result_.world_from_base[n] = state_.world_from_base[n];
  }
  result_.flag_reason = reasons_;
  for (const FrameKeypoints* f : frames_) {
    result_.ticks.push_back(f->tick);
    result_.timestamps_s.push_back(f->timestamp_s);
  }
  for (const Edge& e : edges_) {
    result_.pairs.push_back(e.record);
    const PairRecord& r = e.record;
    if (!r.accepted || !poses_[r.frame_a] || !poses_[r.frame_b]) continue;
    const Rigid3d world_from_camera =
        state_.world_from_base[r.frame_a] * state_.base_from_camera[r.camera_a];
    const auto& colors = frames_[r.frame_a]->colors;
    for (const auto& [ia, ib] : e.inliers) {
      result_.map_points_world.push_back(world_from_camera *
                                         Points(r.frame_a, r.camera_a)[ia]);
      const bool has_color = r.camera_a < static_cast<int>(colors.size()) &&
                             ia < static_cast<int>(colors[r.camera_a].size());
      result_.map_colors.push_back(has_color ? colors[r.camera_a][ia]
                                             : cv::Vec3b(200, 200, 200));
    }
  }
  return std::move(result_);
}

}  // namespace rir::sfm::internal

namespace rir::sfm {

StatusOr<SfmResult> RunPanoramicSfm(
    const Rig& rig, const std::vector<const FrameKeypoints*>& frames,
    const SfmOptions& options) {
  internal::Pipeline pipeline(rig, frames, options);
  return pipeline.Run();
}

StatusOr<SfmResult> RunPanoramicSfm(const Rig& rig,
                                    const std::vector<FrameKeypoints>& frames,
                                    const SfmOptions& options) {
  std::vector<const FrameKeypoints*> pointers;
  pointers.reserve(frames.size());
  for (const FrameKeypoints& f : frames) pointers.push_back(&f);
  return RunPanoramicSfm(rig, pointers, options);
}

}  // namespace rir::sfm
