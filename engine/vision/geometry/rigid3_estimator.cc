#include "engine/vision/geometry/rigid3_estimator.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <utility>

namespace rir {
namespace {

constexpr int kMaxRefinements = 5;
constexpr double kMinTriangleSize_m = 1e-3;

// Kabsch with centred points; the sign fix keeps R a proper rotation.
bool FitCentred(const Eigen::Vector3d& src_mean,
                const Eigen::Vector3d& dst_mean,
                const Eigen::Matrix3d& covariance, Rigid3d* dst_from_src) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d singular = svd.singularValues();
  // Rank < 2 (all points collinear): the rotation about the line is free.
  if (!(singular(1) > 1e-12 * std::max(1.0, singular(0)))) return false;
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) {
    d(2, 2) = -1;
  }
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  *dst_from_src = Rigid3d(Eigen::Quaterniond(r), dst_mean - r * src_mean);
  return true;
}

}  // namespace

bool FitRigid3d(const std::vector<Eigen::Vector3d>& src,
                const std::vector<Eigen::Vector3d>& dst,
                Rigid3d* dst_from_src) {
  const size_t n = src.size();
  if (n < 3 || dst.size() != n) return false;
  Eigen::Vector3d src_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d dst_mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    src_mean += src[i];
    dst_mean += dst[i];
  }
  src_mean /= static_cast<double>(n);
  dst_mean /= static_cast<double>(n);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    covariance += (dst[i] - dst_mean) * (src[i] - src_mean).transpose();
  }
  return FitCentred(src_mean, dst_mean, covariance, dst_from_src);
}

void Rigid3Estimator::Estimate(const std::vector<X_t>& src,
                               const std::vector<Y_t>& dst,
                               std::vector<M_t>* models) const {
  models->clear();
  if (src.size() == 3 && dst.size() == 3) {
    // A degenerate source triangle cannot fix the rotation; checking the
    // destination too rejects most samples with an outlier for free.
    for (const std::vector<Eigen::Vector3d>* points : {&src, &dst}) {
      const Eigen::Vector3d a = (*points)[1] - (*points)[0];
      const Eigen::Vector3d b = (*points)[2] - (*points)[0];
      const double longest = std::max({a.norm(), b.norm(), (b - a).norm()});
      if (longest < kMinTriangleSize_m) return;
      // Twice the area over the longest side = the smallest height.
      if (a.cross(b).norm() / longest < kMinTriangleSize_m) return;
    }
  }
  Rigid3d model;
  if (FitRigid3d(src, dst, &model)) models->push_back(model);
}

void Rigid3Estimator::Residuals(
    const std::vector<X_t>& src, const std::vector<Y_t>& dst,
    const M_t& dst_from_src, std::vector<double>* squared_residuals_m2) const {
  const Eigen::Matrix3d r = dst_from_src.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = dst_from_src.translation;
  squared_residuals_m2->resize(src.size());
  for (size_t i = 0; i < src.size(); ++i) {
    (*squared_residuals_m2)[i] = (dst[i] - (r * src[i] + t)).squaredNorm();
  }
}

Rigid3dRansacResult EstimateRigid3dRansac(
    const std::vector<Eigen::Vector3d>& src,
    const std::vector<Eigen::Vector3d>& dst, const RansacOptions& options) {
  Rigid3dRansacResult result;
  const Ransac<Rigid3Estimator> ransac(options);
  result.report = ransac.Estimate(src, dst);
  RansacReport<Rigid3d>& report = result.report;
  if (!report.success) return result;

  const double max_residual = options.max_error * options.max_error;
  const Rigid3Estimator estimator;
  std::vector<Eigen::Vector3d> src_in, dst_in;
  std::vector<double> residuals;
  for (int iteration = 0; iteration < kMaxRefinements; ++iteration) {
    src_in.clear();
    dst_in.clear();
    for (size_t i = 0; i < src.size(); ++i) {
      if (!report.inlier_mask[i]) continue;
      src_in.push_back(src[i]);
      dst_in.push_back(dst[i]);
    }
    Rigid3d refined;
    if (!FitRigid3d(src_in, dst_in, &refined)) break;
    estimator.Residuals(src, dst, refined, &residuals);
    RansacReport<Rigid3d>::Support support;
    support.residual_sum = 0.0;
    std::vector<char> mask(src.size());
    for (size_t i = 0; i < src.size(); ++i) {
      mask[i] = residuals[i] <= max_residual ? 1 : 0;
      if (mask[i]) {
        ++support.num_inliers;
        support.residual_sum += residuals[i];
      }
    }
    // Least squares on the same inliers lowers their residual sum, so a
    // refinement is kept unless it loses inliers.
    if (support.num_inliers < report.support.num_inliers) break;
    const bool grew = support.num_inliers > report.support.num_inliers;
    report.model = refined;
    report.support = support;
    report.inlier_mask = std::move(mask);
    if (!grew) break;
  }
  result.dst_from_src = report.model;
  return result;
}

}  // namespace rir
