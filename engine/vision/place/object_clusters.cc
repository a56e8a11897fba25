#include "engine/vision/place/object_clusters.h"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <utility>

namespace rir {

Status ClusterOptions::Check() const {
  RIR_RETURN_IF_ERROR(pairwise.Check());
  if (!(distinctive_ratio >= 0 && distinctive_ratio <= 1)) {
    return InvalidArgumentError(
        "Invalid ClusterOptions. distinctive_ratio = " +
        std::to_string(distinctive_ratio) +
        ". Violated constraint: 0 <= distinctive_ratio <= 1");
  }
  if (!(max_pose_disagreement_m >= 0) || !(max_pose_disagreement_deg >= 0)) {
    return InvalidArgumentError(
        "Invalid ClusterOptions: max_pose_disagreement_m and _deg must be "
        ">= 0");
  }
  if (max_points_per_alignment < 3) {
    return InvalidArgumentError(
        "Invalid ClusterOptions. max_points_per_alignment = " +
        std::to_string(max_points_per_alignment) +
        ". Violated constraint: max_points_per_alignment >= 3");
  }
  return Status::Ok();
}

LiftedFeatures ClusterFeatures(const ObjectCluster& cluster, int max_points,
                               std::vector<int>* rows) {
  const int n = cluster.num_points();
  rows->resize(n);
  std::iota(rows->begin(), rows->end(), 0);
  if (max_points > 0 && n > max_points) {
    // The most observed points first (stable: ties keep index order).
    std::stable_sort(rows->begin(), rows->end(), [&](int a, int b) {
      return cluster.observations[a].size() > cluster.observations[b].size();
    });
    rows->resize(max_points);
    std::sort(rows->begin(), rows->end());
  }
  LiftedFeatures f;
  f.descriptors.create(static_cast<int>(rows->size()), 128, CV_32F);
  f.points_camera.reserve(rows->size());
  f.keypoints.reserve(rows->size());
  for (size_t i = 0; i < rows->size(); ++i) {
    const int r = (*rows)[i];
    cluster.descriptors.row(r).copyTo(f.descriptors.row(static_cast<int>(i)));
    f.points_camera.push_back(cluster.points[r].cast<double>());
    f.keypoints.emplace_back(0.f, 0.f, 1.f);
  }
  f.num_detected = static_cast<int>(rows->size());
  return f;
}

namespace {

ObjectCluster Singleton(ObjectPointSet set) {
  ObjectCluster c;
  c.world_from_cluster = set.world_from_camera;
  c.members.push_back({set.key, Rigid3d()});
  const LiftedFeatures& f = set.features;
  const int n = static_cast<int>(f.points_camera.size());
  c.points.reserve(n);
  c.observations.resize(n);
  f.descriptors.convertTo(c.descriptors, CV_32F);
  for (int i = 0; i < n; ++i) {
    c.points.push_back(f.points_camera[i].cast<float>());
    c.observations[i].push_back(
        {0, f.keypoints[i].pt.x, f.keypoints[i].pt.y});
  }
  return c;
}

// Squared L2 distance from row `i` of `d` (CV_32F) to its nearest other
// row.
float NearestOtherSq(const cv::Mat& d, int i) {
  float best = std::numeric_limits<float>::infinity();
  const float* q = d.ptr<float>(i);
  for (int r = 0; r < d.rows; ++r) {
    if (r == i) continue;
    const float* x = d.ptr<float>(r);
    float s = 0;
    for (int k = 0; k < d.cols && s < best; ++k) {
      const float e = q[k] - x[k];
      s += e * e;
    }
    best = std::min(best, s);
  }
  return best;
}

// The inliers that pass the ratio test over the union of both sets
// (ClusterOptions::distinctive_ratio).
int DistinctiveInliers(const LiftedFeatures& a, const LiftedFeatures& b,
                       const PairwiseAlignment& alignment, double ratio) {
  const float r2 = static_cast<float>(ratio * ratio);
  int n = 0;
  for (const auto& [ia, ib] : alignment.inliers) {
    const float* x = a.descriptors.ptr<float>(ia);
    const float* y = b.descriptors.ptr<float>(ib);
    float d2 = 0;
    for (int k = 0; k < a.descriptors.cols; ++k) {
      d2 += (x[k] - y[k]) * (x[k] - y[k]);
    }
    if (d2 < r2 * NearestOtherSq(a.descriptors, ia) &&
        d2 < r2 * NearestOtherSq(b.descriptors, ib)) {
      ++n;
    }
  }
  return n;
}

struct Candidate {
  PairwiseAlignment alignment;  // a_from_b; inliers index the feature rows
  std::vector<int> rows_a, rows_b;
};

StatusOr<Candidate> Align(const ObjectCluster& a, const ObjectCluster& b,
                          const ClusterOptions& options,
                          ClusteringStats* stats) {
  Candidate c;
  const LiftedFeatures fa =
      ClusterFeatures(a, options.max_points_per_alignment, &c.rows_a);
  const LiftedFeatures fb =
      ClusterFeatures(b, options.max_points_per_alignment, &c.rows_b);
  ++stats->alignments;
  RIR_ASSIGN_OR_RETURN(c.alignment, AlignPair(fa, fb, options.pairwise));
  if (c.alignment.success && options.distinctive_ratio > 0) {
    const int distinctive =
        DistinctiveInliers(fa, fb, c.alignment, options.distinctive_ratio);
    if (distinctive < options.pairwise.min_inliers) {
      c.alignment.success = false;
      c.alignment.failure = std::to_string(distinctive) +
                            " distinctive inliers < min_inliers (repeated "
                            "texture)";
      ++stats->refused_repeated;
      return c;
    }
  }
  if (c.alignment.success && options.max_pose_disagreement_m > 0) {
    const Rigid3d sfm_a_from_b =
        a.world_from_cluster.Inverse() * b.world_from_cluster;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& p : fb.points_camera) centre += p;
    centre /= static_cast<double>(std::max<size_t>(1, fb.points_camera.size()));
    const double moved =
        (c.alignment.a_from_b * centre - sfm_a_from_b * centre).norm();
    if (moved > options.max_pose_disagreement_m ||
        RotationDistanceDeg(c.alignment.a_from_b, sfm_a_from_b) >
            options.max_pose_disagreement_deg) {
      c.alignment.success = false;
      c.alignment.failure = "RANSAC transform contradicts the SfM poses";
      ++stats->refused_by_pose;
    }
  }
  return c;
}

// Moves `b` into `a` by the candidate's a_from_b (see the header comment).
void Merge(const Candidate& cand, ObjectCluster b, ObjectCluster* a) {
  const Rigid3d& a_from_b = cand.alignment.a_from_b;
  const int member_offset = static_cast<int>(a->members.size());
  for (const ClusterMember& m : b.members) {
    a->members.push_back({m.key, a_from_b * m.cluster_from_camera});
  }
  std::vector<int> fused_into(b.num_points(), -1);
  for (const auto& [ia, ib] : cand.alignment.inliers) {
    fused_into[cand.rows_b[ib]] = cand.rows_a[ia];
  }
  for (int j = 0; j < b.num_points(); ++j) {
    const Eigen::Vector3f p = (a_from_b * b.points[j].cast<double>()).cast<float>();
    std::vector<PointObservation> obs = std::move(b.observations[j]);
    for (PointObservation& o : obs) o.member += member_offset;
    const int target = fused_into[j];
    if (target >= 0) {
      const float na = static_cast<float>(a->observations[target].size());
      const float nb = static_cast<float>(obs.size());
      a->points[target] = (a->points[target] * na + p * nb) / (na + nb);
      a->observations[target].insert(a->observations[target].end(),
                                     obs.begin(), obs.end());
    } else {
      a->points.push_back(p);
      a->descriptors.push_back(b.descriptors.row(j));
      a->observations.push_back(std::move(obs));
    }
  }
}

}  // namespace

StatusOr<std::vector<ObjectCluster>> MergeIntoClusters(
    std::vector<ObjectPointSet> sets, const ClusterOptions& options,
    ClusteringStats* stats) {
  RIR_RETURN_IF_ERROR(options.Check());
  ClusteringStats local;
  if (stats == nullptr) stats = &local;
  std::stable_sort(sets.begin(), sets.end(),
                   [](const ObjectPointSet& x, const ObjectPointSet& y) {
                     if (x.features.points_camera.size() !=
                         y.features.points_camera.size()) {
                       return x.features.points_camera.size() >
                              y.features.points_camera.size();
                     }
                     return x.key < y.key;
                   });
  std::vector<ObjectCluster> clusters;
  // Phase 1: each set joins the cluster it aligns with best.
  for (ObjectPointSet& set : sets) {
    if (set.features.points_camera.size() < 3) {
      return InvalidArgumentError("MergeIntoClusters: a set has fewer than 3 "
                                  "keypoints");
    }
    ObjectCluster single = Singleton(std::move(set));
    int best = -1;
    Candidate best_cand;
    for (size_t k = 0; k < clusters.size(); ++k) {
      RIR_ASSIGN_OR_RETURN(Candidate cand,
                           Align(clusters[k], single, options, stats));
      if (cand.alignment.success &&
          (best < 0 || cand.alignment.num_inliers() >
                           best_cand.alignment.num_inliers())) {
        best = static_cast<int>(k);
        best_cand = std::move(cand);
      }
    }
    if (best < 0) {
      clusters.push_back(std::move(single));
    } else {
      Merge(best_cand, std::move(single), &clusters[best]);
      ++stats->merges;
    }
  }
  // Phase 2: merge clusters pairwise, best pair first. A pair that failed
  // is tried again only after one of them grew (versions).
  std::vector<int> version(clusters.size(), 0);
  std::map<std::pair<int, int>, std::pair<int, int>> failed;  // -> versions
  while (clusters.size() > 1) {
    int bi = -1, bj = -1;
    Candidate best_cand;
    for (int i = 0; i < static_cast<int>(clusters.size()); ++i) {
      for (int j = i + 1; j < static_cast<int>(clusters.size()); ++j) {
        auto f = failed.find({i, j});
        if (f != failed.end() &&
            f->second == std::make_pair(version[i], version[j])) {
          continue;
        }
        RIR_ASSIGN_OR_RETURN(Candidate cand,
                             Align(clusters[i], clusters[j], options, stats));
        if (!cand.alignment.success) {
          failed[{i, j}] = {version[i], version[j]};
          continue;
        }
        if (bi < 0 || cand.alignment.num_inliers() >
                          best_cand.alignment.num_inliers()) {
          bi = i, bj = j;
          best_cand = std::move(cand);
        }
      }
    }
    if (bi < 0) break;
    Merge(best_cand, std::move(clusters[bj]), &clusters[bi]);
    ++stats->merges;
    clusters.erase(clusters.begin() + bj);
    version.erase(version.begin() + bj);
    ++version[bi];
    // Indices past bj shifted: re-key the failure cache.
    std::map<std::pair<int, int>, std::pair<int, int>> rekeyed;
    for (const auto& [key, v] : failed) {
      if (key.first == bj || key.second == bj) continue;
      const int i = key.first > bj ? key.first - 1 : key.first;
      const int j = key.second > bj ? key.second - 1 : key.second;
      rekeyed[{i, j}] = v;
    }
    failed = std::move(rekeyed);
  }
  return clusters;
}

}  // namespace rir
