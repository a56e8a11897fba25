#include "plugins/sfm/pipeline/pair_checks.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace rir::sfm {
namespace {

Rigid3d Planar(const Rigid3d& pose, bool planar, double height_m) {
  if (!planar) return pose;
  return Pose2d{pose.translation.x(), pose.translation.y(),
                YawOf(pose.rotation)}
      .ToRigid3d(height_m);
}

}  // namespace

Rigid3d BasePredictor::Relative(const PairRecord& r) const {
  const Rigid3d& ba = rig.cameras[r.camera_a].base_from_camera;
  const Rigid3d& bb = rig.cameras[r.camera_b].base_from_camera;
  return ba * r.a_from_b * bb.Inverse();
}

Rigid3d BasePredictor::BaseB(const PairRecord& r,
                             const Rigid3d& world_from_base_a) const {
  return Planar(world_from_base_a * Relative(r), planar, height_m);
}

Rigid3d BasePredictor::BaseA(const PairRecord& r,
                             const Rigid3d& world_from_base_b) const {
  return Planar(world_from_base_b * Relative(r).Inverse(), planar, height_m);
}

int PlaceFramesByPairs(const BasePredictor& predict,
                       const std::vector<PairRecord*>& pairs,
                       std::vector<std::optional<Rigid3d>>* world_from_base) {
  std::vector<std::optional<Rigid3d>>& poses = *world_from_base;
  const int num_frames = static_cast<int>(poses.size());
  // Accepted pairs by the frames they touch, so that a sweep costs the
  // pairs of the unplaced frames only (not frames x pairs).
  std::vector<std::vector<const PairRecord*>> touching(num_frames);
  for (const PairRecord* r : pairs) {
    if (!r->accepted || r->frame_a < 0 || r->frame_b < 0 ||
        r->frame_a >= num_frames || r->frame_b >= num_frames) {
      continue;
    }
    touching[r->frame_a].push_back(r);
    touching[r->frame_b].push_back(r);
  }
  int placed = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (int n = 0; n < num_frames; ++n) {
      if (poses[n]) continue;
      const PairRecord* best = nullptr;
      for (const PairRecord* r : touching[n]) {
        const bool forward = r->frame_b == n && poses[r->frame_a];
        const bool backward = r->frame_a == n && poses[r->frame_b];
        if (!forward && !backward) continue;
        if (!best || r->inliers > best->inliers) best = r;
      }
      if (!best) continue;
      poses[n] = best->frame_b == n
                     ? predict.BaseB(*best, *poses[best->frame_a])
                     : predict.BaseA(*best, *poses[best->frame_b]);
      ++placed;
      changed = true;
    }
  }
  return placed;
}

int RejectDisagreeingSequential(const BasePredictor& predict, int num_frames,
                                double tolerance_m, double tolerance_deg,
                                const std::vector<PairRecord*>& pairs) {
  if (!(tolerance_m > 0)) return 0;
  std::vector<std::vector<PairRecord*>> into(num_frames);
  for (PairRecord* r : pairs) {
    if (r->accepted && !r->loop && r->frame_a < r->frame_b) {
      into[r->frame_b].push_back(r);
    }
  }
  // Chained poses, and which chain each belongs to: a frame with no pair to
  // a chained frame starts a new chain (after a gap), and predictions from
  // different chains are not comparable.
  std::vector<std::optional<Rigid3d>> pose(num_frames);
  std::vector<int> chain(num_frames, -1);
  int num_chains = 0, rejected = 0;
  for (int n = 0; n < num_frames; ++n) {
    std::map<int, int> chain_inliers;
    for (const PairRecord* r : into[n]) {
      if (pose[r->frame_a]) chain_inliers[chain[r->frame_a]] += r->inliers;
    }
    if (chain_inliers.empty()) {
      pose[n] = Pose2d{}.ToRigid3d(predict.planar ? predict.height_m : 0.0);
      chain[n] = num_chains++;
      continue;
    }
    const int c = std::max_element(chain_inliers.begin(), chain_inliers.end(),
                                   [](const auto& x, const auto& y) {
                                     return x.second < y.second;
                                   })
                      ->first;
    chain[n] = c;
    std::vector<PairRecord*> ids;
    std::vector<Rigid3d> predicted;
    for (PairRecord* r : into[n]) {
      if (!pose[r->frame_a] || chain[r->frame_a] != c) continue;
      ids.push_back(r);
      predicted.push_back(predict.BaseB(*r, *pose[r->frame_a]));
    }
    auto agree = [&](size_t i, size_t j) {
      return (predicted[i].translation - predicted[j].translation).norm() <=
                 tolerance_m &&
             RotationDistanceDeg(predicted[i], predicted[j]) <= tolerance_deg;
    };
    size_t best = 0;
    int best_support = -1, best_count = 0;
    for (size_t i = 0; i < ids.size(); ++i) {
      int support = 0, count = 0;
      for (size_t j = 0; j < ids.size(); ++j) {
        if (!agree(i, j)) continue;
        support += ids[j]->inliers;
        ++count;
      }
      // More agreeing pairs beat more inliers: one pair on a periodic
      // floor can have hundreds of inliers, two independent pairs rarely
      // slide by the same period.
      if (count > best_count ||
          (count == best_count && support > best_support)) {
        best = i, best_support = support, best_count = count;
      }
    }
    pose[n] = predicted[best];
    if (best_count < 2) continue;
    for (size_t j = 0; j < ids.size(); ++j) {
      if (agree(best, j)) continue;
      ids[j]->Reject(PairStage::kSequentialConsensus,
                     "disagrees with " + std::to_string(best_count) +
                         " other sequential pairs of its frame by " +
                         std::to_string((predicted[j].translation -
                                         predicted[best].translation)
                                            .norm()) +
                         " m");
      ++rejected;
    }
  }
  return rejected;
}

std::vector<double> PathLengthsM(
    const std::vector<std::optional<Rigid3d>>& world_from_base) {
  const int num_frames = static_cast<int>(world_from_base.size());
  std::vector<double> path(num_frames, 0.0);
  int last = -1;
  for (int n = 0; n < num_frames; ++n) {
    if (n > 0) path[n] = path[n - 1];
    if (!world_from_base[n]) continue;
    if (last >= 0) {
      path[n] +=
          (world_from_base[n]->translation - world_from_base[last]->translation)
              .norm();
    }
    last = n;
  }
  return path;
}

}  // namespace rir::sfm
