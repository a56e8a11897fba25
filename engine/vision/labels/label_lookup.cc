#include "engine/vision/labels/label_lookup.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "engine/vision/camera_model.h"
#include "engine/vision/geometry/surface_normals.h"

namespace rir {
namespace {

Status CheckView(const LookupView& view, const char* role, bool labels) {
  if (view.camera == nullptr) {
    return InvalidArgumentError(std::string(role) + " view has no camera");
  }
  RIR_RETURN_IF_ERROR(CheckDepthImage(*view.camera, view.depth_m, role));
  const cv::Size size = view.depth_m.size();
  if (!view.color.empty() &&
      (view.color.size() != size || view.color.type() != CV_8UC3)) {
    return InvalidArgumentError(std::string(role) + " colour of camera " +
                                view.camera->name +
                                " is not CV_8UC3 of the depth's size");
  }
  if (!view.normals.empty() &&
      (view.normals.size() != size || view.normals.type() != CV_32FC3)) {
    return InvalidArgumentError(std::string(role) + " normals of camera " +
                                view.camera->name +
                                " are not CV_32FC3 of the depth's size");
  }
  if (labels &&
      (view.labels.size() != size || view.labels.type() != CV_32SC1)) {
    return InvalidArgumentError(std::string(role) + " labels of camera " +
                                view.camera->name +
                                " are not CV_32SC1 of the depth's size");
  }
  return Status::Ok();
}

// The source depth at (us, vs): bilinear between the four pixels around it
// when they hold depths within kSmoothJump of each other (one surface), else
// the nearest pixel's (row, col). On a floor seen at a grazing angle the
// depth changes by several percent from one pixel to the next (6.7 % at
// 4 m from a camera 0.5 m high, f = 120 px), so the nearest pixel's depth
// alone misses the point's by more than the tolerance (label_lookup_test:
// 95.6 % of a grazing floor up to 8 m transferred, 99.8 % interpolated). Across
// a larger jump (an occluding edge) interpolating would invent a surface.
constexpr double kSmoothJump = kOneSurfaceJump;

// The projection (us, vs) of a point into a source image, in the image
// (us, vs >= -0.5): its nearest pixel (row, col) and the top-left pixel
// (y0, x0) of the four around it (floor; -1 left of or above the centre
// of pixel 0). Computed once per point, without std::floor: the build
// targets plain x86-64, where floor is a library call.
struct Projection {
  double us, vs;
  int x0, y0, col, row;
};

inline Projection Project(double us, double vs) {
  // us + 1 > 0.5, so truncation is floor.
  const int x0 = static_cast<int>(us + 1.0) - 1;
  const int y0 = static_cast<int>(vs + 1.0) - 1;
  return {us,
          vs,
          x0,
          y0,
          x0 + (us - x0 >= 0.5 ? 1 : 0),
          y0 + (vs - y0 >= 0.5 ? 1 : 0)};
}

// The source depth at the projection: bilinear between the four pixels
// around it when they hold depths within kSmoothJump of each other (one
// surface), else the nearest pixel's.
[[gnu::always_inline]] inline double SourceDepth(const cv::Mat& depth,
                                                 const Projection& p) {
  const int x0 = p.x0, y0 = p.y0;
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < depth.cols && y0 + 1 < depth.rows) {
    const float* r0 = depth.ptr<float>(y0);
    const float* r1 = depth.ptr<float>(y0 + 1);
    const double d00 = r0[x0], d01 = r0[x0 + 1], d10 = r1[x0], d11 = r1[x0 + 1];
    const double lo = std::min(std::min(d00, d01), std::min(d10, d11));
    const double hi = std::max(std::max(d00, d01), std::max(d10, d11));
    if (lo > 0.0 && hi <= std::numeric_limits<double>::max() &&
        hi - lo <= kSmoothJump * lo) {
      const double a = p.us - x0, b = p.vs - y0;
      return (1 - b) * ((1 - a) * d00 + a * d01) +
             b * ((1 - a) * d10 + a * d11);
    }
  }
  return depth.ptr<float>(p.row)[p.col];
}

// The source pixel standing for a point at depth z projecting to p: the
// nearest pixel when the source depth there (SourceDepth) agrees with z
// within tol; false when it is valid but disagrees (the source sees another
// surface there); when it has no depth, the closest of its eight neighbours
// whose own depth agrees, if any. Looking at neighbours also past a
// disagreeing depth would guess across occluding edges (office: same
// recall, more bleed).
[[gnu::always_inline]] inline bool MatchPixel(const cv::Mat& depth,
                                              const Projection& p, double z,
                                              double tol, int* row, int* col) {
  *row = p.row, *col = p.col;
  const double ds = SourceDepth(depth, p);
  if (ds > 0.0) return std::abs(ds - z) <= tol;
  double best = std::numeric_limits<double>::infinity();
  int best_r = -1, best_c = -1;
  for (int dr = -1; dr <= 1; ++dr) {
    const int r = p.row + dr;
    if (r < 0 || r >= depth.rows) continue;
    const float* d_row = depth.ptr<float>(r);
    for (int dc = -1; dc <= 1; ++dc) {
      const int c = p.col + dc;
      if ((dr == 0 && dc == 0) || c < 0 || c >= depth.cols) continue;
      const double dn = d_row[c];
      if (!(dn > 0.0) || !(std::abs(dn - z) <= tol)) continue;
      const double dist = (c - p.us) * (c - p.us) + (r - p.vs) * (r - p.vs);
      if (dist < best) best = dist, best_r = r, best_c = c;
    }
  }
  if (best_r < 0) return false;
  *row = best_r, *col = best_c;
  return true;
}

// Calls fn(v, u, row, col) for every target pixel (v, u) whose 3D point the
// source sees at its pixel (row, col) (the geometric part of the header's
// contract: depth range, image bounds, depth agreement).
// The source saw through target point (z in the source frame) at
// projection (us, vs): the four source pixels around it have valid depth,
// all farther than z + tol. Four, so that a projection next to a depth edge
// of the source (where the nearest pixel may be the far side) is not
// counted as free.
bool SeenThrough(const cv::Mat& depth, const Projection& p, double z,
                 double tol) {
  const int c0 = p.x0, r0 = p.y0;
  if (c0 < 0 || r0 < 0 || c0 + 1 >= depth.cols || r0 + 1 >= depth.rows) {
    return false;
  }
  for (int r = r0; r <= r0 + 1; ++r) {
    const float* row = depth.ptr<float>(r);
    for (int c = c0; c <= c0 + 1; ++c) {
      if (!(row[c] > z + tol) || !std::isfinite(row[c])) return false;
    }
  }
  return true;
}

// The facing test (header: "the source faces the point's surface"). A
// surface is seen only from its front: a camera behind the plane of a
// target point's surface cannot have seen that point, however well the
// depths agree. Depth alone cannot tell the two faces of a thin wall apart
// (two rooms sharing a wall: the other room's view sees the back face at
// the depth of the front one and votes its wall's label on this one;
// meeting place, GT poses: 13 % of the bg+fgwarp labels). The point fails
// when the two cameras lie on opposite sides of its plane, the target by
// more than kTargetMargin and the source by more than kSourceMargin
// (sines of the angle between the camera's ray and the plane). The target
// margin says the normal is trustworthy: seen nearly edge-on, the target's
// own depth cannot give it. The source's is small: the other room's views
// that vote most look along the shared wall from a few metres (meeting
// place: a lobby view 2.5 m along the lobby's wall sees it 12 degrees off
// its plane and votes the lobby's label on the boardroom's face).
constexpr double kTargetMargin = 0.2;   // about 11.5 degrees
constexpr double kSourceMargin = 0.05;  // about 3 degrees

// fn(v, u, row, col) for every target pixel the source sees; with
// kFindFree, free_fn(v, u) for every one it saw through (SeenThrough): only
// test-time lookups want it, training's label transfer skips the test;
// depth_fn(v, u) for every one whose depth agrees, before the facing test.
template <bool kFindFree, typename Fn, typename FreeFn, typename DepthFn>
void ForEachSeenPixel(const LookupView& source, const LookupView& target,
                      const DepthTolerance& tolerance, Fn&& fn,
                      FreeFn&& free_fn, DepthFn&& depth_fn) {
  const Camera& s = *source.camera;
  const Camera& t = *target.camera;
  // source_from_target, applied to X_t = d * ray(u, v): d * (R ray) + tr,
  // with R ray = R.col(0) x(u) + R.col(1) y(v) + R.col(2).
  const Rigid3d source_from_target =
      source.world_from_camera.Inverse() * target.world_from_camera;
  const Eigen::Matrix3d r = source_from_target.rotation.toRotationMatrix();
  const Eigen::Vector3d tr = source_from_target.translation;
  // R.col(0) x(u) per target column, so a pixel costs three multiply-adds.
  const int cols = target.depth_m.cols;
  std::vector<Eigen::Vector3d> column_ray(static_cast<size_t>(cols));
  for (int u = 0; u < cols; ++u) {
    column_ray[static_cast<size_t>(u)] = r.col(0) * ((u - t.cx) / t.fx);
  }
  // The facing test's inputs: the target's normals (given, or computed
  // here when the target has none), its rays' x per column and the source
  // centre in the target frame.
  // Computed here only once a pixel passes the depth test: most pairs of
  // a place's views see nothing of each other, and the normals cost more
  // than such a lookup (annotation/README.md, "Label transfer cost").
  cv::Mat own_normals;
  const cv::Mat* normals =
      tolerance.facing && !target.normals.empty() ? &target.normals : nullptr;
  std::vector<double> target_x(static_cast<size_t>(cols));
  for (int u = 0; u < cols; ++u) {
    target_x[static_cast<size_t>(u)] = (u - t.cx) / t.fx;
  }
  const Eigen::Vector3d c = source_from_target.Inverse().translation;
  // Projections outside [-0.5, size - 0.5) have no nearest pixel.
  const double u_max = s.width - 0.5, v_max = s.height - 0.5;
  const double z_min = s.depth_min_m, z_max = s.depth_max_m;
  for (int v = 0; v < target.depth_m.rows; ++v) {
    const float* d_row = target.depth_m.ptr<float>(v);
    const Eigen::Vector3d row_ray = r.col(1) * ((v - t.cy) / t.fy) + r.col(2);
    const double target_y = (v - t.cy) / t.fy;
    const cv::Vec3f* n_row =
        normals != nullptr ? normals->ptr<cv::Vec3f>(v) : nullptr;
    for (int u = 0; u < cols; ++u) {
      const double d = d_row[u];
      // Also rejects NaN and infinity.
      if (!(d > 0.0 && d <= std::numeric_limits<double>::max())) continue;
      const Eigen::Vector3d& cr = column_ray[static_cast<size_t>(u)];
      const double z = d * (row_ray.z() + cr.z()) + tr.z();
      if (!(z >= z_min) || !(z <= z_max)) continue;
      const double inv_z = 1.0 / z;
      const double us =
          s.fx * (d * (row_ray.x() + cr.x()) + tr.x()) * inv_z + s.cx;
      const double vs =
          s.fy * (d * (row_ray.y() + cr.y()) + tr.y()) * inv_z + s.cy;
      if (!(us >= -0.5 && vs >= -0.5 && us < u_max && vs < v_max)) continue;
      const Projection p = Project(us, vs);
      // Relative to the nearer of the two depths: a far source (3 % of 4 m
      // is 12 cm) would otherwise let a book standing 10 cm in front of a
      // shelf's side, which a near target sees at 0.6 m, vote "book" on it
      // (office, GT poses: up to 14 % of a book's id on the shelf).
      const double tol =
          std::max(tolerance.relative * std::min(z, d), tolerance.absolute_m);
      int row, col;
      if (!MatchPixel(source.depth_m, p, z, tol, &row, &col)) {
        if constexpr (kFindFree) {
          if (SeenThrough(source.depth_m, p, z, tol)) free_fn(v, u);
        }
        continue;
      }
      depth_fn(v, u);
      if (!tolerance.facing) {
        fn(v, u, row, col);
        continue;
      }
      if (n_row == nullptr) {
        own_normals = SurfaceNormals(t, target.depth_m);
        normals = &own_normals;
        n_row = normals->ptr<cv::Vec3f>(v);
      }
      const cv::Vec3f& n = n_row[u];
      // The point in the target frame, d (x, y, 1), and the source
      // centre c seen from it; n is a unit vector facing the target.
      const double px = d * target_x[static_cast<size_t>(u)];
      const double py = d * target_y;
      const double ox = c.x() - px, oy = c.y() - py, oz = c.z() - d;
      const double to_target = -(n[0] * px + n[1] * py + n[2] * d);
      const double to_source = n[0] * ox + n[1] * oy + n[2] * oz;
      if (to_source < 0.0 &&
          to_target * to_target >
              kTargetMargin * kTargetMargin * (px * px + py * py + d * d) &&
          to_source * to_source >
              kSourceMargin * kSourceMargin * (ox * ox + oy * oy + oz * oz)) {
        continue;
      }
      fn(v, u, row, col);
    }
  }
}

}  // namespace

StatusOr<int64_t> LookUpLabels(const LookupView& source,
                               const LookupView& target,
                               const LookupOptions& options, cv::Mat* out,
                               cv::Mat* depth_agrees) {
  RIR_RETURN_IF_ERROR(CheckView(source, "source", true));
  RIR_RETURN_IF_ERROR(CheckView(target, "target", false));
  if (!(options.max_relative_depth_diff > 0.0)) {
    return InvalidArgumentError("max_relative_depth_diff must be > 0");
  }
  if (!(options.max_normal_angle_deg > 0.0 &&
        options.max_normal_angle_deg <= 180.0)) {
    return InvalidArgumentError("max_normal_angle_deg must be in (0, 180]");
  }
  out->create(target.depth_m.size(), CV_32SC1);
  out->setTo(0);
  if (depth_agrees != nullptr) {
    depth_agrees->create(target.depth_m.size(), CV_8UC1);
    depth_agrees->setTo(0);
  }
  const bool colors = !source.color.empty() && !target.color.empty();
  // The normal test: the target's normal turned into the source frame
  // against the source's own.
  const bool normal_test = options.max_normal_angle_deg < 180.0 &&
                           !source.normals.empty() && !target.normals.empty();
  const double min_cos =
      std::cos(options.max_normal_angle_deg * 3.14159265358979323846 / 180.0);
  // Both normal tests' inputs: the rotation into the source frame and the
  // target's camera centre there.
  const bool source_facing = options.source_facing && !source.normals.empty();
  const Rigid3d s_from_t =
      source.world_from_camera.Inverse() * target.world_from_camera;
  const Eigen::Matrix3d source_rotation = s_from_t.rotation.toRotationMatrix();
  const Eigen::Matrix3f source_from_target = source_rotation.cast<float>();
  const Eigen::Vector3d target_centre = s_from_t.translation;
  const Camera& tcam = *target.camera;
  const int max_color_sum =
      static_cast<int>(std::floor(3.0 * options.max_color_diff));
  int64_t labelled = 0;
  ForEachSeenPixel</*kFindFree=*/false>(
      source, target, DepthTolerance{options.max_relative_depth_diff, 0.0},
      [&](int v, int u, int row, int col) {
        const int32_t label = source.labels.ptr<int32_t>(row)[col];
        if (label == 0) return;
        if (source_facing) {
          // The facing test with the roles swapped: the source's normal at
          // m, and the target's camera behind that surface.
          const cv::Vec3f& ns = source.normals.ptr<cv::Vec3f>(row)[col];
          const double d = target.depth_m.ptr<float>(v)[u];
          const Eigen::Vector3d ps =
              source_rotation * Eigen::Vector3d(d * (u - tcam.cx) / tcam.fx,
                                                d * (v - tcam.cy) / tcam.fy,
                                                d) +
              target_centre;
          const Eigen::Vector3d n(ns[0], ns[1], ns[2]);
          const Eigen::Vector3d to_target = target_centre - ps;
          const double own = -n.dot(ps), other = n.dot(to_target);
          if (other < 0.0 &&
              own * own > kTargetMargin * kTargetMargin * ps.squaredNorm() &&
              other * other >
                  kSourceMargin * kSourceMargin * to_target.squaredNorm()) {
            return;
          }
        }
        if (normal_test) {
          const cv::Vec3f& nt = target.normals.ptr<cv::Vec3f>(v)[u];
          const cv::Vec3f& ns = source.normals.ptr<cv::Vec3f>(row)[col];
          const Eigen::Vector3f n =
              source_from_target * Eigen::Vector3f(nt[0], nt[1], nt[2]);
          const float dot = n.x() * ns[0] + n.y() * ns[1] + n.z() * ns[2];
          const bool known = nt != cv::Vec3f() && ns != cv::Vec3f();
          if (known && dot < min_cos) return;
        }
        if (colors) {
          const cv::Vec3b& a = target.color.ptr<cv::Vec3b>(v)[u];
          const cv::Vec3b& b = source.color.ptr<cv::Vec3b>(row)[col];
          const int diff = std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) +
                           std::abs(a[2] - b[2]);
          if (diff > max_color_sum) return;
        }
        out->ptr<int32_t>(v)[u] = label;
        ++labelled;
      },
      [](int, int) {},
      [&](int v, int u) {
        if (depth_agrees != nullptr) depth_agrees->ptr<uint8_t>(v)[u] = 1;
      });
  return labelled;
}

StatusOr<int64_t> LookUpSourcePixels(const LookupView& source,
                                     const LookupView& target,
                                     const DepthTolerance& tolerance,
                                     SourcePixels* out) {
  RIR_RETURN_IF_ERROR(CheckView(source, "source", true));
  RIR_RETURN_IF_ERROR(CheckView(target, "target", false));
  if (source.color.empty()) {
    return InvalidArgumentError("source view of camera " + source.camera->name +
                                " has no colour");
  }
  if (!(tolerance.relative >= 0.0) || !(tolerance.absolute_m >= 0.0) ||
      !(tolerance.relative > 0.0 || tolerance.absolute_m > 0.0)) {
    return InvalidArgumentError(
        "depth tolerance: relative and absolute_m must be >= 0, one > 0");
  }
  const cv::Size size = target.depth_m.size();
  out->seen.create(size, CV_8UC1);
  out->seen.setTo(0);
  out->labels.create(size, CV_32SC1);
  out->labels.setTo(0);
  out->color.create(size, CV_8UC3);
  out->color.setTo(cv::Scalar::all(0));
  out->free.create(size, CV_8UC1);
  out->free.setTo(0);
  int64_t seen = 0;
  ForEachSeenPixel</*kFindFree=*/true>(
      source, target, tolerance,
      [&](int v, int u, int row, int col) {
        out->seen.ptr<uint8_t>(v)[u] = 1;
        out->labels.ptr<int32_t>(v)[u] = source.labels.ptr<int32_t>(row)[col];
        out->color.ptr<cv::Vec3b>(v)[u] = source.color.ptr<cv::Vec3b>(row)[col];
        ++seen;
      },
      [&](int v, int u) { out->free.ptr<uint8_t>(v)[u] = 1; }, [](int, int) {});
  return seen;
}

StatusOr<int64_t> SplatLabels(const LookupView& source,
                              const LookupView& target,
                              const LookupOptions& options, WarpResult* warped,
                              cv::Mat* out) {
  RIR_RETURN_IF_ERROR(CheckView(source, "source", true));
  RIR_RETURN_IF_ERROR(CheckView(target, "target", false));
  const bool colors = !source.color.empty() && !target.color.empty();
  RIR_RETURN_IF_ERROR(
      WarpView(*source.camera, source.world_from_camera, source.depth_m,
               colors ? source.color : cv::Mat(), source.labels, *target.camera,
               target.world_from_camera, WarpOptions(), warped));
  out->create(target.depth_m.size(), CV_32SC1);
  out->setTo(0);
  const double rel = options.max_relative_depth_diff;
  const int max_color_sum =
      static_cast<int>(std::floor(3.0 * options.max_color_diff));
  int64_t labelled = 0;
  for (int r = 0; r < target.depth_m.rows; ++r) {
    const float* d = target.depth_m.ptr<float>(r);
    const float* dw = warped->depth_m.ptr<float>(r);
    const int32_t* lw = warped->labels.ptr<int32_t>(r);
    const cv::Vec3b* col = colors ? target.color.ptr<cv::Vec3b>(r) : nullptr;
    const cv::Vec3b* cw = colors ? warped->color.ptr<cv::Vec3b>(r) : nullptr;
    int32_t* o = out->ptr<int32_t>(r);
    for (int c = 0; c < target.depth_m.cols; ++c) {
      if (lw[c] == 0 || !(d[c] > 0.0f) || !(dw[c] > 0.0f)) continue;
      if (std::abs(dw[c] - d[c]) > rel * d[c]) continue;
      if (colors) {
        const int diff = std::abs(col[c][0] - cw[c][0]) +
                         std::abs(col[c][1] - cw[c][1]) +
                         std::abs(col[c][2] - cw[c][2]);
        if (diff > max_color_sum) continue;
      }
      o[c] = lw[c];
      ++labelled;
    }
  }
  return labelled;
}

int64_t MajorityVote(const std::vector<cv::Mat>& votes, int min_votes,
                     cv::Size size, cv::Mat* out) {
  return MajorityVote(votes, {}, min_votes, size, out);
}

int64_t MajorityVote(const std::vector<cv::Mat>& votes,
                     const std::vector<int>& weights, int min_votes,
                     cv::Size size, cv::Mat* out) {
  out->create(size, CV_32SC1);
  out->setTo(cv::Scalar(0));
  std::vector<const int32_t*> rows(votes.size());
  // (label, weight sum) of one pixel; one entry per source at most, so a
  // linear search is fine.
  std::vector<std::pair<int32_t, int>> tally;
  tally.reserve(votes.size());
  int64_t labelled = 0;
  for (int r = 0; r < size.height; ++r) {
    for (size_t k = 0; k < votes.size(); ++k) {
      rows[k] = votes[k].ptr<int32_t>(r);
    }
    int32_t* res = out->ptr<int32_t>(r);
    for (int c = 0; c < size.width; ++c) {
      tally.clear();
      for (size_t k = 0; k < rows.size(); ++k) {
        const int32_t id = rows[k][c];
        if (id == 0) continue;
        const int w = weights.empty() ? 1 : weights[k];
        auto it = std::find_if(tally.begin(), tally.end(),
                               [id](const auto& t) { return t.first == id; });
        if (it == tally.end()) {
          tally.emplace_back(id, w);
        } else {
          it->second += w;
        }
      }
      int best = 0, second = 0;
      int32_t label = 0;
      for (const auto& [id, w] : tally) {
        if (w > best) {
          second = best, best = w, label = id;
        } else if (w > second) {
          second = w;
        }
      }
      if (best >= min_votes && best > second) {
        res[c] = label;
        ++labelled;
      }
    }
  }
  return labelled;
}

}  // namespace rir
