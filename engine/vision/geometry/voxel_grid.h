#pragma once
// A sparse voxel grid on a hash map: point counts and view coverage per
// voxel (greedy view selection: "which frames cover every surface voxel"),
// and voxel downsampling of a coloured cloud (point-cloud writers, object
// library).
//
// Voxel (i, j, k) of size s covers [i s, (i + 1) s) x [j s, (j + 1) s) x
// [k s, (k + 1) s): keys are floor(p / s) per axis, so a point exactly on a
// face belongs to the voxel above it. Points that are NaN, infinite, or so
// far away that a key does not fit in 30 bits (|p| >= 2^30 s) are ignored
// by every function here and counted in `num_ignored` where one is returned.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <unordered_map>
#include <vector>

#include "engine/runtime/status.h"

namespace rir {

struct VoxelKey {
  int32_t x = 0, y = 0, z = 0;
  bool operator==(const VoxelKey& o) const {
    return x == o.x && y == o.y && z == o.z;
  }
  bool operator<(const VoxelKey& o) const {
    if (x != o.x) return x < o.x;
    if (y != o.y) return y < o.y;
    return z < o.z;
  }
};

struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    // Teschner et al. 2003 spatial hash.
    return static_cast<size_t>(
        (static_cast<uint64_t>(static_cast<uint32_t>(k.x)) * 73856093u) ^
        (static_cast<uint64_t>(static_cast<uint32_t>(k.y)) * 19349663u) ^
        (static_cast<uint64_t>(static_cast<uint32_t>(k.z)) * 83492791u));
  }
};

class VoxelGrid {
 public:
  struct Cell {
    int num_points = 0;  // points inserted into this voxel
    int num_views = 0;   // views (InsertView calls) that hit this voxel
  };

  // voxel_size_m must be finite and > 0 (see Create for a checked form).
  explicit VoxelGrid(double voxel_size_m);
  static StatusOr<VoxelGrid> Create(double voxel_size_m);

  double voxel_size_m() const { return voxel_size_m_; }
  // False for NaN, infinite or out-of-range points (see the file comment).
  bool KeyOf(const Eigen::Vector3d& p, VoxelKey* key) const;
  Eigen::Vector3d Center(const VoxelKey& key) const;

  // Adds points: num_points += 1 per point. Returns how many were ignored.
  size_t InsertPoints(const std::vector<Eigen::Vector3d>& points);
  // Adds one view's points: num_views += 1 once per distinct voxel they hit
  // (num_points is untouched). Returns the number of voxels that this view
  // covered for the first time (num_views went from 0 to 1).
  size_t InsertView(const std::vector<Eigen::Vector3d>& points);
  // Distinct voxels hit by `points` whose num_views < min_views: what a view
  // would add to the coverage (the gain of greedy view selection).
  size_t CountUncovered(const std::vector<Eigen::Vector3d>& points,
                        int min_views = 1) const;

  // The cell of `key`, or nullptr when the voxel was never touched.
  const Cell* Find(const VoxelKey& key) const;
  int PointCount(const Eigen::Vector3d& p) const;  // 0 when untouched
  size_t NumVoxels() const { return cells_.size(); }
  // Voxels with num_views >= min_views.
  size_t NumCovered(int min_views = 1) const;
  const std::unordered_map<VoxelKey, Cell, VoxelKeyHash>& cells() const {
    return cells_;
  }

 private:
  // Distinct keys of `points`, in first-seen order.
  std::vector<VoxelKey> DistinctKeys(
      const std::vector<Eigen::Vector3d>& points) const;

  double voxel_size_m_;
  double inv_size_;
  std::unordered_map<VoxelKey, Cell, VoxelKeyHash> cells_;
};

struct ColoredCloud {
  std::vector<Eigen::Vector3d> points;  // metres
  std::vector<cv::Vec3b> colors_bgr;    // empty, or one per point
};

// One point per occupied voxel: the centroid of its points and their mean
// colour (rounded). Output is sorted by voxel key, so it is deterministic.
// Errors: voxel size not > 0, colours neither empty nor one per point.
StatusOr<ColoredCloud> VoxelDownsample(const ColoredCloud& cloud,
                                       double voxel_size_m,
                                       size_t* num_ignored = nullptr);

}  // namespace rir
