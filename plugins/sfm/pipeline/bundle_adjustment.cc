#include "plugins/sfm/pipeline/bundle_adjustment.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <memory>
#include <set>
#include <sstream>

#include "plugins/sfm/pipeline/ceres_options.h"

namespace rir::sfm {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
// The gauge residual is a constraint in all but name: 0.1 mm / 0.006 deg.
constexpr double kGaugeSigma = 1e-4;

// x_out = Rz(b[2]) * p + (b[0], b[1], height).
template <typename T>
void ApplyPlanar(const T* b, double height_m, const T* p, T* out) {
  const T c = ceres::cos(b[2]), s = ceres::sin(b[2]);
  out[0] = c * p[0] - s * p[1] + b[0];
  out[1] = s * p[0] + c * p[1] + b[1];
  out[2] = p[2] + T(height_m);
}

// x_out = AngleAxis(b[0..2]) * p + b[3..5].
template <typename T>
void ApplySixDof(const T* b, const T* p, T* out) {
  ceres::AngleAxisRotatePoint(b, p, out);
  out[0] += b[3];
  out[1] += b[4];
  out[2] += b[5];
}

// x_out = Rz(b[2])^T * p (the rotation part of ApplyPlanar inverted).
template <typename T>
void UnrotatePlanar(const T* b, const T* p, T* out) {
  const T c = ceres::cos(b[2]), s = ceres::sin(b[2]);
  out[0] = c * p[0] + s * p[1];
  out[1] = -s * p[0] + c * p[1];
  out[2] = p[2];
}

// x_out = AngleAxis(b[0..2])^T * p.
template <typename T>
void UnrotateSixDof(const T* b, const T* p, T* out) {
  const T minus[3] = {-b[0], -b[1], -b[2]};
  ceres::AngleAxisRotatePoint(minus, p, out);
}

template <bool kPlanar>
struct MatchCost {
  Eigen::Vector3d point_a, point_b;
  double weight, height_m;
  Eigen::Matrix3d whitening;

  template <typename T>
  void World(const T* base, const T* extrinsic, const Eigen::Vector3d& p,
             T* world) const {
    const T p_camera[3] = {T(p.x()), T(p.y()), T(p.z())};
    T p_base[3];
    ApplySixDof(extrinsic, p_camera, p_base);
    if constexpr (kPlanar) {
      ApplyPlanar(base, height_m, p_base, world);
    } else {
      ApplySixDof(base, p_base, world);
    }
  }
  template <typename T>
  bool operator()(const T* base_a, const T* extr_a, const T* base_b,
                  const T* extr_b, T* residual) const {
    T wa[3], wb[3];
    World(base_a, extr_a, point_a, wa);
    World(base_b, extr_b, point_b, wb);
    // The difference in camera a's optical frame, where the whitening of
    // the sensor's noise model is defined.
    const T d_world[3] = {wa[0] - wb[0], wa[1] - wb[1], wa[2] - wb[2]};
    T d_base[3], d_cam[3];
    if constexpr (kPlanar) {
      UnrotatePlanar(base_a, d_world, d_base);
    } else {
      UnrotateSixDof(base_a, d_world, d_base);
    }
    UnrotateSixDof(extr_a, d_base, d_cam);
    for (int i = 0; i < 3; ++i) {
      residual[i] = T(weight) * (T(whitening(i, 0)) * d_cam[0] +
                                 T(whitening(i, 1)) * d_cam[1] +
                                 T(whitening(i, 2)) * d_cam[2]);
    }
    return true;
  }
};

// Ceres refuses one parameter block twice in a residual, so a match between
// two frames of one camera, or two cameras of one frame, gets its own shape.
template <bool kPlanar>
struct SameCameraCost {
  MatchCost<kPlanar> cost;
  template <typename T>
  bool operator()(const T* base_a, const T* extr, const T* base_b, T* r) const {
    return cost(base_a, extr, base_b, extr, r);
  }
};
template <bool kPlanar>
struct SameFrameCost {
  MatchCost<kPlanar> cost;
  template <typename T>
  bool operator()(const T* base, const T* extr_a, const T* extr_b, T* r) const {
    return cost(base, extr_a, base, extr_b, r);
  }
};

// Holds the reference camera's position and optical-axis heading.
struct GaugeCost {
  Eigen::Vector3d translation_m;
  double heading_rad;
  template <typename T>
  bool operator()(const T* extr, T* r) const {
    const T z_axis[3] = {T(0), T(0), T(1)};
    T f[3];
    ceres::AngleAxisRotatePoint(extr, z_axis, f);
    const T c0 = T(std::cos(heading_rad)), s0 = T(std::sin(heading_rad));
    const T heading_error =
        ceres::atan2(c0 * f[1] - s0 * f[0], c0 * f[0] + s0 * f[1]);
    for (int i = 0; i < 3; ++i) {
      r[i] = (extr[3 + i] - T(translation_m[i])) / T(kGaugeSigma);
    }
    r[3] = heading_error / T(kGaugeSigma);
    return true;
  }
};

// Weak prior of an extrinsic towards its initial value.
struct ExtrinsicPriorCost {
  Eigen::Quaterniond rotation0;
  Eigen::Vector3d translation0;
  double sigma_rad, sigma_m;
  template <typename T>
  bool operator()(const T* extr, T* r) const {
    T q[4], q0_inv[4], dq[4], aa[3];
    ceres::AngleAxisToQuaternion(extr, q);
    q0_inv[0] = T(rotation0.w());
    q0_inv[1] = T(-rotation0.x());
    q0_inv[2] = T(-rotation0.y());
    q0_inv[3] = T(-rotation0.z());
    ceres::QuaternionProduct(q0_inv, q, dq);
    ceres::QuaternionToAngleAxis(dq, aa);
    for (int i = 0; i < 3; ++i) {
      r[i] = aa[i] / T(sigma_rad);
      r[3 + i] = (extr[3 + i] - T(translation0[i])) / T(sigma_m);
    }
    return true;
  }
};

Status CheckMatches(const std::vector<PointMatch>& matches, int num_frames,
                    int num_cameras) {
  for (size_t i = 0; i < matches.size(); ++i) {
    const PointMatch& m = matches[i];
    std::ostringstream where;
    where << "match " << i << " (frame " << m.frame_a << " camera "
          << m.camera_a << " <-> frame " << m.frame_b << " camera "
          << m.camera_b << "): ";
    if (m.frame_a < 0 || m.frame_a >= num_frames || m.frame_b < 0 ||
        m.frame_b >= num_frames) {
      return OutOfRangeError(where.str() + "frame index outside [0, " +
                             std::to_string(num_frames) + ")");
    }
    if (m.camera_a < 0 || m.camera_a >= num_cameras || m.camera_b < 0 ||
        m.camera_b >= num_cameras) {
      return OutOfRangeError(where.str() + "camera index outside [0, " +
                             std::to_string(num_cameras) + ")");
    }
    if (m.frame_a == m.frame_b && m.camera_a == m.camera_b) {
      return InvalidArgumentError(where.str() +
                                  "both sides are the same observation");
    }
    if (!m.point_a_m.allFinite() || !m.point_b_m.allFinite() ||
        !m.whitening.allFinite() || !std::isfinite(m.weight) || m.weight <= 0) {
      return InvalidArgumentError(where.str() +
                                  "non-finite point or weight <= 0");
    }
  }
  return Status::Ok();
}

}  // namespace

std::array<double, 6> ToAngleAxis(const Rigid3d& pose) {
  const Eigen::AngleAxisd aa(pose.rotation);
  const Eigen::Vector3d v = aa.axis() * aa.angle();
  return {v.x(),
          v.y(),
          v.z(),
          pose.translation.x(),
          pose.translation.y(),
          pose.translation.z()};
}

Rigid3d FromAngleAxis(const double* b) {
  const Eigen::Vector3d v(b[0], b[1], b[2]);
  const double angle = v.norm();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (angle > 0) q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
  return Rigid3d(q, Eigen::Vector3d(b[3], b[4], b[5]));
}

double DepthSigmaM(double depth_m) {
  const double d = depth_m - 0.4;
  return 0.0012 + 0.0019 * d * d;
}

double MatchWeight(double depth_a_m, double depth_b_m,
                   double reference_sigma_m) {
  const double sa = DepthSigmaM(depth_a_m), sb = DepthSigmaM(depth_b_m);
  return reference_sigma_m / std::sqrt(sa * sa + sb * sb);
}

Eigen::Matrix3d LiftedPointCovariance(const Eigen::Vector3d& point_m,
                                      double focal_px, double pixel_sigma_px) {
  const double range = point_m.norm();
  const Eigen::Vector3d u = point_m / std::max(range, 1e-9);
  const double axial =
      DepthSigmaM(point_m.z()) * range / std::max(point_m.z(), 1e-9);
  const double lateral = range * pixel_sigma_px / focal_px;
  return lateral * lateral * Eigen::Matrix3d::Identity() +
         (axial * axial - lateral * lateral) * u * u.transpose();
}

Eigen::Matrix3d MatchWhitening(const Eigen::Matrix3d& covariance_a,
                               const Eigen::Matrix3d& covariance_b,
                               const Eigen::Matrix3d& a_from_b_rotation,
                               double reference_sigma_m) {
  const Eigen::Matrix3d sigma =
      covariance_a +
      a_from_b_rotation * covariance_b * a_from_b_rotation.transpose();
  // inverse(sigma) = L L^T; |L^T d|^2 = d^T sigma^-1 d.
  const Eigen::LLT<Eigen::Matrix3d> llt(sigma.inverse());
  if (llt.info() != Eigen::Success) return Eigen::Matrix3d::Identity();
  return reference_sigma_m * Eigen::Matrix3d(llt.matrixL()).transpose();
}

double YawOf(const Eigen::Quaterniond& rotation) {
  const Eigen::Vector3d x = rotation * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

Status BundleOptions::Check() const {
  auto bad = [](const std::string& what) {
    return InvalidArgumentError("Invalid BundleOptions: " + what);
  };
  if (!(loss_scale_m > 0)) {
    return bad("loss_scale_m = " + std::to_string(loss_scale_m) +
               " violates loss_scale_m > 0");
  }
  if (loss != "huber" && loss != "cauchy" && loss != "none") {
    return bad("loss = " + loss + " is not one of huber, cauchy, none");
  }
  if (max_iterations < 1) return bad("max_iterations violates >= 1");
  if (num_threads < 1) return bad("num_threads violates >= 1");
  if (!(extrinsic_prior_sigma_m > 0) || !(extrinsic_prior_sigma_deg > 0)) {
    return bad("extrinsic prior sigmas violate > 0");
  }
  if (reference_camera < 0) return bad("reference_camera violates >= 0");
  return Status::Ok();
}

std::vector<double> MatchDistancesM(const std::vector<PointMatch>& matches,
                                    const BundleState& state) {
  std::vector<double> d;
  d.reserve(matches.size());
  for (const PointMatch& m : matches) {
    const Eigen::Vector3d wa =
        state.world_from_base[m.frame_a] *
        (state.base_from_camera[m.camera_a] * m.point_a_m);
    const Eigen::Vector3d wb =
        state.world_from_base[m.frame_b] *
        (state.base_from_camera[m.camera_b] * m.point_b_m);
    d.push_back((wa - wb).norm());
  }
  return d;
}

StatusOr<BundleSummary> BundleAdjust(const BundleOptions& options,
                                     const std::vector<PointMatch>& matches,
                                     BundleState* state) {
  RIR_RETURN_IF_ERROR(options.Check());
  const int num_frames = static_cast<int>(state->world_from_base.size());
  const int num_cameras = static_cast<int>(state->base_from_camera.size());
  RIR_RETURN_IF_ERROR(CheckMatches(matches, num_frames, num_cameras));
  if (options.optimize_extrinsics && num_cameras > 1 &&
      options.reference_camera >= num_cameras) {
    return OutOfRangeError("BundleAdjust: reference_camera " +
                           std::to_string(options.reference_camera) +
                           " but the rig has " + std::to_string(num_cameras) +
                           " cameras");
  }

  const int base_size = options.planar ? 3 : 6;
  std::vector<double> bases(static_cast<size_t>(num_frames) * base_size);
  for (int f = 0; f < num_frames; ++f) {
    const Rigid3d& pose = state->world_from_base[f];
    double* b = &bases[f * base_size];
    if (options.planar) {
      b[0] = pose.translation.x();
      b[1] = pose.translation.y();
      b[2] = YawOf(pose.rotation);
    } else {
      const auto aa = ToAngleAxis(pose);
      std::copy(aa.begin(), aa.end(), b);
    }
  }
  std::vector<std::array<double, 6>> extrinsics;
  for (const Rigid3d& e : state->base_from_camera) {
    extrinsics.push_back(ToAngleAxis(e));
  }

  // One loss shared by all matches; this function owns it, not the problem.
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.loss == "huber") {
    loss = std::make_unique<ceres::HuberLoss>(options.loss_scale_m);
  } else if (options.loss == "cauchy") {
    loss = std::make_unique<ceres::CauchyLoss>(options.loss_scale_m);
  }
  ceres::LossFunction* loss_ptr = loss.get();
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);

  auto add_match = [&](const PointMatch& m, auto planar_tag) {
    constexpr bool kPlanar = decltype(planar_tag)::value;
    constexpr int kB = kPlanar ? 3 : 6;
    MatchCost<kPlanar> cost{m.point_a_m, m.point_b_m, m.weight,
                            options.base_height_m, m.whitening};
    double* ba = &bases[m.frame_a * kB];
    double* bb = &bases[m.frame_b * kB];
    double* ea = extrinsics[m.camera_a].data();
    double* eb = extrinsics[m.camera_b].data();
    if (m.camera_a == m.camera_b) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<SameCameraCost<kPlanar>, 3, kB, 6,
                                          kB>(
              new SameCameraCost<kPlanar>{cost}),
          loss_ptr, ba, ea, bb);
    } else if (m.frame_a == m.frame_b) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<SameFrameCost<kPlanar>, 3, kB, 6, 6>(
              new SameFrameCost<kPlanar>{cost}),
          loss_ptr, ba, ea, eb);
    } else {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<MatchCost<kPlanar>, 3, kB, 6, kB, 6>(
              new MatchCost<kPlanar>(cost)),
          loss_ptr, ba, ea, bb, eb);
    }
  };
  for (const PointMatch& m : matches) {
    if (options.planar) {
      add_match(m, std::true_type{});
    } else {
      add_match(m, std::false_type{});
    }
  }

  const bool extrinsics_free = options.optimize_extrinsics;
  for (int c = 0; c < num_cameras; ++c) {
    double* e = extrinsics[c].data();
    if (!problem.HasParameterBlock(e)) continue;
    // Free 6-DoF bases: the whole rig's pose on the base is unobservable,
    // so the reference camera is held entirely.
    if (!extrinsics_free ||
        (!options.planar && c == options.reference_camera)) {
      problem.SetParameterBlockConstant(e);
      continue;
    }
    const Rigid3d& e0 = state->base_from_camera[c];
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ExtrinsicPriorCost, 6, 6>(
            new ExtrinsicPriorCost{
                e0.rotation, e0.translation,
                options.extrinsic_prior_sigma_deg * kDegToRad,
                options.extrinsic_prior_sigma_m}),
        nullptr, e);
    if (c == options.reference_camera) {
      const Eigen::Vector3d f = e0.rotation * Eigen::Vector3d::UnitZ();
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<GaugeCost, 4, 6>(
              new GaugeCost{e0.translation, std::atan2(f.y(), f.x())}),
          nullptr, e);
    }
  }

  std::set<int> fixed(options.fixed_frames.begin(), options.fixed_frames.end());
  if (options.fix_first_frame) fixed.insert(0);
  BundleSummary summary;
  summary.num_frames = num_frames;
  summary.num_matches = static_cast<int>(matches.size());
  for (int f = 0; f < num_frames; ++f) {
    double* b = &bases[f * base_size];
    if (!problem.HasParameterBlock(b)) continue;
    if (fixed.count(f)) {
      problem.SetParameterBlockConstant(b);
    } else {
      ++summary.num_variable_frames;
    }
  }

  if (!matches.empty()) {
    ceres::Solver::Options solver_options = internal::SparseSolverOptions(
        options.max_iterations, options.num_threads);
    solver_options.parameter_tolerance = 1e-10;
    ceres::Solver::Summary ceres_summary;
    ceres::Solve(solver_options, &problem, &ceres_summary);
    summary.initial_cost = ceres_summary.initial_cost;
    summary.final_cost = ceres_summary.final_cost;
    summary.iterations = static_cast<int>(ceres_summary.iterations.size());
    summary.termination =
        ceres::TerminationTypeToString(ceres_summary.termination_type);
    summary.time_s = ceres_summary.total_time_in_seconds;
    summary.brief = ceres_summary.BriefReport();
    if (ceres_summary.termination_type == ceres::FAILURE) {
      return InternalError("BundleAdjust: Ceres failed: " +
                           ceres_summary.message);
    }
  } else {
    summary.termination = "NO_MATCHES";
  }

  for (int f = 0; f < num_frames; ++f) {
    const double* b = &bases[f * base_size];
    state->world_from_base[f] =
        options.planar
            ? Pose2d{b[0], b[1], b[2]}.ToRigid3d(options.base_height_m)
            : FromAngleAxis(b);
  }
  for (int c = 0; c < num_cameras; ++c) {
    state->base_from_camera[c] = FromAngleAxis(extrinsics[c].data());
  }
  const std::vector<double> d = MatchDistancesM(matches, *state);
  double sum = 0, sum_in = 0;
  for (double x : d) {
    sum += x * x;
    if (x < 3 * options.loss_scale_m) {
      sum_in += x * x;
      ++summary.num_inliers;
    }
  }
  if (!d.empty()) summary.final_rmse_m = std::sqrt(sum / d.size());
  if (summary.num_inliers > 0) {
    summary.inlier_rmse_m = std::sqrt(sum_in / summary.num_inliers);
  }
  return summary;
}

}  // namespace rir::sfm
