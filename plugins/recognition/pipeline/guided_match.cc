#include "plugins/recognition/pipeline/guided_match.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core/hal/hal.hpp>

#include "engine/vision/features/sift.h"

namespace rir::recognition {
namespace {

// The reference points in cubes of the radius' size, so a query compares
// only the points of the 27 cubes around its own instead of every point
// (a keyframe image holds up to 2000 keypoints over several metres).
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3d>& points,
            const std::vector<uint8_t>& allowed, double cell_m)
      : inv_cell_(1.0 / cell_m) {
    cells_.reserve(points.size());
    for (size_t j = 0; j < points.size(); ++j) {
      if (!allowed.empty() && !allowed[j]) continue;
      const Eigen::Vector3i c = Cell(points[j]);
      cells_.push_back({Key(c.x(), c.y(), c.z()), static_cast<int>(j)});
    }
    std::sort(cells_.begin(), cells_.end());
  }

  // The points in the cubes around p, ascending (the order of a full scan,
  // so ties between equal distances resolve as before).
  void Near(const Eigen::Vector3d& p, std::vector<int>* out) const {
    out->clear();
    const Eigen::Vector3i c = Cell(p);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const uint64_t key = Key(c.x() + dx, c.y() + dy, c.z() + dz);
          auto it = std::lower_bound(cells_.begin(), cells_.end(),
                                     std::pair<uint64_t, int>{key, -1});
          for (; it != cells_.end() && it->first == key; ++it) {
            out->push_back(it->second);
          }
        }
      }
    }
    std::sort(out->begin(), out->end());
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return (p * inv_cell_).array().floor().cast<int>();
  }
  // 21 bits per axis: +-10^6 cells, +-300 km at 0.3 m.
  static uint64_t Key(int x, int y, int z) {
    constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
    return ((static_cast<uint64_t>(x) & kMask) << 42) |
           ((static_cast<uint64_t>(y) & kMask) << 21) |
           (static_cast<uint64_t>(z) & kMask);
  }

  double inv_cell_;
  std::vector<std::pair<uint64_t, int>> cells_;  // (cell key, point), sorted
};

}  // namespace

std::vector<cv::DMatch> GuidedMatch(
    const cv::Mat& query, const std::vector<Eigen::Vector3d>& query_world,
    const cv::Mat& train, const std::vector<Eigen::Vector3d>& train_world,
    const std::vector<uint8_t>& train_allowed,
    const GuidedMatchOptions& options) {
  std::vector<cv::DMatch> out;
  if (query.empty() || train.empty()) return out;
  CV_Assert(query.type() == train.type() && query.cols == train.cols &&
            static_cast<size_t>(query.rows) == query_world.size() &&
            static_cast<size_t>(train.rows) == train_world.size() &&
            options.radius_m > 0);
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
  const PointGrid grid(train_world, train_allowed, options.radius_m);
  std::vector<int> near;
  for (int i = 0; i < nq; ++i) {
    const Eigen::Vector3d& p = query_world[static_cast<size_t>(i)];
    const float* qi = q.ptr<float>(i);
    Best& b = best[static_cast<size_t>(i)];
    grid.Near(p, &near);
    for (const int j : near) {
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
