#pragma once
// Small 2D helpers on floor-plan polygons (metres, world x/y), shared by the
// path planner, the place validator and the place tests.

#include <Eigen/Core>
#include <algorithm>
#include <vector>

namespace rir::sim {

// Whether p lies inside the simple polygon `poly` (even-odd rule; points on
// the outline may go either way).
inline bool InPolygon(const std::vector<Eigen::Vector2d>& poly,
                      const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[j];
    const Eigen::Vector2d& b = poly[i];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

// Distance from p to the segment a-b (a degenerate segment is its point).
inline double SegmentDistance(const Eigen::Vector2d& p,
                              const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t =
      std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + ab * t - p).norm();
}

// Distance from p to the polygon outline, negative inside.
inline double SignedDistance(const std::vector<Eigen::Vector2d>& poly,
                             const Eigen::Vector2d& p) {
  double best = 1e18;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    best = std::min(best, SegmentDistance(p, poly[j], poly[i]));
  }
  return InPolygon(poly, p) ? -best : best;
}

}  // namespace rir::sim
