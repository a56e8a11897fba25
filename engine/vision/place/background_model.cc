#include "engine/vision/place/background_model.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include "engine/vision/place/background_internal.h"

namespace rir {
namespace {

// Per-voxel accumulation of the structure pixels that ended in it. The
// instance votes keep the three most frequent ids (a voxel rarely sees
// more: a replaced slot loses only the rarest id's count).
struct Accum {
  uint64_t bgr_sum[3] = {0, 0, 0};
  uint32_t hits = 0;
  float offset_sum[3] = {0, 0, 0};  // end points minus the voxel centre
  std::array<std::pair<int32_t, uint32_t>, 3> votes{};

  void Add(int32_t id, const cv::Vec3b& bgr, const Eigen::Vector3f& offset) {
    for (int c = 0; c < 3; ++c) bgr_sum[c] += bgr[c];
    for (int c = 0; c < 3; ++c) offset_sum[c] += offset[c];
    ++hits;
    int weakest = 0;
    for (int i = 0; i < 3; ++i) {
      if (votes[i].second > 0 && votes[i].first == id) {
        ++votes[i].second;
        return;
      }
      if (votes[i].second < votes[weakest].second) weakest = i;
    }
    votes[weakest] = {id, 1};
  }
  int32_t Majority() const {
    int best = 0;
    for (int i = 1; i < 3; ++i) {
      if (votes[i].second > votes[best].second) best = i;
    }
    return votes[best].first;
  }
};

}  // namespace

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

// ---------------------------------------------------------------- builder

struct BackgroundBuilder::Impl {
  Impl(const BackgroundOptions& o, const InstanceTable& t)
      : options(o), instances(t), tree(o.resolution_m) {}
  BackgroundOptions options;
  InstanceTable instances;
  octomap::OcTree tree;
  std::unordered_map<uint64_t, Accum> accum;
  int64_t images = 0;
  int64_t rays = 0;
  // Scratch reused across images.
  struct End {
    octomap::point3d point;
    bool occupied;
  };
  std::unordered_map<uint64_t, End> ends;
  octomap::KeySet free_cells, occupied_cells;
  octomap::KeyRay ray;
};

BackgroundBuilder::BackgroundBuilder(std::unique_ptr<Impl> impl)
    : impl_(std::move(impl)) {}
BackgroundBuilder::~BackgroundBuilder() = default;
BackgroundBuilder::BackgroundBuilder(BackgroundBuilder&&) noexcept = default;
BackgroundBuilder& BackgroundBuilder::operator=(BackgroundBuilder&&) noexcept =
    default;
int64_t BackgroundBuilder::images() const { return impl_->images; }
int64_t BackgroundBuilder::rays() const { return impl_->rays; }

StatusOr<BackgroundBuilder> BackgroundBuilder::Create(
    const BackgroundOptions& options, const InstanceTable& instances) {
  if (!(options.resolution_m >= 0.001 && options.resolution_m <= 1.0)) {
    return InvalidArgumentError(
        "background: resolution_m must be in "
        "[0.001, 1] m");
  }
  if (options.pixel_stride < 1) {
    return InvalidArgumentError("background: pixel_stride must be >= 1");
  }
  if (!(options.max_range_m > 0)) {
    return InvalidArgumentError("background: max_range_m must be > 0");
  }
  return BackgroundBuilder(std::make_unique<Impl>(options, instances));
}

Status BackgroundBuilder::Insert(const Camera& camera,
                                 const Rigid3d& world_from_camera,
                                 const cv::Mat& depth, const cv::Mat& color,
                                 const cv::Mat& labels) {
  Impl& b = *impl_;
  const cv::Size size(camera.width, camera.height);
  if (depth.type() != CV_32FC1 || depth.size() != size) {
    return InvalidArgumentError("background: depth of camera " + camera.name +
                                " is not CV_32FC1 of the camera's size");
  }
  if (!color.empty() && (color.type() != CV_8UC3 || color.size() != size)) {
    return InvalidArgumentError("background: colour of camera " + camera.name +
                                " is not CV_8UC3 of the camera's size");
  }
  if (!labels.empty() && (labels.type() != CV_32SC1 || labels.size() != size)) {
    return InvalidArgumentError("background: labels of camera " + camera.name +
                                " are not CV_32SC1 of the camera's size");
  }
  const Eigen::Matrix3d R = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d t = world_from_camera.translation;
  const octomap::point3d origin(t.x(), t.y(), t.z());
  const double max_range = b.options.max_range_m;
  const int stride = b.options.pixel_stride;
  b.ends.clear();
  int32_t last_id = -1;
  bool last_structure = false;
  for (int r = 0; r < depth.rows; r += stride) {
    const float* d_row = depth.ptr<float>(r);
    const cv::Vec3b* c_row = color.empty() ? nullptr : color.ptr<cv::Vec3b>(r);
    const int32_t* l_row = labels.empty() ? nullptr : labels.ptr<int32_t>(r);
    for (int c = 0; c < depth.cols; c += stride) {
      const double d = d_row[c];
      if (!(d > 0) || !std::isfinite(d) || d < b.options.min_depth_m) continue;
      bool structure = true;
      int32_t id = 0;
      if (l_row != nullptr) {
        id = l_row[c];
        if (id == 0) {
          structure = b.options.unlabelled_is_structure;
        } else if (id == last_id) {
          structure = last_structure;
        } else {
          const InstanceInfo* info = b.instances.Find(id);
          if (info == nullptr) {
            return InvalidArgumentError(
                "background: label " + std::to_string(id) + " of camera " +
                camera.name + " is not in the instance table");
          }
          structure = !info->movable;
          last_id = id, last_structure = structure;
        }
      }
      Eigen::Vector3d p =
          R * Eigen::Vector3d((c - camera.cx) / camera.fx * d,
                              (r - camera.cy) / camera.fy * d, d) +
          t;
      const double range = (p - t).norm();
      if (range > max_range) {
        p = t + (p - t) * (max_range / range);
        structure = false;  // a cut ray carves only
      }
      octomap::OcTreeKey key;
      if (!b.tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) continue;
      const uint64_t packed = PackKey(key);
      auto [it, inserted] = b.ends.try_emplace(
          packed, Impl::End{octomap::point3d(p.x(), p.y(), p.z()), structure});
      if (!inserted) it->second.occupied |= structure;
      if (structure) {
        const octomap::point3d center = b.tree.keyToCoord(key);
        b.accum[packed].Add(
            id, c_row ? c_row[c] : cv::Vec3b(0, 0, 0),
            Eigen::Vector3f(static_cast<float>(p.x() - center.x()),
                            static_cast<float>(p.y() - center.y()),
                            static_cast<float>(p.z() - center.z())));
      }
    }
  }
  // octomap's computeDiscreteUpdate: one ray per end voxel; a voxel that
  // is an end point of this image is not also carved by it.
  b.free_cells.clear();
  b.occupied_cells.clear();
  for (const auto& [packed, end] : b.ends) {
    if (b.tree.computeRayKeys(origin, end.point, b.ray)) {
      b.free_cells.insert(b.ray.begin(), b.ray.end());
    }
    if (end.occupied) b.occupied_cells.insert(b.tree.coordToKey(end.point));
  }
  b.rays += static_cast<int64_t>(b.ends.size());
  for (const octomap::OcTreeKey& k : b.free_cells) {
    if (b.occupied_cells.count(k) == 0) b.tree.updateNode(k, false);
  }
  for (const octomap::OcTreeKey& k : b.occupied_cells) {
    b.tree.updateNode(k, true);
  }
  ++b.images;
  return Status::Ok();
}

BackgroundModel BackgroundBuilder::Finish(const std::string& made_by) {
  Impl& b = *impl_;
  auto model = std::make_unique<BackgroundModel::Impl>(b.options.resolution_m);
  model->made_by = made_by;
  std::map<std::string, uint16_t> category_index;
  for (const auto& [packed, acc] : b.accum) {
    const octomap::OcTreeKey key(
        static_cast<uint16_t>(packed & 0xFFFF),
        static_cast<uint16_t>((packed >> 16) & 0xFFFF),
        static_cast<uint16_t>((packed >> 32) & 0xFFFF));
    const octomap::OcTreeNode* node = b.tree.search(key);
    if (node == nullptr || !b.tree.isNodeOccupied(node)) continue;
    BackgroundLeaf leaf;
    for (int i = 0; i < 3; ++i) leaf.key[i] = key[i];
    const octomap::point3d c = b.tree.keyToCoord(key);
    leaf.center_m = Eigen::Vector3f(c.x(), c.y(), c.z());
    leaf.hits = acc.hits;
    for (int i = 0; i < 3; ++i) {
      leaf.color_bgr[i] =
          static_cast<uint8_t>((acc.bgr_sum[i] + acc.hits / 2) / acc.hits);
    }
    const float half = static_cast<float>(b.options.resolution_m / 2);
    Eigen::Vector3f offset(acc.offset_sum[0], acc.offset_sum[1],
                           acc.offset_sum[2]);
    offset /= static_cast<float>(acc.hits);
    leaf.surface_m = leaf.center_m + QuantiseOffset(offset, half);
    leaf.instance = acc.Majority();
    if (const InstanceInfo* info = b.instances.Find(leaf.instance)) {
      auto [it, inserted] = category_index.try_emplace(
          info->category, static_cast<uint16_t>(model->categories.size()));
      if (inserted) model->categories.push_back(info->category);
      leaf.category = it->second;
    }
    model->leaves.push_back(leaf);
  }
  std::sort(model->leaves.begin(), model->leaves.end(),
            [](const BackgroundLeaf& a, const BackgroundLeaf& b) {
              return std::lexicographical_compare(a.key, a.key + 3, b.key,
                                                  b.key + 3);
            });
  model->tree.swapContent(b.tree);
  model->BuildIndex();
  EstimateNormals(model.get());
  b.accum.clear();
  return BackgroundModel(std::move(model));
}

}  // namespace rir
