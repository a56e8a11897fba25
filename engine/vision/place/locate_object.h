#pragma once
// Where a known object of the library stands now, from the keypoints of a
// region a human outlined (rir place fold, fold_answers.h): the paper's
// object recognition (§5.2) restricted to the answered mask and to the
// instances the answer's category allows. A moved object that the test run
// missed is thereby the known instance again, not a new one, and its model
// (clusters' world poses, box) follows it, so that later runs see it where
// it is now: twins are told apart by how far they moved.
//
// Per candidate object and cluster: the region's keypoints (with depth,
// lifted to world by the view's refined pose) matched to the cluster's
// descriptors (ratio test and mutual check), then 3-point RANSAC
// (AlignCorrespondences) with `options`. The object with the most inliers
// wins; a look-alike of it with at least kLookAlikeShare of its inliers that
// moved less wins instead (the same twin rule as test-time recognition).

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "engine/vision/features/pairwise_alignment.h"
#include "engine/vision/features/sift.h"
#include "engine/vision/place/object_library.h"
#include "engine/vision/types.h"

namespace rir {

inline constexpr double kLookAlikeShare = 0.8;

struct ObjectSighting {
  int32_t id = 0;
  int cluster = 0;  // index into the object's clusters
  int matches = 0, inliers = 0;
  double rmse_m = 0;
  Rigid3d now_from_training;  // the object's motion in the world
  double moved_m = 0;         // box centre now vs at training
  double turned_deg = 0;
};

// The conservative alignment test-time recognition uses: 1.5 cm RANSAC
// inliers and RMS, >= 12 inliers forming >= 30 % of the matches, spread
// >= 2 cm.
PairwiseOptions LocateObjectDefaults();

// The best sighting among `candidates` (instance ids; ids without a model
// in `library` are skipped) of the keypoints of `features` whose pixel lies
// in `mask` (CV_8UC1 of the view's size, non-zero = in the region);
// `world_from_camera` is the view's pose. nullopt when none aligns.
std::optional<ObjectSighting> LocateKnownObject(
    const ObjectLibrary& library, const std::vector<int32_t>& candidates,
    const LiftedFeatures& features, const cv::Mat& mask,
    const Rigid3d& world_from_camera,
    const PairwiseOptions& options = LocateObjectDefaults());

// Moves `model` by `now_from_training` (world): every cluster's
// world_from_cluster and the box's world_from_object.
void MoveObjectModel(const Rigid3d& now_from_training, ObjectModel* model);

}  // namespace rir
