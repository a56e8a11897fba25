// TestPath: a smooth drive through free space, off the training lattice.
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>

#include "plugins/sim/path.h"

namespace rir::sim {
namespace {

using Eigen::Vector2d;

// Shortest 8-connected grid route between two free cells (cell centres).
std::vector<Vector2d> GridRoute(const FreeSpace& free, const Vector2d& a,
                                const Vector2d& b) {
  const double r = free.resolution_m();
  const Vector2d o = free.CellCenter(0, 0);
  auto cell = [&](const Vector2d& p) {
    return std::pair<int, int>(
        static_cast<int>(std::lround((p.x() - o.x()) / r)),
        static_cast<int>(std::lround((p.y() - o.y()) / r)));
  };
  const auto [ax, ay] = cell(a);
  const auto [bx, by] = cell(b);
  const int w = free.width(), h = free.height();
  std::vector<int> parent(w * h, -2);
  std::queue<int> q;
  if (!free.CellFree(ax, ay) || !free.CellFree(bx, by)) return {};
  q.push(ay * w + ax);
  parent[ay * w + ax] = -1;
  while (!q.empty()) {
    const int c = q.front();
    q.pop();
    if (c == by * w + bx) break;
    const int cx = c % w, cy = c / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = cx + dx, ny = cy + dy;
        if ((dx || dy) && free.CellFree(nx, ny) && parent[ny * w + nx] == -2 &&
            free.CellFree(cx + dx, cy) && free.CellFree(cx, cy + dy)) {
          parent[ny * w + nx] = c;
          q.push(ny * w + nx);
        }
      }
    }
  }
  if (parent[by * w + bx] == -2) return {};
  std::vector<Vector2d> route;
  for (int c = by * w + bx; c != -1; c = parent[c])
    route.push_back(free.CellCenter(c % w, c / w));
  std::reverse(route.begin(), route.end());
  return route;
}

// Cells (y * width + x) of the largest 8-connected free region, with the
// same diagonal rule as GridRoute.
std::vector<int> LargestFreeComponent(const FreeSpace& free) {
  const int w = free.width(), h = free.height();
  std::vector<int> label(w * h, -1);
  std::vector<int> best;
  for (int start = 0; start < w * h; ++start) {
    if (label[start] >= 0 || !free.CellFree(start % w, start / w)) continue;
    std::vector<int> comp = {start};
    label[start] = start;
    for (size_t k = 0; k < comp.size(); ++k) {
      const int cx = comp[k] % w, cy = comp[k] / w;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = cx + dx, ny = cy + dy;
          if ((dx || dy) && free.CellFree(nx, ny) && label[ny * w + nx] < 0 &&
              free.CellFree(cx + dx, cy) && free.CellFree(cx, cy + dy)) {
            label[ny * w + nx] = start;
            comp.push_back(ny * w + nx);
          }
        }
      }
    }
    if (comp.size() > best.size()) best = std::move(comp);
  }
  std::sort(best.begin(), best.end());
  return best;
}

}  // namespace

StatusOr<ScanPath> TestPath(const Place& place, const FreeSpace& free,
                            uint32_t seed) {
  const ScanSettings& s = place.scan;
  // Waypoints come from the largest connected piece of free floor: a
  // pocket between furniture cannot be driven to, and a route leg into it
  // would jump.
  std::vector<Vector2d> cells;
  for (const int c : LargestFreeComponent(free)) {
    cells.push_back(free.CellCenter(c % free.width(), c / free.width()));
  }
  if (cells.empty()) {
    return FailedPreconditionError(place.file +
                                   ": test path: the place has no free floor");
  }
  // Waypoints: seeded farthest-point sampling until points are about
  // `test_waypoint_spacing_m` apart; cell centres sit 2.5 cm off any 0.3 m
  // lattice through a cell corner, and the spline between them is not
  // axis-aligned, so the route is not the training grid.
  std::mt19937 rng(seed * 2654435761u + 3u);
  std::vector<Vector2d> way = {cells[rng() % cells.size()]};
  std::vector<double> dist(cells.size(), std::numeric_limits<double>::max());
  while (true) {
    size_t best = 0;
    for (size_t i = 0; i < cells.size(); ++i) {
      dist[i] = std::min(dist[i], (cells[i] - way.back()).norm());
      if (dist[i] > dist[best]) best = i;
    }
    if (dist[best] < s.test_waypoint_spacing_m) break;
    way.push_back(cells[best]);
  }
  // Visit order: nearest neighbour from the first waypoint.
  std::vector<Vector2d> order = {way[0]};
  std::vector<bool> used(way.size(), false);
  used[0] = true;
  for (size_t n = 1; n < way.size(); ++n) {
    size_t best = 0;
    double best_d = std::numeric_limits<double>::max();
    for (size_t i = 0; i < way.size(); ++i) {
      if (!used[i] && (way[i] - order.back()).norm() < best_d) {
        best_d = (way[i] - order.back()).norm();
        best = i;
      }
    }
    used[best] = true;
    order.push_back(way[best]);
  }
  std::vector<Vector2d> route;
  for (size_t i = 0; i + 1 < order.size(); ++i) {
    auto leg = GridRoute(free, order[i], order[i + 1]);
    for (const auto& p : leg) {
      if (route.empty() || (route.back() - p).norm() > 1e-9) route.push_back(p);
    }
  }
  if (route.size() < 2) route = {way[0], way[0] + Vector2d(1e-3, 0)};
  // Chaikin corner cutting. The points a cut adds lie on the old
  // segments; only the new chord across each corner can leave free space,
  // so a corner is cut only when that chord is free (checked every 2.5 cm).
  for (int it = 0; it < 4; ++it) {
    std::vector<Vector2d> next = {route.front()};
    for (size_t j = 1; j + 1 < route.size(); ++j) {
      const Vector2d r = 0.25 * route[j - 1] + 0.75 * route[j];
      const Vector2d q = 0.75 * route[j] + 0.25 * route[j + 1];
      if (free.SegmentFree(r, q)) {
        next.push_back(r);
        next.push_back(q);
      } else {
        next.push_back(route[j]);
      }
    }
    next.push_back(route.back());
    route = next;
  }
  // Resample every test_step_m of arc length.
  ScanPath path;
  std::vector<double> arc = {0};
  for (size_t i = 1; i < route.size(); ++i)
    arc.push_back(arc.back() + (route[i] - route[i - 1]).norm());
  const double total = arc.back();
  const int n = std::max(2, static_cast<int>(total / s.test_step_m) + 1);
  size_t seg = 0;
  auto at = [&](double d) -> Vector2d {
    d = std::clamp(d, 0.0, total);
    while (seg + 1 < arc.size() - 1 && arc[seg + 1] < d) ++seg;
    while (seg > 0 && arc[seg] > d) --seg;
    const double len = std::max(arc[seg + 1] - arc[seg], 1e-12);
    return route[seg] + (route[seg + 1] - route[seg]) * ((d - arc[seg]) / len);
  };
  double prev_heading = 0;
  for (int i = 0; i < n; ++i) {
    const double d = total * i / (n - 1);
    const Vector2d p = at(d);
    const Vector2d ahead = at(d + 0.25), behind = at(d - 0.25);
    double heading = prev_heading;
    if ((ahead - behind).norm() > 1e-6)
      heading = std::atan2(ahead.y() - behind.y(), ahead.x() - behind.x());
    prev_heading = heading;
    const double look =
        s.test_yaw_amplitude_deg * M_PI / 180 * std::sin(2 * M_PI * d / 2.5);
    path.frames.push_back(
        {p.x(), p.y(), std::remainder(heading + look, 2 * M_PI)});
    path.stop_of_frame.push_back(-1);
    path.timestamps_s.push_back(i / s.frame_rate_hz);
  }
  path.route = route;
  return path;
}

}  // namespace rir::sim
