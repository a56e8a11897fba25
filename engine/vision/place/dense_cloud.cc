#include "engine/vision/place/dense_cloud.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "engine/vision/geometry/voxel_grid.h"

namespace rir {

namespace {

// One voxel: sums of the points' offsets from the voxel's corner (small
// numbers, so float sums stay exact enough), colour sums and the label
// summary.
struct Cell {
  float offset_sum[3] = {0, 0, 0};
  uint32_t color_sum[3] = {0, 0, 0};
  uint32_t count = 0;
  int32_t label[DenseCloudBuilder::kLabelSlots] = {};
  uint32_t votes[DenseCloudBuilder::kLabelSlots] = {};

  void Vote(int32_t id) {
    constexpr int kSlots = DenseCloudBuilder::kLabelSlots;
    for (int s = 0; s < kSlots; ++s) {
      if (votes[s] > 0 && label[s] == id) {
        ++votes[s];
        return;
      }
    }
    for (int s = 0; s < kSlots; ++s) {
      if (votes[s] == 0) {
        label[s] = id;
        votes[s] = 1;
        return;
      }
    }
    for (int s = 0; s < kSlots; ++s) --votes[s];  // Misra–Gries decrement
  }
  int32_t Majority() const {
    int best = -1;
    for (int s = 0; s < DenseCloudBuilder::kLabelSlots; ++s) {
      if (votes[s] > 0 &&
          (best < 0 || votes[s] > votes[best] ||
           (votes[s] == votes[best] && label[s] < label[best]))) {
        best = s;
      }
    }
    return best < 0 ? 0 : label[best];
  }
};

}  // namespace

struct DenseCloudBuilder::Impl {
  DenseCloudOptions options;
  std::unordered_map<VoxelKey, Cell, VoxelKeyHash> cells;
};

DenseCloudBuilder::DenseCloudBuilder(const DenseCloudOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
}
DenseCloudBuilder::DenseCloudBuilder(DenseCloudBuilder&&) noexcept = default;
DenseCloudBuilder& DenseCloudBuilder::operator=(DenseCloudBuilder&&) noexcept =
    default;
DenseCloudBuilder::~DenseCloudBuilder() = default;

StatusOr<DenseCloudBuilder> DenseCloudBuilder::Create(
    const DenseCloudOptions& options) {
  if (!(options.voxel_size_m > 0.0) || !std::isfinite(options.voxel_size_m) ||
      options.pixel_stride < 1) {
    return InvalidArgumentError(
        "dense cloud: voxel_size_m must be finite and > 0 and pixel_stride "
        ">= 1");
  }
  return DenseCloudBuilder(options);
}

int64_t DenseCloudBuilder::num_voxels() const {
  return static_cast<int64_t>(impl_->cells.size());
}

Status DenseCloudBuilder::Add(const Camera& camera,
                              const Rigid3d& world_from_camera,
                              const RgbdImage& image, const cv::Mat& labels) {
  const cv::Mat& depth = image.depth;
  if (depth.type() != CV_32FC1 || image.color.type() != CV_8UC3 ||
      depth.size() != image.color.size() || depth.cols != camera.width ||
      depth.rows != camera.height) {
    return InvalidArgumentError("camera " + camera.name +
                                ": RGB-D image does not fit the camera");
  }
  if (!labels.empty() &&
      (labels.type() != CV_32SC1 || labels.size() != depth.size())) {
    return InvalidArgumentError("camera " + camera.name +
                                ": label map is not CV_32SC1 of the image's "
                                "size");
  }
  const double s = impl_->options.voxel_size_m, inv = 1.0 / s;
  const int stride = impl_->options.pixel_stride;
  const Eigen::Matrix3d r = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = world_from_camera.translation;
  for (int row = 0; row < depth.rows; row += stride) {
    const float* d = depth.ptr<float>(row);
    const cv::Vec3b* c = image.color.ptr<cv::Vec3b>(row);
    const int32_t* l = labels.empty() ? nullptr : labels.ptr<int32_t>(row);
    for (int col = 0; col < depth.cols; col += stride) {
      const double z = d[col];
      if (!(z >= camera.depth_min_m && z <= camera.depth_max_m)) continue;
      const Eigen::Vector3d w =
          r * Eigen::Vector3d(z * (col - camera.cx) / camera.fx,
                              z * (row - camera.cy) / camera.fy, z) +
          t;
      const VoxelKey key{static_cast<int>(std::floor(w.x() * inv)),
                         static_cast<int>(std::floor(w.y() * inv)),
                         static_cast<int>(std::floor(w.z() * inv))};
      Cell& cell = impl_->cells[key];
      cell.offset_sum[0] += static_cast<float>(w.x() - key.x * s);
      cell.offset_sum[1] += static_cast<float>(w.y() - key.y * s);
      cell.offset_sum[2] += static_cast<float>(w.z() - key.z * s);
      for (int k = 0; k < 3; ++k) cell.color_sum[k] += c[col][k];
      ++cell.count;
      if (l != nullptr && l[col] != 0) cell.Vote(l[col]);
      ++points_added_;
    }
  }
  return Status::Ok();
}

LabelledCloud DenseCloudBuilder::Finish(const InstanceTable& instances) const {
  LabelledCloud out;
  std::map<std::string, uint16_t> category_id;
  for (const auto& [id, info] : instances.instances) {
    category_id.emplace(info.category, 0);
  }
  for (auto& [name, id] : category_id) {
    out.category_names.push_back(name);
    id = static_cast<uint16_t>(out.category_names.size());
  }
  std::vector<std::pair<VoxelKey, const Cell*>> cells;
  cells.reserve(impl_->cells.size());
  for (const auto& [key, cell] : impl_->cells) cells.emplace_back(key, &cell);
  std::sort(cells.begin(), cells.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  const double s = impl_->options.voxel_size_m;
  const size_t n = cells.size();
  out.points.reserve(n);
  out.colors_bgr.reserve(n);
  out.instances.reserve(n);
  out.categories.reserve(n);
  for (const auto& [key, cell] : cells) {
    const double k = 1.0 / cell->count;
    out.points.emplace_back(
        static_cast<float>(key.x * s + cell->offset_sum[0] * k),
        static_cast<float>(key.y * s + cell->offset_sum[1] * k),
        static_cast<float>(key.z * s + cell->offset_sum[2] * k));
    out.colors_bgr.emplace_back(
        static_cast<uint8_t>(std::lround(cell->color_sum[0] * k)),
        static_cast<uint8_t>(std::lround(cell->color_sum[1] * k)),
        static_cast<uint8_t>(std::lround(cell->color_sum[2] * k)));
    const int32_t id = cell->Majority();
    out.instances.push_back(id);
    const InstanceInfo* info = instances.Find(id);
    out.categories.push_back(info ? category_id.at(info->category) : 0);
  }
  return out;
}

}  // namespace rir
