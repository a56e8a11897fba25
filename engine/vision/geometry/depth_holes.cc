#include "engine/vision/geometry/depth_holes.h"

#include <cmath>
#include <limits>

namespace rir {
namespace {

bool Valid(float d) { return d > 0.0f && std::isfinite(d); }

}  // namespace

cv::Mat FillOnePixelDepthHoles(const cv::Mat& depth_m, double max_relative_jump,
                               int* filled) {
  CV_Assert(depth_m.type() == CV_32FC1);
  cv::Mat out = depth_m.clone();
  int count = 0;
  const int h = depth_m.rows, w = depth_m.cols;
  const float jump = static_cast<float>(max_relative_jump);
  // Opposite neighbour pairs: (du, dv) and (-du, -dv).
  static constexpr int kPairs[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  for (int v = 1; v + 1 < h; ++v) {
    const float* row = depth_m.ptr<float>(v);
    float* o = out.ptr<float>(v);
    for (int u = 1; u + 1 < w; ++u) {
      if (Valid(row[u])) continue;
      float best = std::numeric_limits<float>::infinity();
      for (const auto& p : kPairs) {
        const float a = depth_m.at<float>(v + p[1], u + p[0]);
        const float b = depth_m.at<float>(v - p[1], u - p[0]);
        if (!Valid(a) || !Valid(b)) continue;
        if (std::abs(a - b) > jump * std::min(a, b)) continue;
        best = std::min(best, 0.5f * (a + b));
      }
      if (std::isfinite(best)) {
        o[u] = best;
        ++count;
      }
    }
  }
  if (filled != nullptr) *filled = count;
  return out;
}

}  // namespace rir
