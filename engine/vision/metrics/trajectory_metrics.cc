#include "engine/vision/metrics/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <tuple>

#include "engine/vision/geometry/rigid3_estimator.h"

namespace rir {
namespace {

// numpy.median: the mean of the two middle values for an even count.
double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  double median = values[mid];
  if (values.size() % 2 == 0) {
    median = 0.5 *
             (median + *std::max_element(values.begin(), values.begin() + mid));
  }
  return median;
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

double Rms(const std::vector<double>& v) {
  double sum_sq = 0.0;
  for (double x : v) sum_sq += x * x;
  return v.empty() ? 0.0 : std::sqrt(sum_sq / v.size());
}

// Indices of `t` sorted by timestamp (the Trajectory contract says sorted,
// but a metric should not silently depend on it).
std::vector<size_t> SortedIndices(const Trajectory& t) {
  std::vector<size_t> order(t.entries.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&t](size_t a, size_t b) {
    return t.entries[a].timestamp_s < t.entries[b].timestamp_s;
  });
  return order;
}

// Index (into t.entries) of the entry closest in time to `stamp_s`.
size_t ClosestIndex(const Trajectory& t, const std::vector<size_t>& order,
                    double stamp_s) {
  auto it = std::lower_bound(
      order.begin(), order.end(), stamp_s,
      [&t](size_t i, double s) { return t.entries[i].timestamp_s < s; });
  if (it == order.end()) return order.back();
  if (it == order.begin()) return *it;
  const size_t hi = *it, lo = *(it - 1);
  return stamp_s - t.entries[lo].timestamp_s <=
                 t.entries[hi].timestamp_s - stamp_s
             ? lo
             : hi;
}

template <typename T>
Status Violated(const char* options, const char* field, T value,
                const char* rule) {
  std::ostringstream m;
  m << "Invalid " << options << ". " << field << " = " << value
    << ". Violated constraint: " << rule;
  return InvalidArgumentError(m.str());
}

}  // namespace

std::vector<std::pair<size_t, size_t>> AssociateByTimestamp(
    const Trajectory& first, const Trajectory& second, double max_difference_s,
    double offset_s) {
  const std::vector<size_t> order = SortedIndices(second);
  // (difference, first time, second time, first index, second index), so
  // that ties are broken like Python's tuple sort in evaluate_ate.py.
  std::vector<std::tuple<double, double, double, size_t, size_t>> candidates;
  for (size_t a = 0; a < first.entries.size(); ++a) {
    const double t_a = first.entries[a].timestamp_s;
    auto it =
        std::lower_bound(order.begin(), order.end(), t_a - max_difference_s,
                         [&](size_t i, double s) {
                           return second.entries[i].timestamp_s + offset_s < s;
                         });
    for (; it != order.end(); ++it) {
      const double t_b = second.entries[*it].timestamp_s + offset_s;
      if (t_b - t_a >= max_difference_s) break;
      const double diff = std::abs(t_a - t_b);
      if (diff < max_difference_s) {
        candidates.emplace_back(diff, t_a, t_b, a, *it);
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<char> used_first(first.entries.size(), 0);
  std::vector<char> used_second(second.entries.size(), 0);
  std::vector<std::pair<size_t, size_t>> matches;
  for (const auto& [diff, t_a, t_b, a, b] : candidates) {
    if (used_first[a] || used_second[b]) continue;
    used_first[a] = used_second[b] = 1;
    matches.emplace_back(a, b);
  }
  std::sort(matches.begin(), matches.end());
  return matches;
}

Status AteOptions::Check() const {
  if (!(max_time_difference_s > 0)) {
    return Violated("AteOptions", "max_time_difference_s",
                    max_time_difference_s, "max_time_difference_s > 0");
  }
  if (!std::isfinite(time_offset_s)) {
    return Violated("AteOptions", "time_offset_s", time_offset_s,
                    "time_offset_s finite");
  }
  return Status::Ok();
}

StatusOr<AteResult> ComputeAte(const Trajectory& groundtruth,
                               const Trajectory& estimate,
                               const AteOptions& options) {
  RIR_RETURN_IF_ERROR(options.Check());
  const auto matches =
      AssociateByTimestamp(groundtruth, estimate, options.max_time_difference_s,
                           options.time_offset_s);
  if (matches.size() < 3) {
    std::ostringstream m;
    m << "ATE needs at least 3 pose pairs, but only " << matches.size()
      << " of " << estimate.entries.size() << " estimated and "
      << groundtruth.entries.size() << " ground-truth poses associate within "
      << options.max_time_difference_s << " s";
    return InvalidArgumentError(m.str());
  }
  std::vector<Eigen::Vector3d> gt_xyz, est_xyz;
  for (const auto& [g, e] : matches) {
    gt_xyz.push_back(groundtruth.entries[g].pose.translation);
    est_xyz.push_back(estimate.entries[e].pose.translation);
  }
  AteResult result;
  if (!FitRigid3d(est_xyz, gt_xyz, &result.groundtruth_from_estimate)) {
    return InvalidArgumentError(
        "ATE alignment is undetermined: the associated positions lie on one "
        "line");
  }
  result.num_pairs = matches.size();
  for (size_t i = 0; i < matches.size(); ++i) {
    result.errors_m.push_back(
        (gt_xyz[i] - result.groundtruth_from_estimate * est_xyz[i]).norm());
  }
  const std::vector<double>& e = result.errors_m;
  result.rmse_m = Rms(e);
  result.mean_m = Mean(e);
  result.median_m = Median(e);
  // numpy.std (population, ddof = 0) as the script prints it.
  result.std_m = std::sqrt(std::max(
      0.0, result.rmse_m * result.rmse_m - result.mean_m * result.mean_m));
  result.min_m = *std::min_element(e.begin(), e.end());
  result.max_m = *std::max_element(e.begin(), e.end());
  return result;
}

Status RpeOptions::Check() const {
  if (delta_frames < 1) {
    return Violated("RpeOptions", "delta_frames", delta_frames,
                    "delta_frames >= 1");
  }
  if (!(max_time_difference_s > 0)) {
    return Violated("RpeOptions", "max_time_difference_s",
                    max_time_difference_s, "max_time_difference_s > 0");
  }
  return Status::Ok();
}

StatusOr<RpeResult> ComputeRpe(const Trajectory& groundtruth,
                               const Trajectory& estimate,
                               const RpeOptions& options) {
  RIR_RETURN_IF_ERROR(options.Check());
  std::vector<double> trans_m, rot_rad;
  if (!groundtruth.entries.empty()) {
    const std::vector<size_t> gt_order = SortedIndices(groundtruth);
    const std::vector<size_t> est_order = SortedIndices(estimate);
    const size_t delta = static_cast<size_t>(options.delta_frames);
    for (size_t k = 0; k + delta < est_order.size(); ++k) {
      const Trajectory::Entry& e0 = estimate.entries[est_order[k]];
      const Trajectory::Entry& e1 = estimate.entries[est_order[k + delta]];
      const Trajectory::Entry& g0 =
          groundtruth
              .entries[ClosestIndex(groundtruth, gt_order, e0.timestamp_s)];
      const Trajectory::Entry& g1 =
          groundtruth
              .entries[ClosestIndex(groundtruth, gt_order, e1.timestamp_s)];
      if (std::abs(g0.timestamp_s - e0.timestamp_s) >
              options.max_time_difference_s ||
          std::abs(g1.timestamp_s - e1.timestamp_s) >
              options.max_time_difference_s) {
        continue;
      }
      const Rigid3d error = (e0.pose.Inverse() * e1.pose) *
                            (g0.pose.Inverse() * g1.pose).Inverse();
      trans_m.push_back(error.translation.norm());
      const double c = (error.rotation.toRotationMatrix().trace() - 1.0) / 2.0;
      rot_rad.push_back(std::acos(std::clamp(c, -1.0, 1.0)));
    }
  }
  if (trans_m.empty()) {
    std::ostringstream m;
    m << "RPE found no pair of estimated poses " << options.delta_frames
      << " frame(s) apart with ground truth within "
      << options.max_time_difference_s << " s at both ends ("
      << estimate.entries.size() << " estimated, " << groundtruth.entries.size()
      << " ground-truth poses)";
    return InvalidArgumentError(m.str());
  }
  RpeResult r;
  r.num_pairs = trans_m.size();
  r.translation_rmse_m = Rms(trans_m);
  r.translation_mean_m = Mean(trans_m);
  r.translation_median_m = Median(trans_m);
  constexpr double kDeg = 180.0 / M_PI;
  r.rotation_rmse_deg = Rms(rot_rad) * kDeg;
  r.rotation_mean_deg = Mean(rot_rad) * kDeg;
  r.rotation_median_deg = Median(rot_rad) * kDeg;
  return r;
}

}  // namespace rir
