#pragma once
// Rigid 3D alignment of point correspondences: the 3-point estimator for
// Ransac<> (Umeyama / Kabsch, no scale), and the robust estimate
// EstimateRigid3dRansac = RANSAC + least-squares refinement on the inliers.
// Shared by SfM (frame to frame), localisation and object recognition.

#include <Eigen/Core>
#include <vector>

#include "engine/vision/geometry/ransac.h"
#include "engine/vision/types.h"

namespace rir {

// Least-squares rigid transform dst_from_src minimising
// sum_i ||dst_i - (R src_i + t)||^2 (Umeyama 1991 without scale). Needs
// src.size() == dst.size() >= 3 and points that are not all collinear;
// returns false (and leaves *dst_from_src untouched) otherwise.
bool FitRigid3d(const std::vector<Eigen::Vector3d>& src,
                const std::vector<Eigen::Vector3d>& dst, Rigid3d* dst_from_src);

// Estimator concept of ransac.h. Model: dst_from_src. Residual: the squared
// distance ||dst - dst_from_src * src||^2 in m^2, so max_error is in metres.
class Rigid3Estimator {
 public:
  using X_t = Eigen::Vector3d;  // a point in the source frame
  using Y_t = Eigen::Vector3d;  // its match in the destination frame
  using M_t = Rigid3d;          // dst_from_src
  static constexpr int kMinNumSamples = 3;

  // Minimal samples whose triangle is degenerate (a side or the height
  // below 1 mm, i.e. nearly collinear or coincident points) give no model.
  void Estimate(const std::vector<X_t>& src, const std::vector<Y_t>& dst,
                std::vector<M_t>* models) const;
  void Residuals(const std::vector<X_t>& src, const std::vector<Y_t>& dst,
                 const M_t& dst_from_src,
                 std::vector<double>* squared_residuals_m2) const;
};

struct Rigid3dRansacResult {
  Rigid3d dst_from_src;  // identity when !report.success
  // RANSAC report after refinement: model, support and inlier mask are those
  // of the refined transform; num_trials counts the sampling trials.
  RansacReport<Rigid3d> report;
};

// Robust dst_from_src from correspondences src[i] <-> dst[i] (same length):
// RANSAC over 3-point samples, then least squares on the inliers, repeated
// (at most 5 times) while the inlier set grows. A refinement
// that would lose inliers is not taken. With fewer than 3 correspondences,
// mismatched sizes or invalid options, report.success is false.
Rigid3dRansacResult EstimateRigid3dRansac(
    const std::vector<Eigen::Vector3d>& src,
    const std::vector<Eigen::Vector3d>& dst, const RansacOptions& options);

}  // namespace rir
