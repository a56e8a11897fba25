// Bundle adjustment stages of RunPanoramicSfm: per-segment and global
// adjustment, rejection of pairs the adjusted poses contradict, flagging of
// frames (sfm_pipeline.h).

#include <algorithm>

#include "plugins/sfm/pipeline/sfm_pipeline.h"

namespace rir::sfm::internal {

void Pipeline::EdgeMatches(const Edge& e, int first, int per_pair,
                           std::vector<PointMatch>* out) const {
  const PairRecord& r = e.record;
  const int kept = static_cast<int>(e.inliers.size());
  const int count = per_pair > 0 ? std::min(per_pair, kept) : kept;
  const auto& points_a = Points(r.frame_a, r.camera_a);
  const auto& points_b = Points(r.frame_b, r.camera_b);
  for (int q = 0; q < count; ++q) {
    // Evenly spread over the kept inliers (all of them when count == kept).
    const auto& [ia, ib] = e.inliers[static_cast<int64_t>(q) * kept / count];
    PointMatch m;
    m.frame_a = r.frame_a - first;
    m.camera_a = r.camera_a;
    m.frame_b = r.frame_b - first;
    m.camera_b = r.camera_b;
    m.point_a_m = points_a[ia];
    m.point_b_m = points_b[ib];
    if (options_.anisotropic_noise) {
      m.whitening = MatchWhitening(
          LiftedPointCovariance(m.point_a_m, rig_.cameras[r.camera_a].fx,
                                options_.pixel_sigma_px),
          LiftedPointCovariance(m.point_b_m, rig_.cameras[r.camera_b].fx,
                                options_.pixel_sigma_px),
          e.record.a_from_b.rotation.toRotationMatrix());
    } else {
      m.weight = MatchWeight(m.point_a_m.z(), m.point_b_m.z());
    }
    out->push_back(m);
  }
}

std::vector<PointMatch> Pipeline::Matches(int first, int last,
                                          std::vector<int>* edge_of_match,
                                          int per_pair) const {
  std::vector<PointMatch> out;
  if (edge_of_match) edge_of_match->clear();
  for (size_t edge = 0; edge < edges_.size(); ++edge) {
    const Edge& e = edges_[edge];
    const PairRecord& r = e.record;
    if (!r.accepted || !poses_[r.frame_a] || !poses_[r.frame_b]) continue;
    if (r.frame_a < first || r.frame_b < first || r.frame_a > last ||
        r.frame_b > last) {
      continue;
    }
    EdgeMatches(e, first, per_pair, &out);
    if (edge_of_match) edge_of_match->resize(out.size(), edge);
  }
  return out;
}

Rigid3d Pipeline::SegmentCorrection(int s0, int s1,
                                    const BundleState& local) const {
  if (options_.pose_graph) {
    // The pose graph placed every frame of the segment consistently with
    // the others: the correction that best maps the adjusted segment onto
    // those poses, over all its placed frames (a consensus, not one pair).
    // Rotation: the chordal mean of the per-frame rotation differences
    // (planar: a rotation about z, so a mean of yaw differences);
    // translation: the mean residual offset under it.
    Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
    int count = 0;
    for (int n = s0; n <= s1; ++n) {
      if (!poses_[n]) continue;
      Eigen::Vector4d q = (poses_[n]->rotation *
                           local.world_from_base[n - s0].rotation.inverse())
                              .coeffs();
      if (q.dot(q_sum) < 0) q = -q;
      q_sum += q;
      ++count;
    }
    if (count == 0) return Rigid3d();
    Eigen::Quaterniond rotation;
    rotation.coeffs() = q_sum / count;
    rotation.normalize();
    Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
    for (int n = s0; n <= s1; ++n) {
      if (!poses_[n]) continue;
      t_sum += poses_[n]->translation -
               rotation * local.world_from_base[n - s0].translation;
    }
    return Rigid3d(rotation, t_sum / count);
  }
  // Without it: re-place the segment through its best alignment to a frame
  // of the (already adjusted) segments before it.
  const Edge* link = nullptr;
  for (const Edge& e : edges_) {
    const PairRecord& r = e.record;
    if (!r.accepted || r.frame_a >= s0 || r.frame_b < s0 || r.frame_b > s1)
      continue;
    if (!poses_[r.frame_a] || !poses_[r.frame_b]) continue;
    if (!link || r.inliers > link->record.inliers) link = &e;
  }
  if (!link) return Rigid3d();
  const int b = link->record.frame_b;
  const Rigid3d predicted =
      Predict(*link, state_.world_from_base[link->record.frame_a]);
  return predicted * local.world_from_base[b - s0].Inverse();
}

Status Pipeline::Adjust() {
  state_.base_from_camera.clear();
  for (const Camera& c : rig_.cameras) {
    state_.base_from_camera.push_back(c.base_from_camera);
  }
  state_.world_from_base.assign(num_frames_, Rigid3d());
  int anchor = -1;
  for (int n = 0; n < num_frames_; ++n) {
    if (poses_[n]) {
      state_.world_from_base[n] = *poses_[n];
      if (anchor < 0) anchor = n;
    }
  }
  if (anchor < 0) return Status::Ok();
  BundleOptions bo = options_.bundle;
  bo.planar = options_.planar;
  bo.base_height_m = options_.base_height_m;
  bo.num_threads = options_.num_threads;
  bo.fix_first_frame = false;
  const int seg = options_.segment_frames;
  if (num_frames_ > seg) {
    // Per-segment extrinsics, averaged (weighted by matches) into the
    // initial values of the adjustment of all segments.
    std::vector<Eigen::Vector4d> q_sum(num_cameras_, Eigen::Vector4d::Zero());
    std::vector<Eigen::Vector3d> t_sum(num_cameras_, Eigen::Vector3d::Zero());
    double weight_sum = 0;
    const int num_segments = (num_frames_ + seg - 1) / seg;
    for (int s0 = 0; s0 < num_frames_; s0 += seg) {
      const int s1 = std::min(num_frames_, s0 + seg) - 1;
      Stage("bundle adjustment round " + std::to_string(round_) + ": segment " +
            std::to_string(s0 / seg + 1) + " of " +
            std::to_string(num_segments));
      int first = -1;
      for (int n = s0; n <= s1 && first < 0; ++n) {
        if (poses_[n]) first = n;
      }
      if (first < 0) continue;
      BundleState local;
      local.base_from_camera = state_.base_from_camera;
      local.world_from_base.assign(state_.world_from_base.begin() + s0,
                                   state_.world_from_base.begin() + s1 + 1);
      BundleOptions so = bo;
      so.fixed_frames = {first - s0};
      // With the pose graph the segments start in one consistent frame and
      // calibrate the rig themselves; without it (the chain) the rig stays
      // nominal until the adjustment of all segments.
      if (!options_.pose_graph) so.optimize_extrinsics = false;
      const std::vector<PointMatch> matches = Matches(s0, s1);
      RIR_ASSIGN_OR_RETURN(BundleSummary summary,
                           BundleAdjust(so, matches, &local));
      result_.segment_summaries.push_back(summary);
      if (so.optimize_extrinsics && !matches.empty()) {
        const double w = static_cast<double>(matches.size());
        for (int c = 0; c < num_cameras_; ++c) {
          Eigen::Vector4d q = local.base_from_camera[c].rotation.coeffs();
          if (q.dot(q_sum[c]) < 0) q = -q;  // one hemisphere
          q_sum[c] += w * q;
          t_sum[c] += w * local.base_from_camera[c].translation;
        }
        weight_sum += w;
      }
      const Rigid3d correction = SegmentCorrection(s0, s1, local);
      for (int n = s0; n <= s1; ++n) {
        Rigid3d w = correction * local.world_from_base[n - s0];
        if (options_.planar) w = ProjectPlanar(w, options_.base_height_m);
        state_.world_from_base[n] = w;
      }
    }
    if (weight_sum > 0) {
      for (int c = 0; c < num_cameras_; ++c) {
        Eigen::Quaterniond q;
        q.coeffs() = q_sum[c] / weight_sum;
        state_.base_from_camera[c] = Rigid3d(q, t_sum[c] / weight_sum);
      }
    }
  }
  bo.fixed_frames = {anchor};
  // Long sequences: the segments are adjusted with every kept match; the
  // adjustment of all of them together only needs to bend the segments
  // into one another, with a few matches per pair.
  const int per_pair = num_frames_ > seg ? options_.global_matches_per_pair : 0;
  Stage("bundle adjustment round " + std::to_string(round_) + ": all " +
        std::to_string(num_frames_) + " frames");
  RIR_ASSIGN_OR_RETURN(
      result_.global_summary,
      BundleAdjust(bo, Matches(0, num_frames_ - 1, nullptr, per_pair),
                   &state_));
  return Status::Ok();
}

// A pair whose own matches do not fit the adjusted poses (median distance
// above max_pair_median_error_m) is a false alignment: repetitive texture,
// twins, a loop to the wrong place. Each such pair is internally consistent
// (RANSAC inliers), so the robust loss cannot discount it residual by
// residual; it is dropped as a whole. Returns the number dropped.
int Pipeline::RejectInconsistentEdges(double threshold_m) {
  // Edge by edge, so that only one pair's matches are held at a time.
  int rejected = 0;
  std::vector<PointMatch> matches;
  for (Edge& e : edges_) {
    const PairRecord& r = e.record;
    if (!r.accepted || !poses_[r.frame_a] || !poses_[r.frame_b]) continue;
    matches.clear();
    EdgeMatches(e, 0, 0, &matches);
    std::vector<double> v = MatchDistancesM(matches, state_);
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    const double median = v[v.size() / 2];
    if (median <= threshold_m) continue;
    e.record.Reject(PairStage::kBundle, "median error " +
                                            std::to_string(median) +
                                            " m after adjustment > " +
                                            std::to_string(threshold_m) + " m");
    ++rejected;
  }
  return rejected;
}

void Pipeline::FlagBadFrames() {
  // Segment by segment: the distances of the matches touching a segment's
  // frames, so that the whole sequence's are never held at once (the
  // median of a frame does not depend on the order of its distances).
  const int seg = options_.segment_frames;
  std::vector<PointMatch> matches;
  for (int s0 = 0; s0 < num_frames_; s0 += seg) {
    const int s1 = std::min(num_frames_, s0 + seg) - 1;
    std::vector<std::vector<double>> per_frame(s1 - s0 + 1);
    for (const Edge& e : edges_) {
      const PairRecord& r = e.record;
      if (!r.accepted || !poses_[r.frame_a] || !poses_[r.frame_b]) continue;
      const bool in_a = r.frame_a >= s0 && r.frame_a <= s1;
      const bool in_b = r.frame_b >= s0 && r.frame_b <= s1;
      if (!in_a && !in_b) continue;
      matches.clear();
      EdgeMatches(e, 0, 0, &matches);
      for (double d : MatchDistancesM(matches, state_)) {
        if (in_a) per_frame[r.frame_a - s0].push_back(d);
        if (in_b) per_frame[r.frame_b - s0].push_back(d);
      }
    }
    for (int n = s0; n <= s1; ++n) {
      if (!poses_[n]) continue;
      std::vector<double>& v = per_frame[n - s0];
      if (v.empty()) {
        poses_[n].reset();
        reasons_[n] = "no verified matches";
        continue;
      }
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      const double median = v[v.size() / 2];
      if (median > options_.max_frame_median_error_m) {
        poses_[n].reset();
        reasons_[n] = "median match error " + std::to_string(median) +
                      " m after adjustment > max_frame_median_error_m";
      }
    }
  }
}

}  // namespace rir::sfm::internal
