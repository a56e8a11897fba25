#include "plugins/recognition/pipeline/planar_pose.h"

#include <cmath>

#include "engine/vision/geometry/rigid3_estimator.h"

namespace rir::recognition {
Rigid3d PlanarPose(double x_m, double y_m, double yaw_rad, double height_m) {
  return Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(x_m, y_m, height_m));
}

Rigid3d PlanarPart(const Rigid3d& pose, double height_m) {
  return PlanarPose(pose.translation.x(), pose.translation.y(), YawOf(pose),
                    height_m);
}

bool FitPlanarPose(const std::vector<Eigen::Vector3d>& base_points,
                   const std::vector<Eigen::Vector3d>& world_points,
                   double height_m, Rigid3d* world_from_base) {
  const size_t n = base_points.size();
  if (n < 2 || world_points.size() != n) return false;
  Eigen::Vector2d mb = Eigen::Vector2d::Zero(), mw = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mb += base_points[i].head<2>();
    mw += world_points[i].head<2>();
  }
  mb /= static_cast<double>(n);
  mw /= static_cast<double>(n);
  // Procrustes in 2D: the rotation maximising sum w'^T R b' has
  // angle atan2(sum (b' x w'), sum (b' . w')).
  double dot = 0, cross = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d b = base_points[i].head<2>() - mb;
    const Eigen::Vector2d w = world_points[i].head<2>() - mw;
    dot += b.dot(w);
    cross += b.x() * w.y() - b.y() * w.x();
  }
  if (std::abs(dot) + std::abs(cross) < 1e-12) return false;
  const double yaw = std::atan2(cross, dot);
  const Eigen::Rotation2Dd r(yaw);
  const Eigen::Vector2d t = mw - r * mb;
  // The base height is fixed; a world point's z is base z + height.
  *world_from_base = PlanarPose(t.x(), t.y(), yaw, height_m);
  return true;
}

void PlanarPoseEstimator::Estimate(const std::vector<X_t>& x,
                                   const std::vector<Y_t>& y,
                                   std::vector<M_t>* models) const {
  models->clear();
  // Two points closer than 5 cm on the ground plane fix no yaw reliably.
  if (x.size() == 2 && (x[0].head<2>() - x[1].head<2>()).norm() < 0.05) {
    return;
  }
  Rigid3d m;
  if (FitPlanarPose(x, y, height_m_, &m)) models->push_back(m);
}

void PlanarPoseEstimator::Residuals(const std::vector<X_t>& x,
                                    const std::vector<Y_t>& y, const M_t& model,
                                    std::vector<double>* residuals) const {
  residuals->resize(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    (*residuals)[i] = (y[i] - model * x[i]).squaredNorm();
  }
}

BasePoseRansacResult EstimatePlanarPoseRansac(
    const std::vector<Eigen::Vector3d>& base_points,
    const std::vector<Eigen::Vector3d>& world_points, double height_m,
    const RansacOptions& options) {
  BasePoseRansacResult out;
  if (base_points.size() < 2 || base_points.size() != world_points.size()) {
    return out;
  }
  const PlanarPoseEstimator estimator(height_m);
  Ransac<PlanarPoseEstimator> ransac(options, estimator);
  RansacReport<Rigid3d> report = ransac.Estimate(base_points, world_points);
  out.num_trials = report.num_trials;
  if (!report.success) return out;
  Rigid3d model = report.model;
  std::vector<char> mask = report.inlier_mask;
  const double max_sq = options.max_error * options.max_error;
  std::vector<double> residuals;
  size_t inliers = report.support.num_inliers;
  for (int round = 0; round < 5; ++round) {
    std::vector<Eigen::Vector3d> b, w;
    for (size_t i = 0; i < mask.size(); ++i) {
      if (mask[i]) b.push_back(base_points[i]), w.push_back(world_points[i]);
    }
    Rigid3d refined;
    if (!FitPlanarPose(b, w, height_m, &refined)) break;
    estimator.Residuals(base_points, world_points, refined, &residuals);
    std::vector<char> next(mask.size(), 0);
    size_t count = 0;
    for (size_t i = 0; i < residuals.size(); ++i) {
      if (residuals[i] <= max_sq) next[i] = 1, ++count;
    }
    if (count < inliers) break;
    model = refined;
    const bool grew = count > inliers;
    mask = std::move(next);
    inliers = count;
    if (!grew) break;
  }
  estimator.Residuals(base_points, world_points, model, &residuals);
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (mask[i]) sum += residuals[i], ++n;
  }
  out.success = n >= PlanarPoseEstimator::kMinNumSamples;
  out.world_from_base = model;
  out.inlier_mask = std::move(mask);
  out.num_inliers = n;
  out.rmse_m = n > 0 ? std::sqrt(sum / n) : 0.0;
  return out;
}

double YawOf(const Rigid3d& pose) {
  const Eigen::Vector3d x_axis = pose.rotation * Eigen::Vector3d::UnitX();
  return std::atan2(x_axis.y(), x_axis.x());
}

BasePoseRansacResult EstimateBasePoseRansac(
    BaseMotion motion, const std::vector<Eigen::Vector3d>& base_points,
    const std::vector<Eigen::Vector3d>& world_points, double height_m,
    const RansacOptions& options) {
  if (motion == BaseMotion::kPlanar) {
    return EstimatePlanarPoseRansac(base_points, world_points, height_m,
                                    options);
  }
  BasePoseRansacResult out;
  const Rigid3dRansacResult fit =
      EstimateRigid3dRansac(base_points, world_points, options);
  out.num_trials = fit.report.num_trials;
  if (!fit.report.success) return out;
  out.success = true;
  out.world_from_base = fit.dst_from_src;
  out.inlier_mask = fit.report.inlier_mask;
  out.num_inliers = static_cast<int>(fit.report.support.num_inliers);
  out.rmse_m =
      out.num_inliers > 0
          ? std::sqrt(fit.report.support.residual_sum / out.num_inliers)
          : 0.0;
  return out;
}

Rigid3d AllowedPart(BaseMotion motion, const Rigid3d& pose, double height_m) {
  return motion == BaseMotion::kPlanar ? PlanarPart(pose, height_m) : pose;
}

}  // namespace rir::recognition
