#include "plugins/sfm/pose_graph/pose_graph.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <set>

#include "plugins/sfm/pipeline/bundle_adjustment.h"
#include "plugins/sfm/pipeline/ceres_options.h"

namespace rir::sfm {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Residual of a planar measurement (tx, ty, yaw) between bases a and b,
// each (x, y, yaw): the relative pose of b in a minus the measurement.
struct PlanarCost {
  double tx, ty, yaw, w_t, w_r;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const T c = ceres::cos(a[2]), s = ceres::sin(a[2]);
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    r[0] = (c * dx + s * dy - T(tx)) * T(w_t);
    r[1] = (-s * dx + c * dy - T(ty)) * T(w_t);
    const T d = b[2] - a[2] - T(yaw);
    r[2] = ceres::atan2(ceres::sin(d), ceres::cos(d)) * T(w_r);
    return true;
  }
};

// The same for 6-DoF bases (angle-axis, translation): translation error in
// a's frame and the angle-axis of measured^-1 * relative.
struct SixDofCost {
  double q_m[4];  // measured rotation (w, x, y, z)
  double t_m[3];
  double w_t, w_r;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const T minus_a[3] = {-a[0], -a[1], -a[2]};
    const T dt[3] = {b[3] - a[3], b[4] - a[4], b[5] - a[5]};
    T t_rel[3];
    ceres::AngleAxisRotatePoint(minus_a, dt, t_rel);
    for (int i = 0; i < 3; ++i) r[i] = (t_rel[i] - T(t_m[i])) * T(w_t);
    T qa_inv[4], qb[4], q_rel[4], q_err[4];
    ceres::AngleAxisToQuaternion(minus_a, qa_inv);
    ceres::AngleAxisToQuaternion(b, qb);
    ceres::QuaternionProduct(qa_inv, qb, q_rel);
    const T qm_inv[4] = {T(q_m[0]), T(-q_m[1]), T(-q_m[2]), T(-q_m[3])};
    ceres::QuaternionProduct(qm_inv, q_rel, q_err);
    T aa[3];
    ceres::QuaternionToAngleAxis(q_err, aa);
    for (int i = 0; i < 3; ++i) r[3 + i] = aa[i] * T(w_r);
    return true;
  }
};

bool Finite(const Rigid3d& p) {
  return p.translation.allFinite() && p.rotation.coeffs().allFinite();
}

}  // namespace

Status LoopGateOptions::Check() const {
  auto bad = [](const std::string& what) {
    return InvalidArgumentError("Invalid LoopGateOptions: " + what);
  };
  if (first_gap_frames < 1) return bad("first_gap_frames must be >= 1");
  if (!(gap_step > 1)) return bad("gap_step must be > 1");
  if (!(tolerance_m > 0)) return bad("tolerance_m must be > 0");
  if (!(tolerance_per_m >= 0)) return bad("tolerance_per_m must be >= 0");
  if (!(tolerance_deg > 0)) return bad("tolerance_deg must be > 0");
  if (!(bridge_margin >= 1)) return bad("bridge_margin must be >= 1");
  return Status::Ok();
}

Status PoseGraphOptions::Check() const {
  auto bad = [](const std::string& what) {
    return InvalidArgumentError("Invalid PoseGraphOptions: " + what);
  };
  if (!(translation_sigma_m > 0)) return bad("translation_sigma_m must be > 0");
  if (!(rotation_sigma_deg > 0)) return bad("rotation_sigma_deg must be > 0");
  if (!(loss_scale > 0)) return bad("loss_scale must be > 0");
  if (!(odometry_loss_scale > 0)) {
    return bad("odometry_loss_scale must be > 0");
  }
  if (rounds < 1) return bad("rounds must be >= 1");
  if (!(scale_step >= 1)) return bad("scale_step must be >= 1");
  if (max_iterations < 1) return bad("max_iterations must be >= 1");
  return Status::Ok();
}

PoseGraphError EdgeError(const PoseGraphEdge& edge, bool planar,
                         const Rigid3d& world_from_base_a,
                         const Rigid3d& world_from_base_b) {
  const Rigid3d relative = world_from_base_a.Inverse() * world_from_base_b;
  PoseGraphError e;
  if (planar) {
    const Eigen::Vector3d d =
        relative.translation - edge.base_a_from_base_b.translation;
    e.translation_m = d.head<2>().norm();
    const double dyaw =
        YawOf(relative.rotation) - YawOf(edge.base_a_from_base_b.rotation);
    e.rotation_deg =
        std::abs(std::atan2(std::sin(dyaw), std::cos(dyaw))) / kDegToRad;
  } else {
    e.translation_m =
        (relative.translation - edge.base_a_from_base_b.translation).norm();
    e.rotation_deg = RotationDistanceDeg(relative, edge.base_a_from_base_b);
  }
  return e;
}

StatusOr<PoseGraphSummary> OptimizePoseGraph(
    const PoseGraphOptions& options, const std::vector<PoseGraphEdge>& edges,
    const std::vector<int>& fixed_frames,
    std::vector<std::optional<Rigid3d>>* world_from_base) {
  RIR_RETURN_IF_ERROR(options.Check());
  const auto start = std::chrono::steady_clock::now();
  const int num_frames = static_cast<int>(world_from_base->size());
  const int size = options.planar ? 3 : 6;
  std::vector<double> params(static_cast<size_t>(num_frames) * size, 0.0);
  for (int f = 0; f < num_frames; ++f) {
    const auto& pose = (*world_from_base)[f];
    if (!pose) continue;
    if (!Finite(*pose)) {
      return InvalidArgumentError("OptimizePoseGraph: frame " +
                                  std::to_string(f) + " has a non-finite pose");
    }
    double* p = &params[static_cast<size_t>(f) * size];
    if (options.planar) {
      p[0] = pose->translation.x();
      p[1] = pose->translation.y();
      p[2] = YawOf(pose->rotation);
    } else {
      const auto v = ToAngleAxis(*pose);
      std::copy(v.begin(), v.end(), p);
    }
  }

  // The problem does not own the loss: its scale changes from round to
  // round through the wrapper.
  ceres::LossFunctionWrapper loss(nullptr, ceres::TAKE_OWNERSHIP);
  ceres::HuberLoss odometry_loss(options.odometry_loss_scale);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  PoseGraphSummary summary;
  bool any_loop = false;
  const double w_r_unit = 1.0 / (options.rotation_sigma_deg * kDegToRad);
  const double w_t_unit = 1.0 / options.translation_sigma_m;
  for (size_t i = 0; i < edges.size(); ++i) {
    const PoseGraphEdge& e = edges[i];
    if (e.frame_a < 0 || e.frame_a >= num_frames || e.frame_b < 0 ||
        e.frame_b >= num_frames || e.frame_a == e.frame_b) {
      return OutOfRangeError("OptimizePoseGraph: edge " + std::to_string(i) +
                             " joins frames " + std::to_string(e.frame_a) +
                             " and " + std::to_string(e.frame_b) + " of " +
                             std::to_string(num_frames));
    }
    if (!Finite(e.base_a_from_base_b) || !(e.weight > 0)) {
      return InvalidArgumentError("OptimizePoseGraph: edge " +
                                  std::to_string(i) +
                                  " has a non-finite measurement or weight");
    }
    if (!(*world_from_base)[e.frame_a] || !(*world_from_base)[e.frame_b]) {
      continue;
    }
    double* pa = &params[static_cast<size_t>(e.frame_a) * size];
    double* pb = &params[static_cast<size_t>(e.frame_b) * size];
    const Rigid3d& m = e.base_a_from_base_b;
    if (options.planar) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PlanarCost, 3, 3, 3>(new PlanarCost{
              m.translation.x(), m.translation.y(), YawOf(m.rotation),
              e.weight * w_t_unit, e.weight * w_r_unit}),
          e.loop ? static_cast<ceres::LossFunction*>(&loss) : &odometry_loss,
          pa, pb);
    } else {
      SixDofCost cost{
          {m.rotation.w(), m.rotation.x(), m.rotation.y(), m.rotation.z()},
          {m.translation.x(), m.translation.y(), m.translation.z()},
          e.weight * w_t_unit,
          e.weight * w_r_unit};
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<SixDofCost, 6, 6, 6>(
              new SixDofCost(cost)),
          e.loop ? static_cast<ceres::LossFunction*>(&loss) : &odometry_loss,
          pa, pb);
    }
    ++summary.num_edges;
    any_loop = any_loop || e.loop;
  }
  std::set<int> fixed(fixed_frames.begin(), fixed_frames.end());
  for (int f = 0; f < num_frames; ++f) {
    double* p = &params[static_cast<size_t>(f) * size];
    if (!problem.HasParameterBlock(p)) continue;
    if (fixed.count(f)) {
      problem.SetParameterBlockConstant(p);
    } else {
      ++summary.num_variable_frames;
    }
  }

  if (summary.num_edges > 0 && summary.num_variable_frames > 0) {
    const ceres::Solver::Options so = internal::SparseSolverOptions(
        options.max_iterations, options.num_threads);
    double scale =
        options.loss_scale * std::pow(options.scale_step, options.rounds - 1);
    // The rounds only change the loops' loss: without loops (the gate's
    // first stage, odometry alone) one solve is the answer.
    const int rounds = any_loop ? options.rounds : 1;
    for (int round = 0; round < rounds; ++round) {
      loss.Reset(new ceres::CauchyLoss(scale), ceres::TAKE_OWNERSHIP);
      ceres::Solver::Summary s;
      ceres::Solve(so, &problem, &s);
      if (s.termination_type == ceres::FAILURE) {
        return InternalError("OptimizePoseGraph: Ceres failed in round " +
                             std::to_string(round) + ": " + s.message);
      }
      if (round == 0) summary.initial_cost = s.initial_cost;
      summary.final_cost = s.final_cost;
      summary.iterations += static_cast<int>(s.iterations.size());
      summary.termination = ceres::TerminationTypeToString(s.termination_type);
      ++summary.rounds;
      scale /= options.scale_step;
    }
  } else {
    summary.termination = "NO_EDGES";
  }

  for (int f = 0; f < num_frames; ++f) {
    auto& pose = (*world_from_base)[f];
    const double* p = &params[static_cast<size_t>(f) * size];
    if (!pose || !problem.HasParameterBlock(const_cast<double*>(p))) continue;
    pose = options.planar
               ? Pose2d{p[0], p[1], p[2]}.ToRigid3d(options.base_height_m)
               : FromAngleAxis(p);
  }
  summary.time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return summary;
}

}  // namespace rir::sfm
