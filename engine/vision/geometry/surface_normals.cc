#include "engine/vision/geometry/surface_normals.h"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace rir {
namespace {

// A box mean within this of its pixel's own depth lies on one surface: on
// a plane the mean of a symmetric box is the centre's point up to the
// perspective's second order, and sensor noise at 4 m is under 1 %.
constexpr float kMeanAgreement = 0.03f;
constexpr float kJump = static_cast<float>(kOneSurfaceJump);

}  // namespace

cv::Mat SurfaceNormals(const Camera& camera, const cv::Mat& depth_m, int window,
                       int step) {
  const int rows = depth_m.rows, cols = depth_m.cols;
  // The thread's scratch images, reused from call to call: fresh ones
  // (12-16 bytes a pixel each) cost more in page faults than the work.
  // Each pass writes every pixel of its image, so nothing is cleared.
  static thread_local cv::Mat points, sum, mean;
  static thread_local std::vector<float> ray_x;
  // (x, y, z, 1) per valid pixel, 0 elsewhere: one box filter sums the
  // points and counts the valid pixels of every box.
  points.create(rows, cols, CV_32FC4);
  ray_x.resize(static_cast<size_t>(cols));
  for (int u = 0; u < cols; ++u) {
    ray_x[static_cast<size_t>(u)] =
        static_cast<float>((u - camera.cx) / camera.fx);
  }
  for (int v = 0; v < rows; ++v) {
    const float* d = depth_m.ptr<float>(v);
    cv::Vec4f* p = points.ptr<cv::Vec4f>(v);
    const float y = static_cast<float>((v - camera.cy) / camera.fy);
    for (int u = 0; u < cols; ++u) {
      // Also false for NaN and infinity.
      p[u] = d[u] > 0.0f && d[u] <= std::numeric_limits<float>::max()
                 ? cv::Vec4f(ray_x[static_cast<size_t>(u)] * d[u], y * d[u],
                             d[u], 1.0f)
                 : cv::Vec4f(0.0f, 0.0f, 0.0f, 0.0f);
    }
  }
  // Sums over the box, then means where at least a quarter of it is valid
  // (an image corner holds 9 of a 5 x 5 box).
  cv::boxFilter(points, sum, -1, cv::Size(window, window), cv::Point(-1, -1),
                false, cv::BORDER_CONSTANT);
  const float min_count = 0.25f * static_cast<float>(window * window);
  mean.create(rows, cols, CV_32FC3);
  for (int v = 0; v < rows; ++v) {
    const cv::Vec4f* s = sum.ptr<cv::Vec4f>(v);
    const float* d = depth_m.ptr<float>(v);
    cv::Vec3f* m = mean.ptr<cv::Vec3f>(v);
    for (int u = 0; u < cols; ++u) {
      m[u] = cv::Vec3f(0.0f, 0.0f, 0.0f);
      if (!(s[u][3] >= min_count) || !(d[u] > 0.0f)) continue;
      const float inv = 1.0f / s[u][3];
      const cv::Vec3f a(s[u][0] * inv, s[u][1] * inv, s[u][2] * inv);
      // A mean off the pixel's own depth averaged two surfaces (a depth
      // edge in the box): no point there.
      if (std::abs(a[2] - d[u]) <= kMeanAgreement * d[u]) m[u] = a;
    }
  }
  cv::Mat normals(rows, cols, CV_32FC3, cv::Scalar::all(0));
  // The end of a tangent along one axis: of the averaged points `step`
  // back and ahead, the one whose depth changes least among those within
  // kOneSurfaceJump of the pixel's own; `back` tells which one it is.
  auto pick = [](const cv::Vec3f& back, const cv::Vec3f& ahead, float d,
                 cv::Vec3f* end, bool* is_back) {
    const float db = std::abs(back[2] - d), da = std::abs(ahead[2] - d);
    const bool b = back[2] > 0.0f && db <= kJump * d;
    const bool a = ahead[2] > 0.0f && da <= kJump * d;
    if (a && (!b || da <= db)) {
      *end = ahead, *is_back = false;
      return true;
    }
    if (b) {
      *end = back, *is_back = true;
      return true;
    }
    return false;
  };
  const cv::Vec3f none(0.0f, 0.0f, 0.0f);
  for (int v = 0; v < rows; ++v) {
    const float* d = depth_m.ptr<float>(v);
    const cv::Vec3f* m = mean.ptr<cv::Vec3f>(v);
    const cv::Vec3f* up = v >= step ? mean.ptr<cv::Vec3f>(v - step) : nullptr;
    const cv::Vec3f* down =
        v + step < rows ? mean.ptr<cv::Vec3f>(v + step) : nullptr;
    cv::Vec3f* n = normals.ptr<cv::Vec3f>(v);
    for (int u = 0; u < cols; ++u) {
      if (m[u][2] <= 0.0f) continue;  // no depth, or no mean there
      cv::Vec3f eu, ev;
      bool bu = false, bv = false;
      if (!pick(u >= step ? m[u - step] : none,
                u + step < cols ? m[u + step] : none, d[u], &eu, &bu) ||
          !pick(up ? up[u] : none, down ? down[u] : none, d[u], &ev, &bv)) {
        continue;
      }
      // Tangents pointing to +u and +v, whichever side they were taken on.
      const cv::Vec3f tu = bu ? m[u] - eu : eu - m[u];
      const cv::Vec3f tv = bv ? m[u] - ev : ev - m[u];
      cv::Vec3f c = tu.cross(tv);
      const float len2 = c.dot(c);
      if (!(len2 > 0.0f)) continue;
      c *= 1.0f / std::sqrt(len2);
      // Facing the camera: against the point's own direction.
      if (c.dot(m[u]) > 0.0f) c = -c;
      n[u] = c;
    }
  }
  return normals;
}

}  // namespace rir
