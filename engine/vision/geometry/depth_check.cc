#include "engine/vision/geometry/depth_check.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace rir {
namespace {

// Cells of `from` (camera `cam_from`) warped into `to` with to_from_from.
DepthCheckCounts Warp(const Camera& cam_from, const CoarseDepth& from,
                      const Camera& cam_to, const CoarseDepth& to,
                      const Rigid3d& to_from_from, const DepthCheckOptions& o) {
  DepthCheckCounts counts;
  const Eigen::Matrix3d r = to_from_from.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = to_from_from.translation;
  const int rows_to = to.min_med_max.rows, cols_to = to.min_med_max.cols;
  for (int i = 0; i < from.min_med_max.rows; ++i) {
    const cv::Vec3f* row = from.min_med_max.ptr<cv::Vec3f>(i);
    const double v = (i + 0.5) * from.cell_px - 0.5;
    for (int j = 0; j < from.min_med_max.cols; ++j) {
      const double z = row[j][1];
      if (z <= 0) continue;
      const double u = (j + 0.5) * from.cell_px - 0.5;
      const Eigen::Vector3d x(z * (u - cam_from.cx) / cam_from.fx,
                              z * (v - cam_from.cy) / cam_from.fy, z);
      const Eigen::Vector3d y = r * x + t;
      if (y.z() <= 1e-3) continue;
      const double ut = cam_to.fx * y.x() / y.z() + cam_to.cx;
      const double vt = cam_to.fy * y.y() / y.z() + cam_to.cy;
      const int jt = static_cast<int>(std::floor((ut + 0.5) / to.cell_px));
      const int it = static_cast<int>(std::floor((vt + 0.5) / to.cell_px));
      if (jt < 0 || it < 0 || jt >= cols_to || it >= rows_to) continue;
      const cv::Vec3f& obs = to.min_med_max.at<cv::Vec3f>(it, jt);
      if (obs[1] <= 0) continue;
      ++counts.overlap;
      const double tol = o.abs_tolerance_m + o.rel_tolerance * y.z();
      if (y.z() < obs[0] - tol) {
        ++counts.violation;
      } else if (y.z() <= obs[2] + tol) {
        ++counts.agree;
      }
    }
  }
  return counts;
}

std::string Judge(const char* name, const DepthCheckCounts& c,
                  const DepthCheckOptions& o) {
  if (c.overlap < o.min_overlap_cells) return "";
  std::ostringstream m;
  if (c.agree_fraction() < o.min_agree_fraction) {
    m << "depth check " << name << ": " << c.agree << " of " << c.overlap
      << " cells agree < min_agree_fraction " << o.min_agree_fraction;
  } else if (c.violation_fraction() > o.max_violation_fraction) {
    m << "depth check " << name << ": " << c.violation << " of " << c.overlap
      << " cells in free space > max_violation_fraction "
      << o.max_violation_fraction;
  }
  return m.str();
}

}  // namespace

CoarseDepth MakeCoarseDepth(const cv::Mat& depth_m, int target_cols) {
  CoarseDepth out;
  if (depth_m.empty() || depth_m.type() != CV_32FC1) return out;
  out.cell_px = std::max(
      1, static_cast<int>(std::lround(depth_m.cols / double(target_cols))));
  const int cell = out.cell_px;
  const int rows = depth_m.rows / cell, cols = depth_m.cols / cell;
  out.min_med_max = cv::Mat(rows, cols, CV_32FC3, cv::Scalar::all(0));
  std::vector<float> valid;
  valid.reserve(cell * cell);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      valid.clear();
      for (int y = i * cell; y < (i + 1) * cell; ++y) {
        const float* d = depth_m.ptr<float>(y) + j * cell;
        for (int x = 0; x < cell; ++x) {
          if (d[x] > 0 && std::isfinite(d[x])) valid.push_back(d[x]);
        }
      }
      if (2 * valid.size() < static_cast<size_t>(cell * cell)) continue;
      const auto mid = valid.begin() + valid.size() / 2;
      std::nth_element(valid.begin(), mid, valid.end());
      const auto [lo, hi] = std::minmax_element(valid.begin(), valid.end());
      out.min_med_max.at<cv::Vec3f>(i, j) = cv::Vec3f(*lo, *mid, *hi);
    }
  }
  return out;
}

namespace {

// The cell-count settings both checks share; `extra` adds a check of the
// caller's own (empty message = fine).
Status CheckCellOptions(const char* what, double abs_tolerance_m,
                        double rel_tolerance, int min_overlap_cells,
                        double min_agree_fraction,
                        double max_violation_fraction,
                        const std::string& extra = "") {
  std::ostringstream m;
  if (!(abs_tolerance_m >= 0) || !(rel_tolerance >= 0)) {
    m << "tolerances must be >= 0 (abs_tolerance_m = " << abs_tolerance_m
      << ", rel_tolerance = " << rel_tolerance << ")";
  } else if (min_overlap_cells < 1) {
    m << "min_overlap_cells = " << min_overlap_cells << " must be >= 1";
  } else if (!extra.empty()) {
    m << extra;
  } else if (!(min_agree_fraction >= 0 && min_agree_fraction <= 1) ||
             !(max_violation_fraction >= 0 && max_violation_fraction <= 1)) {
    m << "fractions must be in [0, 1] (min_agree_fraction = "
      << min_agree_fraction
      << ", max_violation_fraction = " << max_violation_fraction << ")";
  } else {
    return Status::Ok();
  }
  return InvalidArgumentError(std::string("Invalid ") + what + ": " + m.str());
}

}  // namespace

Status DepthCheckOptions::Check() const {
  return CheckCellOptions("DepthCheckOptions", abs_tolerance_m, rel_tolerance,
                          min_overlap_cells, min_agree_fraction,
                          max_violation_fraction);
}

DepthCheckResult CheckDepthConsistency(const Camera& camera_a,
                                       const CoarseDepth& a,
                                       const Camera& camera_b,
                                       const CoarseDepth& b,
                                       const Rigid3d& a_from_b,
                                       const DepthCheckOptions& options) {
  DepthCheckResult result;
  if (a.empty() || b.empty()) return result;
  result.b_in_a = Warp(camera_b, b, camera_a, a, a_from_b, options);
  result.a_in_b = Warp(camera_a, a, camera_b, b, a_from_b.Inverse(), options);
  result.failure = Judge("b in a", result.b_in_a, options);
  if (result.failure.empty()) {
    result.failure = Judge("a in b", result.a_in_b, options);
  }
  result.passed = result.failure.empty();
  return result;
}

Status RigCheckOptions::Check() const {
  return CheckCellOptions(
      "RigCheckOptions", abs_tolerance_m, rel_tolerance, min_overlap_cells,
      min_agree_fraction, max_violation_fraction,
      min_pooled_cells < 1 ? "min_pooled_cells = " +
                                 std::to_string(min_pooled_cells) +
                                 " must be >= 1"
                           : "");
}

RigCheckResult CheckRigConsistency(const Rig& rig,
                                   const std::vector<CoarseDepth>& coarse_a,
                                   const std::vector<CoarseDepth>& coarse_b,
                                   int camera_a, int camera_b,
                                   const Rigid3d& a_from_b,
                                   const RigCheckOptions& options) {
  RigCheckResult result;
  const int n = static_cast<int>(rig.cameras.size());
  if (static_cast<int>(coarse_a.size()) != n ||
      static_cast<int>(coarse_b.size()) != n || camera_a < 0 || camera_b < 0 ||
      camera_a >= n || camera_b >= n) {
    return result;  // no coarse maps (or a foreign rig): nothing to judge
  }
  const Rigid3d base_a_from_base_b =
      rig.cameras[camera_a].base_from_camera * a_from_b *
      rig.cameras[camera_b].base_from_camera.Inverse();
  DepthCheckOptions cell;
  cell.abs_tolerance_m = options.abs_tolerance_m;
  cell.rel_tolerance = options.rel_tolerance;
  for (int k = 0; k < n; ++k) {
    for (int l = 0; l < n; ++l) {
      if (k == camera_a && l == camera_b) continue;
      if (coarse_a[k].empty() || coarse_b[l].empty()) continue;
      const Rigid3d k_from_l = rig.cameras[k].base_from_camera.Inverse() *
                               base_a_from_base_b *
                               rig.cameras[l].base_from_camera;
      const DepthCheckResult d =
          CheckDepthConsistency(rig.cameras[k], coarse_a[k], rig.cameras[l],
                                coarse_b[l], k_from_l, cell);
      DepthCheckCounts mine;
      for (const DepthCheckCounts* c : {&d.b_in_a, &d.a_in_b}) {
        if (c->overlap < options.min_overlap_cells) continue;
        mine.overlap += c->overlap;
        mine.agree += c->agree;
        mine.violation += c->violation;
      }
      if (mine.overlap == 0) continue;
      ++result.camera_pairs;
      result.pooled.overlap += mine.overlap;
      result.pooled.agree += mine.agree;
      result.pooled.violation += mine.violation;
      if (mine.agree_fraction() < result.worst_agree_fraction) {
        result.worst_agree_fraction = mine.agree_fraction();
        result.worst_camera_a = k;
        result.worst_camera_b = l;
      }
    }
  }
  if (result.pooled.overlap < options.min_pooled_cells) return result;
  std::ostringstream m;
  if (result.pooled.agree_fraction() < options.min_agree_fraction) {
    m << "rig check: " << result.pooled.agree << " of " << result.pooled.overlap
      << " cells of " << result.camera_pairs
      << " other camera pairs agree < min_agree_fraction "
      << options.min_agree_fraction;
  } else if (result.pooled.violation_fraction() >
             options.max_violation_fraction) {
    m << "rig check: " << result.pooled.violation << " of "
      << result.pooled.overlap << " cells of " << result.camera_pairs
      << " other camera pairs in free space > max_violation_fraction "
      << options.max_violation_fraction;
  }
  result.failure = m.str();
  result.passed = result.failure.empty();
  return result;
}

}  // namespace rir
