#include "plugins/sim/path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <random>

#include "plugins/sim/polygon2d.h"

namespace rir::sim {
namespace {

using Eigen::Vector2d;

constexpr double kRigTopM = 1.5;  // parts lower than this block the robot

// Number of lattice stops reachable from `start` through free moves.
size_t ReachableStops(const FreeSpace& free, const Vector2d& start,
                      double step) {
  std::map<std::pair<int, int>, bool> seen;
  std::queue<std::pair<int, int>> q;
  q.push({0, 0});
  seen[{0, 0}] = true;
  const int d[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  while (!q.empty()) {
    const auto k = q.front();
    q.pop();
    const Vector2d a = start + Vector2d(k.first, k.second) * step;
    for (const auto& dd : d) {
      const std::pair<int, int> n{k.first + dd[0], k.second + dd[1]};
      const Vector2d b = start + Vector2d(n.first, n.second) * step;
      if (!seen.count(n) && free.Free(b) && free.SegmentFree(a, b)) {
        seen[n] = true;
        q.push(n);
      }
    }
  }
  return seen.size();
}

}  // namespace

FreeSpace::FreeSpace(const Place& place,
                     const std::vector<PlacedObject>& objects,
                     double clearance) {
  Eigen::AlignedBox2d box;
  for (const Room& r : place.rooms) {
    for (const auto& p : r.polygon_m) box.extend(p);
  }
  origin_ = box.min() - Vector2d(0.1, 0.1);
  w_ = static_cast<int>(std::ceil((box.max().x() - origin_.x() + 0.1) / res_));
  h_ = static_cast<int>(std::ceil((box.max().y() - origin_.y() + 0.1) / res_));
  free_.assign(static_cast<size_t>(w_) * h_, 0);
  for (int y = 0; y < h_; ++y) {
    for (int x = 0; x < w_; ++x) {
      const Vector2d c = CellCenter(x, y);
      for (const Room& r : place.rooms) {
        if (InPolygon(r.polygon_m, c)) free_[y * w_ + x] = 1;
      }
    }
  }
  // Blocks cells within `clearance` of a predicate-defined shape whose
  // bounding box (inflated) is `b`.
  auto block = [&](const Eigen::AlignedBox2d& b, auto&& dist) {
    const int x0 = std::max(
        0, static_cast<int>((b.min().x() - clearance - origin_.x()) / res_));
    const int x1 = std::min(
        w_ - 1,
        static_cast<int>((b.max().x() + clearance - origin_.x()) / res_) + 1);
    const int y0 = std::max(
        0, static_cast<int>((b.min().y() - clearance - origin_.y()) / res_));
    const int y1 = std::min(
        h_ - 1,
        static_cast<int>((b.max().y() + clearance - origin_.y()) / res_) + 1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (dist(CellCenter(x, y)) < clearance) free_[y * w_ + x] = 0;
      }
    }
  };
  // Walls, minus the openings.
  for (const Room& r : place.rooms) {
    const size_t n = r.polygon_m.size();
    for (size_t i = 0; i < n; ++i) {
      const Vector2d a = r.polygon_m[i], b = r.polygon_m[(i + 1) % n];
      const double len = (b - a).norm();
      const Vector2d dir = (b - a) / len;
      std::vector<std::pair<double, double>> pieces = {{0, len}};
      for (const Opening& op : place.openings) {
        const double s = (op.center_m - a).dot(dir);
        const Vector2d off = op.center_m - a - dir * s;
        if (off.norm() > 0.05 || s < 0 || s > len) continue;
        std::vector<std::pair<double, double>> next;
        for (auto [s0, s1] : pieces) {
          const double h0 = s - op.width_m / 2, h1 = s + op.width_m / 2;
          if (h0 > s0) next.push_back({s0, std::min(s1, h0)});
          if (h1 < s1) next.push_back({std::max(s0, h1), s1});
        }
        pieces = next;
      }
      for (auto [s0, s1] : pieces) {
        const Vector2d p = a + dir * s0, q = a + dir * s1;
        Eigen::AlignedBox2d bb;
        bb.extend(p);
        bb.extend(q);
        block(bb, [&](const Vector2d& c) { return SegmentDistance(c, p, q); });
      }
    }
  }
  for (const PlacedObject& o : objects) {
    for (const Part& part : o.parts) {
      const WorldBox wb = PartBox(o, part);
      const Eigen::Vector3d c = wb.world_from_box.translation();
      const Eigen::Matrix3d R = wb.world_from_box.linear();
      // Vertical extent of the (possibly tilted) box.
      const double half_z = R.row(2).cwiseAbs().transpose().dot(wb.half_m);
      if (c.z() - half_z > kRigTopM) continue;
      Eigen::AlignedBox2d bb;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d corner =
            wb.world_from_box *
            Eigen::Vector3d((k & 1 ? 1 : -1) * wb.half_m.x(),
                            (k & 2 ? 1 : -1) * wb.half_m.y(), 0);
        bb.extend(corner.head<2>());
      }
      const Eigen::Matrix3d Rt = R.transpose();
      block(bb, [&](const Vector2d& p) {
        // Distance to the box footprint, in the box's frame (xy only).
        const Eigen::Vector3d local =
            Rt * (Eigen::Vector3d(p.x(), p.y(), c.z()) - c);
        const double dx = std::max(0.0, std::abs(local.x()) - wb.half_m.x());
        const double dy = std::max(0.0, std::abs(local.y()) - wb.half_m.y());
        return std::hypot(dx, dy);
      });
    }
  }
}

Vector2d FreeSpace::CellCenter(int ix, int iy) const {
  return origin_ + Vector2d((ix + 0.5) * res_, (iy + 0.5) * res_);
}

bool FreeSpace::CellFree(int ix, int iy) const {
  return ix >= 0 && iy >= 0 && ix < w_ && iy < h_ && free_[iy * w_ + ix];
}

bool FreeSpace::Free(const Vector2d& p) const {
  return CellFree(static_cast<int>(std::floor((p.x() - origin_.x()) / res_)),
                  static_cast<int>(std::floor((p.y() - origin_.y()) / res_)));
}

bool FreeSpace::SegmentFree(const Vector2d& a, const Vector2d& b) const {
  const int n =
      std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.025)));
  for (int i = 0; i <= n; ++i) {
    if (!Free(a + (b - a) * (static_cast<double>(i) / n))) return false;
  }
  return true;
}

double FreeSpace::FreeAreaM2() const {
  return std::count(free_.begin(), free_.end(), 1) * res_ * res_;
}

StatusOr<ScanPath> TrainingPath(const Place& place, const FreeSpace& free) {
  const ScanSettings& s = place.scan;
  const double step = s.move_step_m;
  Vector2d start = s.start_m;
  if (std::isnan(start.x())) {
    // Default start: among lattice offsets (6 cm apart), the free point
    // nearest the first room's centroid whose lattice reaches most stops.
    Vector2d c = Vector2d::Zero();
    for (const auto& p : place.rooms[0].polygon_m) c += p;
    c /= place.rooms[0].polygon_m.size();
    size_t best_reach = 0;
    for (int ox = 0; ox < 5; ++ox) {
      for (int oy = 0; oy < 5; ++oy) {
        const Vector2d origin = c + Vector2d(ox, oy) * (step / 5);
        double best = std::numeric_limits<double>::max();
        Vector2d cand = origin;
        bool any = false;
        for (int i = -20; i <= 20; ++i) {
          for (int j = -20; j <= 20; ++j) {
            const Vector2d p = origin + Vector2d(i, j) * step;
            if (free.Free(p) && (p - origin).norm() < best) {
              best = (p - origin).norm();
              cand = p;
              any = true;
            }
          }
        }
        if (!any) continue;
        const size_t reach = ReachableStops(free, cand, step);
        if (reach > best_reach) {
          best_reach = reach;
          start = cand;
        }
      }
    }
  }
  if (!free.Free(start)) {
    return FailedPreconditionError(place.file + ": training path: the start (" +
                                   std::to_string(start.x()) + ", " +
                                   std::to_string(start.y()) +
                                   ") m is not free floor (clearance " +
                                   std::to_string(s.clearance_m) + " m)");
  }
  // Lattice nodes reachable from the start through free moves.
  using Key = std::pair<int, int>;
  auto pos = [&](const Key& k) -> Vector2d {
    return start + Vector2d(k.first * step, k.second * step);
  };
  const Key dirs[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  std::map<Key, bool> visited;  // reachable nodes -> visited flag
  std::queue<Key> q;
  q.push({0, 0});
  visited[{0, 0}] = false;
  auto can_move = [&](const Key& a, const Key& b) {
    return free.Free(pos(b)) && free.SegmentFree(pos(a), pos(b));
  };
  while (!q.empty()) {
    const Key k = q.front();
    q.pop();
    for (const Key& d : dirs) {
      const Key n{k.first + d.first, k.second + d.second};
      if (!visited.count(n) && can_move(k, n)) {
        visited[n] = false;
        q.push(n);
      }
    }
  }
  ScanPath path;
  const int frames_per_stop =
      std::max(1, static_cast<int>(std::lround(s.turn_deg / s.angle_step_deg)));
  path.angle_step_deg = s.turn_deg / frames_per_stop;
  double heading = 0;
  auto spin = [&](const Key& k) {
    const int stop = static_cast<int>(path.stops.size());
    path.stops.push_back(pos(k));
    for (int f = 0; f < frames_per_stop; ++f) {
      const double yaw = heading + f * path.angle_step_deg * M_PI / 180;
      path.frames.push_back(
          {pos(k).x(), pos(k).y(), std::remainder(yaw, 2 * M_PI)});
      path.stop_of_frame.push_back(stop);
    }
  };
  Key cur{0, 0};
  visited[cur] = true;
  path.route.push_back(pos(cur));
  spin(cur);
  int dir = 0;
  while (true) {
    // Prefer going on straight, then turning, (boustrophedon-like sweeps).
    bool moved = false;
    for (int t : {0, 1, 3, 2}) {
      const int nd = (dir + t) % 4;
      const Key n{cur.first + dirs[nd].first, cur.second + dirs[nd].second};
      auto it = visited.find(n);
      if (it != visited.end() && !it->second && can_move(cur, n)) {
        dir = nd;
        heading = std::atan2(dirs[nd].second, dirs[nd].first);
        cur = n;
        it->second = true;
        path.route.push_back(pos(cur));
        spin(cur);
        moved = true;
        break;
      }
    }
    if (moved) continue;
    // Dead end: walk (without frames) to the nearest unvisited stop.
    std::map<Key, Key> parent;
    std::queue<Key> bfs;
    bfs.push(cur);
    parent[cur] = cur;
    Key target = cur;
    bool found = false;
    while (!bfs.empty() && !found) {
      const Key k = bfs.front();
      bfs.pop();
      for (const Key& d : dirs) {
        const Key n{k.first + d.first, k.second + d.second};
        if (!visited.count(n) || parent.count(n) || !can_move(k, n)) continue;
        parent[n] = k;
        if (!visited[n]) {
          target = n;
          found = true;
          break;
        }
        bfs.push(n);
      }
    }
    if (!found) break;
    std::vector<Key> chain;
    for (Key k = target; k != cur; k = parent[k]) chain.push_back(k);
    std::reverse(chain.begin(), chain.end());
    Key prev = cur;
    for (const Key& k : chain) {
      heading = std::atan2(k.second - prev.second, k.first - prev.first);
      for (int d = 0; d < 4; ++d) {
        if (k.first - prev.first == dirs[d].first &&
            k.second - prev.second == dirs[d].second)
          dir = d;
      }
      path.route.push_back(pos(k));
      prev = k;
    }
    cur = target;
    visited[cur] = true;
    spin(cur);
  }
  for (size_t i = 0; i < path.frames.size(); ++i) {
    path.timestamps_s.push_back(i / s.frame_rate_hz);
  }
  return path;
}

}  // namespace rir::sim
