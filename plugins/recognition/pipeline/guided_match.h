#pragma once
// Guided descriptor matching (localisation, paper §5.1): a test keypoint
// is compared only with the reference keypoints whose world point lies
// within `radius_m` of where the predicted pose puts it. Lowe's ratio test
// and the mutual check then run among those pairs only, as in searches by
// projection (the second-best candidate is the best other one nearby, so
// a twin across the room no longer makes a keypoint ambiguous). Besides
// being the right test under a prior, it computes a small share of the
// descriptor distances of a full brute-force match.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace rir::recognition {

struct GuidedMatchOptions {
  double radius_m = 0.3;
  double max_ratio = 0.8;  // best / second-best distance; 1 disables
  bool cross_check = true;
};

// query_world[i]: test keypoint i's world point under the prediction, its
// descriptor row i of `query`; train_world / train likewise for the
// reference. `train_allowed` (empty = all) marks usable reference points.
// Descriptors CV_8U or CV_32F, 128 columns, same type. Returns matches
// (queryIdx, trainIdx, L2 distance), ascending queryIdx.
std::vector<cv::DMatch> GuidedMatch(
    const cv::Mat& query, const std::vector<Eigen::Vector3d>& query_world,
    const cv::Mat& train, const std::vector<Eigen::Vector3d>& train_world,
    const std::vector<uint8_t>& train_allowed,
    const GuidedMatchOptions& options);

}  // namespace rir::recognition
