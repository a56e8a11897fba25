#include "plugins/recognition/pipeline/guided_match.h"

#include <cmath>
#include <limits>
#include <opencv2/core/hal/hal.hpp>

#include "engine/vision/features/sift.h"

namespace rir::recognition {

std::vector<cv::DMatch> GuidedMatch(
    const cv::Mat& query, const std::vector<Eigen::Vector3d>& query_world,
    const cv::Mat& train, const std::vector<Eigen::Vector3d>& train_world,
    const std::vector<uint8_t>& train_allowed,
    const GuidedMatchOptions& options) {
  std::vector<cv::DMatch> out;
  if (query.empty() || train.empty()) return out;
  CV_Assert(query.type() == train.type() && query.cols == train.cols &&
            static_cast<size_t>(query.rows) == query_world.size() &&
            static_cast<size_t>(train.rows) == train_world.size());
  // Float rows: the squared sums of integers 0..255 are exact in float, and
  // OpenCV's float kernel is the fast one (see sift.cc).
  const cv::Mat q = DescriptorsAsFloat(query), t = DescriptorsAsFloat(train);
  const float inf = std::numeric_limits<float>::infinity();
  const double r2 = options.radius_m * options.radius_m;
  const int nq = q.rows, nt = t.rows, n = q.cols;
  std::vector<float> column_best(static_cast<size_t>(nt), inf);
  std::vector<int> reverse_best(static_cast<size_t>(nt), -1);
  struct Best {
    float d0, d1;
    int j0;
  };
  std::vector<Best> best(static_cast<size_t>(nq), Best{inf, inf, -1});
  for (int i = 0; i < nq; ++i) {
    const Eigen::Vector3d& p = query_world[static_cast<size_t>(i)];
    const float* qi = q.ptr<float>(i);
    Best& b = best[static_cast<size_t>(i)];
    for (int j = 0; j < nt; ++j) {
      if (!train_allowed.empty() && !train_allowed[static_cast<size_t>(j)]) {
        continue;
      }
      if ((train_world[static_cast<size_t>(j)] - p).squaredNorm() > r2) {
        continue;
      }
      const float d = std::sqrt(cv::hal::normL2Sqr_(qi, t.ptr<float>(j), n));
      if (d < b.d0) {
        b.d1 = b.d0;
        b.d0 = d;
        b.j0 = j;
      } else if (d < b.d1) {
        b.d1 = d;
      }
      if (d < column_best[static_cast<size_t>(j)]) {
        column_best[static_cast<size_t>(j)] = d;
        reverse_best[static_cast<size_t>(j)] = i;
      }
    }
  }
  for (int i = 0; i < nq; ++i) {
    const Best& b = best[static_cast<size_t>(i)];
    if (b.j0 < 0) continue;
    if (options.max_ratio < 1 && std::isfinite(b.d1) &&
        b.d0 >= options.max_ratio * b.d1) {
      continue;
    }
    if (options.cross_check && reverse_best[static_cast<size_t>(b.j0)] != i) {
      continue;
    }
    out.emplace_back(i, b.j0, b.d0);
  }
  return out;
}

}  // namespace rir::recognition
