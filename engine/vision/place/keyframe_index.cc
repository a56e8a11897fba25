#include "engine/vision/place/keyframe_index.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "engine/vision/geometry/voxel_grid.h"

namespace rir {

namespace {

// Voxel coordinates (within +-2^20 voxels: +-200 km at 0.2 m) packed so
// that the packed order is the VoxelKey order (x, then y, then z).
constexpr int64_t kBias = int64_t{1} << 20;
uint64_t PackVoxel(const VoxelKey& k) {
  return (static_cast<uint64_t>(k.x + kBias) << 42) |
         (static_cast<uint64_t>(k.y + kBias) << 21) |
         static_cast<uint64_t>(k.z + kBias);
}
VoxelKey UnpackVoxel(uint64_t p) {
  constexpr uint64_t m = (uint64_t{1} << 21) - 1;
  return VoxelKey{static_cast<int>(static_cast<int64_t>(p >> 42) - kBias),
                  static_cast<int>(static_cast<int64_t>((p >> 21) & m) - kBias),
                  static_cast<int>(static_cast<int64_t>(p & m) - kBias)};
}

}  // namespace

StatusOr<KeyframeIndexBuilder> KeyframeIndexBuilder::Create(
    const KeyframeIndexOptions& options) {
  if (!(options.voxel_size_m > 0.0) || !std::isfinite(options.voxel_size_m) ||
      options.pixel_stride < 1 || options.min_points < 1) {
    return InvalidArgumentError(
        "keyframe index: voxel_size_m > 0, pixel_stride >= 1 and "
        "min_points >= 1 needed");
  }
  KeyframeIndexBuilder b;
  b.options_ = options;
  b.index_.voxel_size_m_ = options.voxel_size_m;
  return b;
}

Status KeyframeIndexBuilder::Add(int frame, int camera, const Camera& cam,
                                 const Rigid3d& world_from_camera,
                                 const cv::Mat& depth) {
  if (depth.type() != CV_32FC1 || depth.cols != cam.width ||
      depth.rows != cam.height) {
    return InvalidArgumentError("keyframe index: camera " + cam.name +
                                ": depth is not CV_32FC1 of the camera's size");
  }
  if (index_.image_frame_.size() >= UINT32_MAX) {
    return InvalidArgumentError("keyframe index: too many images");
  }
  const uint32_t id = static_cast<uint32_t>(index_.image_frame_.size());
  index_.image_frame_.push_back(frame);
  index_.image_camera_.push_back(camera);
  const double inv = 1.0 / options_.voxel_size_m;
  const double lim = static_cast<double>(kBias - 1);
  const Eigen::Matrix3d r = world_from_camera.rotation.toRotationMatrix();
  std::unordered_map<VoxelKey, int, VoxelKeyHash> counts;
  for (int row = 0; row < depth.rows; row += options_.pixel_stride) {
    const float* d = depth.ptr<float>(row);
    for (int col = 0; col < depth.cols; col += options_.pixel_stride) {
      const double z = d[col];
      if (!(z >= cam.depth_min_m && z <= cam.depth_max_m)) continue;
      const Eigen::Vector3d p(z * (col - cam.cx) / cam.fx,
                              z * (row - cam.cy) / cam.fy, z);
      const Eigen::Vector3d w = (r * p + world_from_camera.translation) * inv;
      if (!(w.cwiseAbs().maxCoeff() < lim)) continue;  // far off, or NaN
      ++counts[VoxelKey{static_cast<int>(std::floor(w.x())),
                        static_cast<int>(std::floor(w.y())),
                        static_cast<int>(std::floor(w.z()))}];
    }
  }
  int64_t n = 0;
  for (const auto& [key, count] : counts) {
    if (count < options_.min_points) continue;
    postings_.emplace_back(PackVoxel(key), id);
    ++n;
  }
  index_.image_voxels_.push_back(n);
  return Status::Ok();
}

KeyframeIndex KeyframeIndexBuilder::Finish() {
  // By voxel, then image: the index is deterministic.
  std::sort(postings_.begin(), postings_.end());
  KeyframeIndex& index = index_;
  index.post_begin_.assign(1, 0);
  for (size_t i = 0; i < postings_.size();) {
    const uint64_t voxel = postings_[i].first;
    const VoxelKey key = UnpackVoxel(voxel);
    for (int a = 0; a < 3; ++a) {
      const int k = a == 0 ? key.x : a == 1 ? key.y : key.z;
      index.centres_.push_back(
          static_cast<float>((k + 0.5) * index.voxel_size_m_));
    }
    for (; i < postings_.size() && postings_[i].first == voxel; ++i) {
      index.postings_.push_back(postings_[i].second);
    }
    index.post_begin_.push_back(index.postings_.size());
  }
  postings_.clear();
  KeyframeIndex out = std::move(index_);
  index_ = KeyframeIndex();
  index_.voxel_size_m_ = options_.voxel_size_m;
  return out;
}

StatusOr<KeyframeIndex> KeyframeIndex::Build(
    const KeyframeSet& set, const KeyframeIndexOptions& options) {
  RIR_ASSIGN_OR_RETURN(KeyframeIndexBuilder builder,
                       KeyframeIndexBuilder::Create(options));
  for (size_t f = 0; f < set.frames.size(); ++f) {
    RIR_ASSIGN_OR_RETURN(std::shared_ptr<const KeyframeImages> k,
                         set.Images(f));
    for (size_t c = 0; c < k->images.size(); ++c) {
      Status s = builder.Add(static_cast<int>(f), static_cast<int>(c),
                             set.rig.cameras.at(c), set.WorldFromCamera(f, c),
                             k->images[c].depth);
      if (!s.ok()) {
        return s.WithContext(set.dir + ": keyframe " + std::to_string(f));
      }
    }
  }
  return builder.Finish();
}

std::vector<KeyframeOverlap> KeyframeIndex::Query(
    const Camera& camera, const Rigid3d& world_from_camera, int64_t min_shared,
    size_t max_results) const {
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  const Eigen::Matrix3f r =
      camera_from_world.rotation.toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = camera_from_world.translation.cast<float>();
  const float half_diag =
      static_cast<float>(0.5 * std::sqrt(3.0) * voxel_size_m_);
  const float z_lo = static_cast<float>(camera.depth_min_m) - half_diag;
  const float z_hi = static_cast<float>(camera.depth_max_m) + half_diag;
  const float fx = static_cast<float>(camera.fx),
              fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx),
              cy = static_cast<float>(camera.cy);
  const float w = static_cast<float>(camera.width),
              h = static_cast<float>(camera.height);
  std::vector<int64_t> shared(image_frame_.size(), 0);
  const size_t n = num_voxels();
  for (size_t v = 0; v < n; ++v) {
    const Eigen::Vector3f p =
        r * Eigen::Map<const Eigen::Vector3f>(&centres_[3 * v]) + t;
    const float z = p.z();
    if (!(z >= z_lo && z <= z_hi)) continue;
    // The voxel's sphere in pixels at its depth (z >= a little above 0:
    // a voxel around the camera centre is in view in some direction).
    const float zc = std::max(z, half_diag);
    const float mu = fx * half_diag / zc, mv = fy * half_diag / zc;
    const float u = fx * p.x() / zc + cx, vv = fy * p.y() / zc + cy;
    if (u < -0.5f - mu || u > w - 0.5f + mu || vv < -0.5f - mv ||
        vv > h - 0.5f + mv) {
      continue;
    }
    for (uint64_t k = post_begin_[v]; k < post_begin_[v + 1]; ++k) {
      ++shared[postings_[k]];
    }
  }
  std::vector<KeyframeOverlap> out;
  for (size_t i = 0; i < shared.size(); ++i) {
    if (shared[i] < std::max<int64_t>(min_shared, 1)) continue;
    KeyframeOverlap o;
    o.frame = image_frame_[i];
    o.camera = image_camera_[i];
    o.shared_voxels = shared[i];
    o.fraction = image_voxels_[i] > 0
                     ? static_cast<double>(shared[i]) /
                           static_cast<double>(image_voxels_[i])
                     : 0.0;
    out.push_back(o);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const KeyframeOverlap& a, const KeyframeOverlap& b) {
                     return a.shared_voxels > b.shared_voxels;
                   });
  if (max_results > 0 && out.size() > max_results) out.resize(max_results);
  return out;
}

}  // namespace rir
