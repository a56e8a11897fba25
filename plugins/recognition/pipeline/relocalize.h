#pragma once
// Relocalisation without a prior (beyond the paper: the first frame of a
// session, the kidnapped robot, recovery after flagged frames).
//
//  1. Retrieval: each test camera's SIFT descriptors as a tf-idf
//     bag-of-words vector over the place's keyframe vocabulary
//     (TestPlace::vocabulary), scored against every keyframe image's; the
//     `candidates` best (test camera, keyframe image) pairs over all
//     cameras.
//  2. Verification: per pair, unguided descriptor matching (ratio test,
//     mutual check) and RANSAC under refine.motion (planar_pose.h) on
//     base-frame test points against the keyframe's world points; a pair with
//     at least `min_inliers` inliers gives a pose hypothesis.
//  3. Refinement: LocalizeFrame (localize.h) from the hypotheses, most
//     inliers first; the first one it does not flag is the answer.
// Nothing found: flagged, with the reason. A frame from another place may
// verify a pair on look-alike objects (the same furniture model in two
// rooms), so the refinement's acceptance includes LocalizeFrame's view
// agreement: most of what the rig sees above the floor must be where the
// keyframes saw it.

#include "plugins/recognition/pipeline/localize.h"

namespace rir::recognition {

struct RelocalizeOptions {
  int candidates = 6;  // (camera, keyframe image) pairs verified
  int min_inliers = 20;
  MatchOptions match;
  RansacOptions ransac = LocalizeOptions::DefaultRansac();
  LocalizeOptions refine;  // the refinement's thresholds
  // The share of the view a relocalised pose must explain (replaces
  // refine.min_agreement). Higher than tracking's 0.5: a relocalised pose
  // has no prior to vouch for it, and a search over every keyframe meets
  // more coincidental fits. On the kitchen's test frames without a prior,
  // right poses agree at 0.82 or more and the one wrong fit at 0.52.
  double min_agreement = 0.7;
};

struct RelocalizeResult {
  LocalizeResult localization;  // flagged when nothing verified
  int hypotheses = 0;           // pairs that verified
};

StatusOr<RelocalizeResult> RelocalizeFrame(
    const TestPlace& place, const std::vector<RgbdImage>& images,
    const std::vector<LiftedFeatures>& features,
    const RelocalizeOptions& options);

}  // namespace rir::recognition
