#pragma once
// Image statistics that compare simulated RGB-D frames with real ones
// (sim_realism_bench): SIFT keypoints per image, the fraction of invalid
// depth pixels, and the depth residual on planar patches per depth bin.
//
// Planar-patch residual: the depth image is cut into non-overlapping
// patch_px x patch_px patches; a patch counts when every pixel has depth
// and its depth range is below max_relative_range of its mean depth (no
// depth edge inside). Its pixels are back-projected with the camera
// intrinsics, a plane is fitted by least squares (PCA) and the patch's
// residual is the RMS point-to-plane distance in metres. Small patches of
// indoor scenes are mostly planar, so the MEDIAN over the patches of a
// depth bin measures sensor noise (plus quantisation) at that depth, the
// same way on real and simulated frames. The patch's bin is its mean depth.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir::sim {

struct RealismOptions {
  int patch_px = 11;                 // patch side, pixels (>= 3)
  double max_relative_range = 0.05;  // (max - min) / mean depth in a patch
  // Depth bin edges in metres, increasing; bin i is [edges[i], edges[i+1]).
  std::vector<double> bin_edges_m = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.5};
  // SIFT on the colour image: OpenCV defaults, every keypoint counted.
  double sift_contrast_threshold = 0.04;

  Status Check() const;
};

// Per-image figures and per-bin patch residuals, accumulated over images.
class RealismStats {
 public:
  explicit RealismStats(RealismOptions options = {});

  // Adds one image: colour CV_8UC3 BGR (may be empty: no SIFT count) and
  // depth CV_32FC1 metres (0 = invalid), sizes as in `camera`. Errors name
  // `what` (the image) and the problem.
  Status Add(const Camera& camera, const cv::Mat& color, const cv::Mat& depth_m,
             const std::string& what);
  // Depth only (invalid fraction and patch residuals).
  Status AddDepth(const Camera& camera, const cv::Mat& depth_m,
                  const std::string& what);
  // Colour only (the SIFT count).
  Status AddColor(const Camera& camera, const cv::Mat& color,
                  const std::string& what);

  int64_t num_images() const {
    return static_cast<int64_t>(invalid_fraction_.size());
  }
  const std::vector<double>& sift_counts() const { return sift_counts_; }
  const std::vector<double>& invalid_fractions() const {
    return invalid_fraction_;
  }
  // Residuals (metres) of the accepted patches in bin b.
  const std::vector<double>& bin_residuals(size_t b) const {
    return residuals_.at(b);
  }
  size_t num_bins() const { return residuals_.size(); }
  const RealismOptions& options() const { return options_; }

  // Appends another accumulator's samples (same options).
  void Merge(const RealismStats& other);

 private:
  Status CountSift(const Camera& camera, const cv::Mat& color,
                   const cv::Mat& depth_m, const std::string& what);

  RealismOptions options_;
  std::vector<double> sift_counts_;
  std::vector<double> invalid_fraction_;
  std::vector<std::vector<double>> residuals_;
};

// Adds the depth images of a 7-Scenes / 3DMatch / SUN3D frame folder as
// the sensor recorded them: every frame-NNNNNN.depth.png (uint16 mm, 0 and
// 65535 invalid) in the pinhole camera of camera-intrinsics.txt (in the
// folder or its parent), with AddDepth. The dataset reader serves 7-Scenes
// depth registered to the colour camera instead, whose wider field of view
// (525 against the depth camera's 585 px focal) leaves a fifth of the image
// without depth: a property of the registration, not of the sensor that
// the simulator models. Errors name the file.
Status AddSensorDepth(const std::string& folder, RealismStats* stats);

// Median of `values` (NaN when empty).
double Median(std::vector<double> values);

// RMS point-to-plane distance (metres) of the points of one depth patch
// whose top-left pixel is (x0, y0); false when the patch is rejected
// (missing depth, a depth edge). `mean_depth_m` gets the patch's mean depth.
bool PatchResidual(const Camera& camera, const cv::Mat& depth_m, int x0, int y0,
                   const RealismOptions& options, double* residual_m,
                   double* mean_depth_m);

}  // namespace rir::sim
