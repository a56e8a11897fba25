#include "engine/vision/features/pairwise_alignment.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "engine/vision/geometry/rigid3_estimator.h"

namespace rir {
namespace {

// Extent of the points along their second principal axis (2 sigma), metres.
double SecondAxisSpreadM(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(points.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // Eigenvalues ascending: index 1 is the second largest.
  return 2.0 * std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
}

// Weighted least-squares a_from_b (Kabsch with weights); false if degenerate.
bool WeightedFit(const std::vector<Eigen::Vector3d>& pa,
                 const std::vector<Eigen::Vector3d>& pb,
                 const std::vector<double>& w, Rigid3d* a_from_b) {
  double sum_w = 0;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < pa.size(); ++i) {
    sum_w += w[i];
    ca += w[i] * pa[i];
    cb += w[i] * pb[i];
  }
  if (!(sum_w > 0)) return false;
  ca /= sum_w;
  cb /= sum_w;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < pa.size(); ++i) {
    h += w[i] * (pb[i] - cb) * (pa[i] - ca).transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()(1) <
      1e-12 * std::max(1.0, svd.singularValues()(0))) {
    return false;
  }
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) {
    d(2, 2) = -1;
  }
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  *a_from_b = Rigid3d(Eigen::Quaterniond(r), ca - r * cb);
  return true;
}

// Axial noise of a Kinect-class depth sensor at depth z (Nguyen et al.).
double DepthSigma(double z_m) {
  const double d = z_m - 0.4;
  return 0.0012 + 0.0019 * d * d;
}

// Refines the RANSAC model: iteratively reweighted least squares over all
// matches, weights = depth-noise precision times a Cauchy weight of the
// residual, with the scale shrinking from the RANSAC threshold to the noise
// level. The RANSAC threshold has to be loose to find the model; this step
// stops the loose inliers (edges, misregistered depth) from biasing it.
Rigid3d RefineIrls(const std::vector<Eigen::Vector3d>& pa,
                   const std::vector<Eigen::Vector3d>& pb,
                   const Rigid3d& initial, double start_scale_m) {
  Rigid3d model = initial;
  std::vector<double> w(pa.size());
  for (double scale = start_scale_m * 0.5;; scale *= 0.5) {
    const double c = std::max(scale, 0.004);
    for (size_t i = 0; i < pa.size(); ++i) {
      const double sigma =
          std::hypot(DepthSigma(pa[i].z()), DepthSigma(pb[i].z()));
      const double r = (pa[i] - model * pb[i]).norm() / c;
      w[i] = r > 3.0 ? 0.0 : 1.0 / (sigma * sigma) / (1.0 + r * r);
    }
    Rigid3d next;
    if (!WeightedFit(pa, pb, w, &next)) break;
    model = next;
    if (c <= 0.004) break;
  }
  return model;
}

// Covariance of a lifted point: depth noise along its viewing ray, the
// angular keypoint/registration error across it.
Eigen::Matrix3d PointCovariance(const Eigen::Vector3d& p,
                                double lateral_sigma_rad) {
  const double range = p.norm();
  const Eigen::Vector3d ray = p / range;
  const double axial = DepthSigma(p.z()) * range / p.z();
  const double lateral = lateral_sigma_rad * range;
  const Eigen::Matrix3d along = ray * ray.transpose();
  return axial * axial * along +
         lateral * lateral * (Eigen::Matrix3d::Identity() - along);
}

// Gauss-Newton on the Mahalanobis point-to-point error with each match's
// anisotropic covariance (both points' summed through the rotation) and a
// Cauchy weight. The isotropic IRLS above weighs a far point's precise
// image position like its noisy depth; here the depth noise only spreads
// along the ray. Matches IRLS gave zero weight stay out.
Rigid3d RefineAnisotropic(const std::vector<Eigen::Vector3d>& pa,
                          const std::vector<Eigen::Vector3d>& pb,
                          const Rigid3d& initial, double cutoff_m,
                          double lateral_sigma_rad) {
  std::vector<Eigen::Matrix3d> cov_a(pa.size()), cov_b(pa.size());
  std::vector<bool> use(pa.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    use[i] = (pa[i] - initial * pb[i]).norm() <= cutoff_m && pa[i].z() > 0 &&
             pb[i].z() > 0;
    if (!use[i]) continue;
    cov_a[i] = PointCovariance(pa[i], lateral_sigma_rad);
    cov_b[i] = PointCovariance(pb[i], lateral_sigma_rad);
  }
  Eigen::Matrix3d rot = initial.rotation.toRotationMatrix();
  Eigen::Vector3d t = initial.translation;
  for (int iteration = 0; iteration < 6; ++iteration) {
    Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    int used = 0;
    for (size_t i = 0; i < pa.size(); ++i) {
      if (!use[i]) continue;
      const Eigen::Vector3d q = rot * pb[i];
      const Eigen::Vector3d r = pa[i] - q - t;
      const Eigen::Matrix3d info =
          (cov_a[i] + rot * cov_b[i] * rot.transpose()).inverse();
      const double m2 = r.dot(info * r);
      // Cauchy at 3 sigma; a match beyond 5 sigma is an outlier here.
      if (m2 > 25.0) continue;
      const double w = 1.0 / (1.0 + m2 / 9.0);
      Eigen::Matrix<double, 3, 6> j;
      j.leftCols<3>() << 0, -q.z(), q.y(), q.z(), 0, -q.x(), -q.y(), q.x(), 0;
      j.rightCols<3>() = -Eigen::Matrix3d::Identity();
      h += w * j.transpose() * info * j;
      g += w * j.transpose() * info * r;
      ++used;
    }
    if (used < 3) break;
    const Eigen::Matrix<double, 6, 1> delta = -h.ldlt().solve(g);
    if (!delta.allFinite()) break;
    const Eigen::Vector3d dtheta = delta.head<3>();
    const double angle = dtheta.norm();
    const Eigen::Matrix3d dr =
        angle > 0 ? Eigen::AngleAxisd(angle, dtheta / angle).toRotationMatrix()
                  : Eigen::Matrix3d::Identity();
    rot = dr * rot;
    t += delta.tail<3>();
    if (delta.norm() < 1e-9) break;
  }
  return Rigid3d(Eigen::Quaterniond(rot), t);
}

}  // namespace

Status PairwiseOptions::Check() const {
  auto violated = [](const char* field, double value, const char* rule) {
    std::ostringstream m;
    m << "Invalid PairwiseOptions. " << field << " = " << value
      << ". Violated constraint: " << rule;
    return InvalidArgumentError(m.str());
  };
  if (min_inliers < 3) {
    return violated("min_inliers", min_inliers, "min_inliers >= 3");
  }
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1)) {
    return violated("min_inlier_ratio", min_inlier_ratio,
                    "0 <= min_inlier_ratio <= 1");
  }
  if (!(max_rmse_m > 0)) {
    return violated("max_rmse_m", max_rmse_m, "max_rmse_m > 0");
  }
  if (!(lateral_sigma_rad > 0)) {
    return violated("lateral_sigma_rad", lateral_sigma_rad,
                    "lateral_sigma_rad > 0");
  }
  if (!(min_spread_m >= 0)) {
    return violated("min_spread_m", min_spread_m, "min_spread_m >= 0");
  }
  RIR_RETURN_IF_ERROR(match.Check().WithContext("PairwiseOptions.match"));
  RIR_RETURN_IF_ERROR(ransac.Check().WithContext("PairwiseOptions.ransac"));
  return Status::Ok();
}

PairwiseAlignment AlignCorrespondences(
    const std::vector<Eigen::Vector3d>& points_a,
    const std::vector<Eigen::Vector3d>& points_b,
    const PairwiseOptions& options,
    const std::vector<std::pair<int, int>>& index_pairs) {
  PairwiseAlignment out;
  out.num_matches = static_cast<int>(points_a.size());
  if (points_a.size() != points_b.size() ||
      (!index_pairs.empty() && index_pairs.size() != points_a.size())) {
    out.failure = "correspondence lists of different lengths";
    return out;
  }
  if (out.num_matches < options.min_inliers) {
    out.failure = std::to_string(out.num_matches) + " matches < min_inliers " +
                  std::to_string(options.min_inliers);
    return out;
  }
  const Rigid3dRansacResult r =
      EstimateRigid3dRansac(points_b, points_a, options.ransac);
  out.num_trials = r.report.num_trials;
  if (!r.report.success) {
    out.failure = "RANSAC found no model";
    return out;
  }
  out.a_from_b = options.refine ? RefineIrls(points_a, points_b, r.dst_from_src,
                                             options.ransac.max_error)
                                : r.dst_from_src;
  if (options.refine && options.anisotropic_refine) {
    out.a_from_b =
        RefineAnisotropic(points_a, points_b, out.a_from_b,
                          options.ransac.max_error, options.lateral_sigma_rad);
  }
  double sum_sq = 0;
  std::vector<Eigen::Vector3d> inlier_points;
  for (size_t i = 0; i < points_a.size(); ++i) {
    const double d = (points_a[i] - out.a_from_b * points_b[i]).norm();
    if (d > options.ransac.max_error) continue;
    sum_sq += d * d;
    inlier_points.push_back(points_a[i]);
    out.inliers.push_back(
        index_pairs.empty()
            ? std::make_pair(static_cast<int>(i), static_cast<int>(i))
            : index_pairs[i]);
  }
  const int n = out.num_inliers();
  out.rmse_m = n > 0 ? std::sqrt(sum_sq / n) : 0.0;
  std::ostringstream why;
  if (n < options.min_inliers) {
    why << n << " inliers < min_inliers " << options.min_inliers;
  } else if (n < options.min_inlier_ratio * out.num_matches) {
    why << n << " of " << out.num_matches << " matches are inliers, below "
        << "min_inlier_ratio " << options.min_inlier_ratio;
  } else if (out.rmse_m > options.max_rmse_m) {
    why << "inlier RMSE " << out.rmse_m << " m > max_rmse_m "
        << options.max_rmse_m;
  } else if (SecondAxisSpreadM(inlier_points) < options.min_spread_m) {
    why << "inliers span less than min_spread_m " << options.min_spread_m
        << " m (degenerate: a line or a small patch)";
  }
  out.failure = why.str();
  out.success = out.failure.empty();
  return out;
}

StatusOr<PairwiseAlignment> AlignPair(const LiftedFeatures& a,
                                      const LiftedFeatures& b,
                                      const PairwiseOptions& options) {
  RIR_RETURN_IF_ERROR(options.Check());
  for (const LiftedFeatures* f : {&a, &b}) {
    if (f->descriptors.rows != static_cast<int>(f->points_camera.size())) {
      return InvalidArgumentError(
          std::string("AlignPair: features of image ") + (f == &a ? "a" : "b") +
          " have " + std::to_string(f->descriptors.rows) +
          " descriptor rows but " + std::to_string(f->points_camera.size()) +
          " 3D points");
    }
  }
  PairwiseAlignment empty;
  empty.num_features_a = static_cast<int>(a.points_camera.size());
  empty.num_features_b = static_cast<int>(b.points_camera.size());
  if (empty.num_features_a < 3 || empty.num_features_b < 3) {
    empty.failure = "too few keypoints with depth (" +
                    std::to_string(empty.num_features_a) + ", " +
                    std::to_string(empty.num_features_b) + ")";
    return empty;
  }
  RIR_ASSIGN_OR_RETURN(
      std::vector<cv::DMatch> matches,
      MatchDescriptors(a.descriptors, b.descriptors, options.match));
  std::vector<Eigen::Vector3d> pa, pb;
  std::vector<std::pair<int, int>> idx;
  for (const cv::DMatch& m : matches) {
    pa.push_back(a.points_camera[m.queryIdx]);
    pb.push_back(b.points_camera[m.trainIdx]);
    idx.emplace_back(m.queryIdx, m.trainIdx);
  }
  PairwiseAlignment out = AlignCorrespondences(pa, pb, options, idx);
  out.num_features_a = empty.num_features_a;
  out.num_features_b = empty.num_features_b;
  return out;
}

}  // namespace rir
