#pragma once
// The SIFT clusters of one object (paper §5.2): per-image sets of SIFT
// keypoints lifted to 3D in their camera frame are merged agglomeratively
// when 3-point RANSAC between their descriptor matches finds enough inliers
// (AlignPair, pairwise_alignment.h). The transform of a merge comes from
// RANSAC on the two point sets, never from the SfM poses: SfM may be off
// locally (small objects, a few millimetres of drift) and a cluster's
// geometry must stay exact. Merging is conservative: a pair joins only
// with many inliers, a high inlier ratio and a small inlier RMSE, so a
// wrong merge (a look-alike face, a symmetric object) is rare, and an
// object seen from sides that share no keypoints stays a mixture of
// several clusters.
//
// Order (deterministic): sets are taken largest first; each joins the
// existing cluster it aligns with best (most inliers) or starts a new one;
// then clusters are merged pairwise, best pair first, while any pair
// aligns. A merge expresses the joining points in the frame of the
// cluster's reference member (its first, largest set); a joining point
// that is a RANSAC inlier of a cluster point is fused into it (the
// position is averaged, weighted by observation counts; the descriptor of
// the older point is kept, since the ratio test needs distinct
// descriptors), the others are appended.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/features/pairwise_alignment.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/types.h"

namespace rir {

// Where a cluster point was seen: image `member` of the cluster (index into
// ObjectCluster::members) at pixel (u, v).
struct PointObservation {
  int member = 0;
  float u_px = 0, v_px = 0;
};

// One training image's keypoints of one object.
struct ObjectPointSet {
  ImageKey key;
  Rigid3d world_from_camera;  // SfM pose, only for the cluster's world pose
  LiftedFeatures features;    // camera frame; descriptors CV_8U or CV_32F
};

struct ClusterMember {
  ImageKey key;
  Rigid3d cluster_from_camera;  // from RANSAC chains, not from SfM
};

struct ObjectCluster {
  std::vector<Eigen::Vector3f> points;  // cluster frame, metres
  cv::Mat descriptors;                  // N x 128 CV_32F, row i = points[i]
  // world_from_cluster = the reference member's SfM world_from_camera.
  Rigid3d world_from_cluster;
  std::vector<ClusterMember> members;  // members[0] is the reference
  // Per point, the images and pixels it was seen at (for measurements;
  // not stored in the library files).
  std::vector<std::vector<PointObservation>> observations;
  int num_points() const { return static_cast<int>(points.size()); }
};

struct ClusterOptions {
  // Acceptance of a merge, see pairwise_alignment.h: conservative defaults
  // (1 cm inliers, >= 12 of them forming >= 30 % of the descriptor
  // matches, inlier RMSE <= 5 mm, spread >= 2 cm).
  PairwiseOptions pairwise = Defaults();
  // Merging with a cluster aligns against at most this many of its points
  // (the most observed first), bounding the cost of big clusters.
  int max_points_per_alignment = 3000;
  // Gross check against the SfM poses (0 = off): a merge whose RANSAC
  // transform moves the joining points more than this from where SfM puts
  // them, or rotates them more than max_pose_disagreement_deg, is refused.
  // The transform itself still comes from RANSAC; the check only catches
  // wrong merges that repeated texture (tiled surfaces, a table top) makes
  // geometrically consistent, which SfM contradicts by decimetres to
  // metres, while SfM's local error (millimetres to a few centimetres)
  // stays far below the bound.
  double max_pose_disagreement_m = 0.2;
  double max_pose_disagreement_deg = 15.0;
  // Repeated texture (tiles, a patterned table top): Lowe's ratio test
  // compares a match only with the other set's second-best candidate, so a
  // tile whose twin lies outside the other view passes, and a shift by the
  // tile period becomes a consistent merge that stays on the surface. An
  // inlier counts as distinctive only when its descriptor distance is
  // below `distinctive_ratio` times the distance of either point to its
  // nearest other descriptor in its own set; at 1 the matched point is the
  // nearest descriptor over the union of both sets. A merge needs
  // pairwise.min_inliers distinctive inliers (0 = off). 1 keeps every
  // cluster pure on the simulator's office and kitchen; 0.8 (Lowe's ratio)
  // is as pure and refuses more merges (plugins/objects/README.md).
  double distinctive_ratio = 1.0;

  static PairwiseOptions Defaults() {
    PairwiseOptions p;
    p.min_inliers = 12;
    p.min_inlier_ratio = 0.3;
    p.max_rmse_m = 0.005;
    p.min_spread_m = 0.02;
    p.ransac.max_error = 0.01;
    p.ransac.min_inlier_ratio = 0.1;
    return p;
  }
  Status Check() const;
};

struct ClusteringStats {
  int alignments = 0;  // AlignPair calls
  int merges = 0;      // accepted merges
  int refused_by_pose = 0;  // aligned, but SfM disagrees grossly
  int refused_repeated = 0;  // aligned, too few distinctive inliers
};

// Merges the sets (any order; the result does not depend on it except for
// ties) into clusters. Sets must have at least 3 keypoints.
StatusOr<std::vector<ObjectCluster>> MergeIntoClusters(
    std::vector<ObjectPointSet> sets, const ClusterOptions& options,
    ClusteringStats* stats = nullptr);

// The features of `cluster` (points and CV_8U-range descriptors) as
// LiftedFeatures for AlignPair: all points, or the `max_points` most
// observed ones (their indices in *rows).
LiftedFeatures ClusterFeatures(const ObjectCluster& cluster, int max_points,
                               std::vector<int>* rows);

}  // namespace rir
