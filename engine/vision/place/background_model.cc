#include "engine/vision/place/background_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "engine/vision/place/background_internal.h"

namespace rir {

Eigen::Vector3f QuantiseOffset(const Eigen::Vector3f& offset, float half) {
  Eigen::Vector3f q;
  for (int i = 0; i < 3; ++i) {
    q[i] = std::round(std::clamp(offset[i] / half, -1.0f, 1.0f) * 127.0f) /
           127.0f * half;
  }
  return q;
}

Eigen::Vector3f QuantiseNormal(const Eigen::Vector3f& n) {
  Eigen::Vector3f q;
  for (int i = 0; i < 3; ++i) {
    q[i] = std::round(std::clamp(n[i], -1.0f, 1.0f) * 127.0f) / 127.0f;
  }
  return q;
}

void EstimateNormals(BackgroundModel::Impl* model) {
  std::vector<BackgroundLeaf>& leaves = model->leaves;
  for (BackgroundLeaf& leaf : leaves) {
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    Eigen::Matrix3f second = Eigen::Matrix3f::Zero();
    int n = 0;
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const BackgroundLeaf* other = model->Find(
              octomap::OcTreeKey(static_cast<uint16_t>(leaf.key[0] + dx),
                                 static_cast<uint16_t>(leaf.key[1] + dy),
                                 static_cast<uint16_t>(leaf.key[2] + dz)));
          if (other == nullptr) continue;
          // Relative to the leaf: float precision far from the origin.
          const Eigen::Vector3f p = other->surface_m - leaf.surface_m;
          mean += p;
          second += p * p.transpose();
          ++n;
        }
      }
    }
    if (n < 3) continue;
    mean /= static_cast<float>(n);
    const Eigen::Matrix3f cov =
        second / static_cast<float>(n) - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(cov);
    // A line of leaves (two small eigenvalues) has no normal.
    if (eig.eigenvalues()[1] < 1e-3f * eig.eigenvalues()[2]) continue;
    leaf.normal = QuantiseNormal(eig.eigenvectors().col(0).normalized());
  }
}

const char* BackgroundSpaceName(BackgroundSpace s) {
  switch (s) {
    case BackgroundSpace::kFree:
      return "free";
    case BackgroundSpace::kOccupied:
      return "occupied";
    case BackgroundSpace::kUnknown:
      return "unknown";
  }
  return "?";
}

std::string BackgroundSummary::ToString() const {
  std::ostringstream s;
  s << occupied_leaves << " occupied leaves (" << labelled_leaves
    << " labelled) at " << resolution_m * 100 << " cm, " << octree_nodes
    << " octree nodes, " << memory_bytes / (1024.0 * 1024.0) << " MiB; box ["
    << min_m.transpose() << "] .. [" << max_m.transpose() << "] m";
  if (!made_by.empty()) s << "; made by " << made_by;
  return s.str();
}

BackgroundModel::BackgroundModel()
    : impl_(std::make_unique<Impl>(BackgroundOptions().resolution_m)) {}
BackgroundModel::BackgroundModel(std::unique_ptr<Impl> impl)
    : impl_(std::move(impl)) {}
BackgroundModel::~BackgroundModel() = default;
BackgroundModel::BackgroundModel(BackgroundModel&&) noexcept = default;
BackgroundModel& BackgroundModel::operator=(BackgroundModel&&) noexcept =
    default;

double BackgroundModel::resolution_m() const {
  return impl_->tree.getResolution();
}
const std::vector<std::string>& BackgroundModel::categories() const {
  return impl_->categories;
}
const std::vector<BackgroundLeaf>& BackgroundModel::leaves() const {
  return impl_->leaves;
}
const std::string& BackgroundModel::made_by() const { return impl_->made_by; }

const BackgroundLeaf* BackgroundModel::FindLeaf(
    const Eigen::Vector3d& p) const {
  octomap::OcTreeKey key;
  if (!impl_->tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) return nullptr;
  return impl_->Find(key);
}

BackgroundSummary BackgroundModel::Summary() const {
  BackgroundSummary s;
  s.resolution_m = resolution_m();
  s.occupied_leaves = static_cast<int64_t>(impl_->leaves.size());
  s.octree_nodes = static_cast<int64_t>(impl_->tree.size());
  s.memory_bytes = static_cast<int64_t>(impl_->tree.memoryUsage() +
                                        impl_->leaves.size() *
                                            (sizeof(BackgroundLeaf) + 24));
  s.made_by = impl_->made_by;
  if (!impl_->leaves.empty()) {
    s.min_m = s.max_m = impl_->leaves[0].center_m.cast<double>();
  }
  for (const BackgroundLeaf& l : impl_->leaves) {
    s.labelled_leaves += l.instance != 0;
    s.min_m = s.min_m.cwiseMin(l.center_m.cast<double>());
    s.max_m = s.max_m.cwiseMax(l.center_m.cast<double>());
  }
  return s;
}

BackgroundSpace BackgroundModel::Query(const Eigen::Vector3d& p,
                                       int margin_voxels) const {
  const octomap::OcTree& tree = impl_->tree;
  octomap::OcTreeKey key;
  if (!tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) {
    return BackgroundSpace::kUnknown;
  }
  const int m = std::max(0, margin_voxels);
  bool unknown = false;
  for (int dz = -m; dz <= m; ++dz) {
    for (int dy = -m; dy <= m; ++dy) {
      for (int dx = -m; dx <= m; ++dx) {
        octomap::OcTreeKey k(static_cast<uint16_t>(key[0] + dx),
                             static_cast<uint16_t>(key[1] + dy),
                             static_cast<uint16_t>(key[2] + dz));
        const octomap::OcTreeNode* node = tree.search(k);
        if (node == nullptr) {
          unknown = true;
        } else if (tree.isNodeOccupied(node)) {
          return BackgroundSpace::kOccupied;
        }
      }
    }
  }
  return unknown ? BackgroundSpace::kUnknown : BackgroundSpace::kFree;
}

BackgroundSpace BackgroundModel::QueryPixel(const Camera& camera,
                                            const Rigid3d& world_from_camera,
                                            double u, double v, double depth_m,
                                            int margin_voxels) const {
  const Eigen::Vector3d p_cam((u - camera.cx) / camera.fx * depth_m,
                              (v - camera.cy) / camera.fy * depth_m, depth_m);
  return Query(world_from_camera * p_cam, margin_voxels);
}

bool BackgroundModel::CastRay(const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& direction,
                              double max_range_m, Eigen::Vector3d* hit) const {
  octomap::point3d end;
  const bool ok = impl_->tree.castRay(
      octomap::point3d(origin.x(), origin.y(), origin.z()),
      octomap::point3d(direction.x(), direction.y(), direction.z()), end,
      /*ignoreUnknownCells=*/true, max_range_m);
  if (ok) *hit = Eigen::Vector3d(end.x(), end.y(), end.z());
  return ok;
}

}  // namespace rir
