#pragma once
// SIFT keypoints lifted to 3D by depth, and descriptor matching with Lowe's
// ratio test and a mutual (cross) check. OpenCV 4.6 cv::SIFT (features2d).
//
// Keypoints WITHOUT reliable depth are DROPPED, not kept 2D: every consumer
// (3-point rigid RANSAC in SfM, localisation and object recognition, the
// object library's 3D clusters) needs the 3D point, and dropping them keeps
// the three arrays of LiftedFeatures aligned one to one. "Reliable" means
// the depth at the keypoint's nearest pixel is valid and the valid depths of
// its 3x3 neighbourhood agree with it within max_relative_depth_spread, so a
// keypoint on a depth edge (where colour and depth disagree by a pixel or
// two even after registration) is not lifted onto the wrong surface. The
// depth is then interpolated bilinearly at the sub-pixel keypoint position
// (bilinear_depth). The depth must be registered to the colour image (see
// depth_registration.h for sensors that deliver it unregistered).

#include <Eigen/Core>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

struct SiftOptions {
  // Keep at most this many keypoints, the strongest first (0 = all).
  int max_features = 1000;
  // cv::SIFT parameters (Lowe's defaults): layers per octave (>= 1), DoG
  // contrast threshold (> 0), edge threshold (> 0), base blur sigma (> 0 px).
  int num_octave_layers = 3;
  double contrast_threshold = 0.04;
  double edge_threshold = 10.0;
  double sigma_px = 1.6;
  // Detect only where the depth is valid (a mask for cv::SIFT), so that the
  // max_features budget is not spent on keypoints that would be dropped.
  bool detect_on_valid_depth_only = true;
  // Relative spread of the 3x3 depths around a keypoint above which it is
  // on a depth edge and dropped (> 0; see the header comment).
  double max_relative_depth_spread = 0.05;
  // Interpolate the depth bilinearly at the sub-pixel keypoint position
  // (false: the nearest pixel's depth).
  bool bilinear_depth = true;
  // Element type of the descriptors: CV_8U (default) or CV_32F. OpenCV's
  // SIFT rounds every element to an integer in 0..255 in both cases, so
  // CV_8U loses nothing, is 4x smaller (128 instead of 512 bytes per
  // keypoint) and gives bit-identical L2 distances and matches.
  int descriptor_type = CV_8U;

  Status Check() const;
};

// Keypoints with valid depth; row i of `descriptors` and points_camera[i]
// belong to keypoints[i].
struct LiftedFeatures {
  std::vector<cv::KeyPoint> keypoints;  // pixel coordinates (OpenCV)
  cv::Mat descriptors;  // N x 128, SiftOptions::descriptor_type (CV_8U)
  std::vector<Eigen::Vector3d> points_camera;  // metres, camera frame
  int num_detected = 0;  // keypoints before dropping those without depth
};

// Extracts SIFT from `color` (CV_8UC3 BGR or CV_8UC1) and lifts keypoints by
// `depth_m` (CV_32FC1 metres, 0 = invalid) with the camera intrinsics. Both
// images must have the camera's size; errors name the image and the problem.
StatusOr<LiftedFeatures> ExtractLiftedSift(const Camera& camera,
                                           const cv::Mat& color,
                                           const cv::Mat& depth_m,
                                           const SiftOptions& options = {});

// The test phase's SIFT (keyframes, test images, answered views): contrast
// 0.02, half Lowe's, because a revisit may be darker than training (an
// evening under lamps halves the image contrast, and SIFT's threshold is
// absolute), and 2000 keypoints.
SiftOptions TestPhaseSift();

// Process-wide glibc malloc setting for image work (idempotent; no-op on
// other C libraries): buffers up to 64 MB come from the heap and freed heap
// memory up to 512 MB is kept, instead of glibc's default of mmap/munmap for
// buffers above ~128 KB-32 MB. cv::SIFT allocates its whole pyramid (at
// 640x480 the 2x-upsampled first octave alone is ~5 MB per level) afresh on
// every call, and with the default every call paid ~150 page faults per MB
// touched: 86 -> 58 ms CPU per 640x480 image (sift_bench). The cost: memory
// a process frees is returned to the system later (at most 512 MB of it).
void KeepImageBuffersInHeap();

// CV_8U descriptors as CV_32F, exactly (every element is an integer
// 0..255, so L2 distances do not change); CV_32F ones are returned as they
// are, without a copy.
cv::Mat DescriptorsAsFloat(const cv::Mat& descriptors);

struct MatchOptions {
  enum class Method {
    kBruteForce,  // cv::BFMatcher, exact
    kFlann,       // cv::FlannBasedMatcher (randomised kd-trees), approximate
  };
  // Exact brute force is the default: measured faster than FLANN for
  // 1000 x 1000 SIFT descriptors on our 2-core machine (geometry_bench).
  Method method = Method::kBruteForce;
  // Lowe's ratio test: keep a match when best / second-best L2 distance is
  // below this (0 < ratio <= 1; 1 disables the test).
  double max_ratio = 0.8;
  // Keep query i -> train j only if i is also the nearest query of j.
  bool cross_check = true;
  // Reject matches whose L2 descriptor distance exceeds this (> 0).
  double max_distance = std::numeric_limits<double>::infinity();

  Status Check() const;
};

// Matches rows of `query` to rows of `train` (both CV_8U or both CV_32F,
// same number of columns). Returns matches with queryIdx, trainIdx and
// distance, sorted by queryIdx; each query and each train row appears at
// most once when cross_check is on. Empty inputs give no matches.
// Brute force computes the query x train distance matrix once and takes the
// forward 2-NN and the reverse 1-NN from it: the same matches, distances
// and tie-breaking (first index wins) as two cv::BFMatcher::knnMatch passes,
// at half the cost.
StatusOr<std::vector<cv::DMatch>> MatchDescriptors(
    const cv::Mat& query, const cv::Mat& train,
    const MatchOptions& options = {});

}  // namespace rir
