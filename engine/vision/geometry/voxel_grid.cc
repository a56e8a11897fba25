#include "engine/vision/geometry/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_set>

namespace rir {
namespace {

constexpr double kMaxKey = 1073741824.0;  // 2^30

Status CheckVoxelSize(double voxel_size_m) {
  if (!(voxel_size_m > 0) || !std::isfinite(voxel_size_m)) {
    std::ostringstream m;
    m << "voxel_size_m = " << voxel_size_m
      << ". Violated constraint: 0 < voxel_size_m < inf";
    return InvalidArgumentError(m.str());
  }
  return Status::Ok();
}

bool ComputeKey(const Eigen::Vector3d& p, double inv_size, VoxelKey* key) {
  const Eigen::Vector3d q = p * inv_size;
  // NaN fails every comparison, so this also rejects NaN and inf.
  if (!(std::abs(q.x()) < kMaxKey && std::abs(q.y()) < kMaxKey &&
        std::abs(q.z()) < kMaxKey)) {
    return false;
  }
  key->x = static_cast<int32_t>(std::floor(q.x()));
  key->y = static_cast<int32_t>(std::floor(q.y()));
  key->z = static_cast<int32_t>(std::floor(q.z()));
  return true;
}

}  // namespace

VoxelGrid::VoxelGrid(double voxel_size_m)
    : voxel_size_m_(voxel_size_m), inv_size_(1.0 / voxel_size_m) {}

StatusOr<VoxelGrid> VoxelGrid::Create(double voxel_size_m) {
  RIR_RETURN_IF_ERROR(CheckVoxelSize(voxel_size_m));
  return VoxelGrid(voxel_size_m);
}

bool VoxelGrid::KeyOf(const Eigen::Vector3d& p, VoxelKey* key) const {
  return ComputeKey(p, inv_size_, key);
}

Eigen::Vector3d VoxelGrid::Center(const VoxelKey& key) const {
  return (Eigen::Vector3d(key.x, key.y, key.z) +
          Eigen::Vector3d::Constant(0.5)) *
         voxel_size_m_;
}

size_t VoxelGrid::InsertPoints(const std::vector<Eigen::Vector3d>& points) {
  size_t ignored = 0;
  VoxelKey key;
  for (const Eigen::Vector3d& p : points) {
    if (!KeyOf(p, &key)) {
      ++ignored;
      continue;
    }
    ++cells_[key].num_points;
  }
  return ignored;
}

std::vector<VoxelKey> VoxelGrid::DistinctKeys(
    const std::vector<Eigen::Vector3d>& points) const {
  std::unordered_set<VoxelKey, VoxelKeyHash> seen;
  std::vector<VoxelKey> keys;
  VoxelKey key;
  for (const Eigen::Vector3d& p : points) {
    if (KeyOf(p, &key) && seen.insert(key).second) keys.push_back(key);
  }
  return keys;
}

size_t VoxelGrid::InsertView(const std::vector<Eigen::Vector3d>& points) {
  size_t newly_covered = 0;
  for (const VoxelKey& key : DistinctKeys(points)) {
    Cell& cell = cells_[key];
    if (cell.num_views == 0) ++newly_covered;
    ++cell.num_views;
  }
  return newly_covered;
}

size_t VoxelGrid::CountUncovered(const std::vector<Eigen::Vector3d>& points,
                                 int min_views) const {
  size_t count = 0;
  for (const VoxelKey& key : DistinctKeys(points)) {
    const Cell* cell = Find(key);
    if (cell == nullptr || cell->num_views < min_views) ++count;
  }
  return count;
}

const VoxelGrid::Cell* VoxelGrid::Find(const VoxelKey& key) const {
  auto it = cells_.find(key);
  return it == cells_.end() ? nullptr : &it->second;
}

int VoxelGrid::PointCount(const Eigen::Vector3d& p) const {
  VoxelKey key;
  if (!KeyOf(p, &key)) return 0;
  const Cell* cell = Find(key);
  return cell ? cell->num_points : 0;
}

size_t VoxelGrid::NumCovered(int min_views) const {
  return static_cast<size_t>(
      std::count_if(cells_.begin(), cells_.end(), [min_views](const auto& kv) {
        return kv.second.num_views >= min_views;
      }));
}

StatusOr<ColoredCloud> VoxelDownsample(const ColoredCloud& cloud,
                                       double voxel_size_m,
                                       size_t* num_ignored) {
  RIR_RETURN_IF_ERROR(CheckVoxelSize(voxel_size_m));
  const bool has_color = !cloud.colors_bgr.empty();
  if (has_color && cloud.colors_bgr.size() != cloud.points.size()) {
    std::ostringstream m;
    m << "cloud has " << cloud.points.size() << " points but "
      << cloud.colors_bgr.size() << " colours (need 0 or one per point)";
    return InvalidArgumentError(m.str());
  }
  struct Accumulator {
    Eigen::Vector3d sum_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d sum_bgr = Eigen::Vector3d::Zero();
    int count = 0;
  };
  std::unordered_map<VoxelKey, Accumulator, VoxelKeyHash> voxels;
  voxels.reserve(cloud.points.size() / 4 + 1);
  const double inv_size = 1.0 / voxel_size_m;
  size_t ignored = 0;
  VoxelKey key;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    if (!ComputeKey(cloud.points[i], inv_size, &key)) {
      ++ignored;
      continue;
    }
    Accumulator& a = voxels[key];
    a.sum_m += cloud.points[i];
    if (has_color) {
      const cv::Vec3b& c = cloud.colors_bgr[i];
      a.sum_bgr += Eigen::Vector3d(c[0], c[1], c[2]);
    }
    ++a.count;
  }
  if (num_ignored) *num_ignored = ignored;

  std::vector<std::pair<VoxelKey, const Accumulator*>> sorted;
  sorted.reserve(voxels.size());
  for (const auto& kv : voxels) sorted.emplace_back(kv.first, &kv.second);
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  ColoredCloud out;
  out.points.reserve(sorted.size());
  if (has_color) out.colors_bgr.reserve(sorted.size());
  for (const auto& [k, a] : sorted) {
    out.points.push_back(a->sum_m / a->count);
    if (has_color) {
      const Eigen::Vector3d c = a->sum_bgr / a->count;
      out.colors_bgr.emplace_back(
          cv::saturate_cast<uint8_t>(std::lround(c[0])),
          cv::saturate_cast<uint8_t>(std::lround(c[1])),
          cv::saturate_cast<uint8_t>(std::lround(c[2])));
    }
  }
  return out;
}

}  // namespace rir
