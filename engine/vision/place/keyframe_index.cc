#include "engine/vision/place/keyframe_index.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "engine/vision/geometry/voxel_grid.h"

namespace rir {

StatusOr<KeyframeIndex> KeyframeIndex::Build(
    const KeyframeSet& set, const KeyframeIndexOptions& options) {
  if (!(options.voxel_size_m > 0.0) || !std::isfinite(options.voxel_size_m) ||
      options.pixel_stride < 1 || options.min_points < 1) {
    return InvalidArgumentError(
        "keyframe index: voxel_size_m > 0, pixel_stride >= 1 and "
        "min_points >= 1 needed");
  }
  KeyframeIndex index;
  index.voxel_size_m_ = options.voxel_size_m;
  const double inv = 1.0 / options.voxel_size_m;
  // voxel -> image ids, ordered so that the index is deterministic.
  std::map<VoxelKey, std::vector<uint16_t>> voxels;
  for (size_t f = 0; f < set.frames.size(); ++f) {
    const Keyframe& k = set.frames[f];
    for (size_t c = 0; c < k.images.size(); ++c) {
      if (index.image_frame_.size() >= 65535) {
        return InvalidArgumentError("keyframe index: more than 65535 images");
      }
      const uint16_t id = static_cast<uint16_t>(index.image_frame_.size());
      index.image_frame_.push_back(static_cast<int>(f));
      index.image_camera_.push_back(static_cast<int>(c));
      const Camera& cam = set.rig.cameras.at(c);
      const cv::Mat& depth = k.images[c].depth;
      if (depth.type() != CV_32FC1 || depth.cols != cam.width ||
          depth.rows != cam.height) {
        return InvalidArgumentError(set.dir + ": keyframe " +
                                    std::to_string(f) + " camera " + cam.name +
                                    ": depth does not fit the rig");
      }
      const Rigid3d pose = set.WorldFromCamera(f, c);
      const Eigen::Matrix3d r = pose.rotation.toRotationMatrix();
      std::unordered_map<VoxelKey, int, VoxelKeyHash> counts;
      for (int row = 0; row < depth.rows; row += options.pixel_stride) {
        const float* d = depth.ptr<float>(row);
        for (int col = 0; col < depth.cols; col += options.pixel_stride) {
          const double z = d[col];
          if (!(z >= cam.depth_min_m && z <= cam.depth_max_m)) continue;
          const Eigen::Vector3d p(z * (col - cam.cx) / cam.fx,
                                  z * (row - cam.cy) / cam.fy, z);
          const Eigen::Vector3d w = r * p + pose.translation;
          ++counts[VoxelKey{static_cast<int>(std::floor(w.x() * inv)),
                            static_cast<int>(std::floor(w.y() * inv)),
                            static_cast<int>(std::floor(w.z() * inv))}];
        }
      }
      int64_t n = 0;
      for (const auto& [key, count] : counts) {
        if (count < options.min_points) continue;
        voxels[key].push_back(id);
        ++n;
      }
      index.image_voxels_.push_back(n);
    }
  }
  index.post_begin_.push_back(0);
  for (auto& [key, ids] : voxels) {
    std::sort(ids.begin(), ids.end());
    index.centres_.push_back(
        static_cast<float>((key.x + 0.5) * index.voxel_size_m_));
    index.centres_.push_back(
        static_cast<float>((key.y + 0.5) * index.voxel_size_m_));
    index.centres_.push_back(
        static_cast<float>((key.z + 0.5) * index.voxel_size_m_));
    index.postings_.insert(index.postings_.end(), ids.begin(), ids.end());
    index.post_begin_.push_back(static_cast<uint32_t>(index.postings_.size()));
  }
  return index;
}

std::vector<KeyframeOverlap> KeyframeIndex::Query(
    const Camera& camera, const Rigid3d& world_from_camera,
    int64_t min_shared) const {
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
    for (uint32_t k = post_begin_[v]; k < post_begin_[v + 1]; ++k) {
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
  return out;
}

}  // namespace rir
