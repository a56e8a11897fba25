#include "engine/vision/labels/visibility.h"

#include <algorithm>
#include <bitset>
#include <cmath>

#include "engine/vision/camera_model.h"

namespace rir {
namespace {

constexpr int kBrickBits = 4;  // 16 voxels a side
constexpr int kBrickSide = 1 << kBrickBits;
constexpr int kBrickVoxels = kBrickSide * kBrickSide * kBrickSide;
// Keys beyond this (in voxels) are ignored, as in VoxelGrid.
constexpr double kMaxKey = 1 << 30;

int Popcount(uint64_t w) {
  return static_cast<int>(std::bitset<64>(w).count());
}

uint16_t LocalOffset(int x, int y, int z) {
  return static_cast<uint16_t>((x * kBrickSide + y) * kBrickSide + z);
}

void SaturatingAdd(uint16_t* v) {
  if (*v != UINT16_MAX) ++*v;
}

}  // namespace

int64_t VisibleSet::Count() const {
  int64_t n = 0;
  for (uint64_t w : words) n += Popcount(w);
  return n;
}

StatusOr<SurfaceGrid> SurfaceGrid::Create(double voxel_size_m) {
  if (!(voxel_size_m > 0.0) || !std::isfinite(voxel_size_m)) {
    return InvalidArgumentError("voxel size must be finite and > 0, got " +
                                std::to_string(voxel_size_m));
  }
  return SurfaceGrid(voxel_size_m);
}

Status SurfaceGrid::AddDepth(const Camera& camera,
                             const Rigid3d& world_from_camera,
                             const cv::Mat& depth_m, int pixel_stride) {
  RIR_RETURN_IF_ERROR(CheckDepthImage(camera, depth_m));
  if (finalized_) {
    return FailedPreconditionError("SurfaceGrid: AddDepth after Finalize");
  }
  const Eigen::Matrix3d r = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d t = world_from_camera.translation;
  const double inv_s = 1.0 / voxel_size_m_;
  const int stride = std::max(1, pixel_stride);
  for (int v = 0; v < depth_m.rows; v += stride) {
    const float* row = depth_m.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; u += stride) {
      const double d = row[u];
      if (!(d >= camera.depth_min_m) || !(d <= camera.depth_max_m)) continue;
      const Eigen::Vector3d g = (r * BackProject(camera, u, v, d) + t) * inv_s;
      if (!(g.cwiseAbs().maxCoeff() < kMaxKey)) continue;  // also NaN
      const int x = static_cast<int>(std::floor(g.x()));
      const int y = static_cast<int>(std::floor(g.y()));
      const int z = static_cast<int>(std::floor(g.z()));
      // Arithmetic shifts floor negative keys too.
      const VoxelKey brick{x >> kBrickBits, y >> kBrickBits, z >> kBrickBits};
      auto [it, added] =
          index_.emplace(brick, static_cast<uint32_t>(bricks_.size()));
      if (added) {
        Brick b;
        b.key = brick;
        b.counts = std::make_unique<uint8_t[]>(kBrickVoxels);  // zeroed
        bricks_.push_back(std::move(b));
      }
      uint8_t& c = bricks_[it->second].counts[LocalOffset(
          x & (kBrickSide - 1), y & (kBrickSide - 1), z & (kBrickSide - 1))];
      if (c != UINT8_MAX) ++c;
    }
  }
  return Status::Ok();
}

void SurfaceGrid::Finalize(int min_points) {
  const int threshold = std::clamp(min_points, 1, 255);
  std::vector<Brick> kept;
  for (Brick& b : bricks_) {
    for (int i = 0; i < kBrickVoxels; ++i) {
      if (b.counts[i] >= threshold) b.surface.push_back(i);
    }
    b.counts.reset();
    if (!b.surface.empty()) {
      b.surface.shrink_to_fit();
      kept.push_back(std::move(b));
    }
  }
  // Sorted bricks: numbering independent of hash order, so runs repeat.
  std::sort(kept.begin(), kept.end(),
            [](const Brick& a, const Brick& b) { return a.key < b.key; });
  bricks_ = std::move(kept);
  bricks_.shrink_to_fit();
  index_ = {};
  word_begin_.assign(1, 0);
  num_surface_ = 0;
  for (const Brick& b : bricks_) {
    num_surface_ += static_cast<int64_t>(b.surface.size());
    word_begin_.push_back(word_begin_.back() + (b.surface.size() + 63) / 64);
  }
  finalized_ = true;
}

Eigen::Vector3d SurfaceGrid::Centre(const VoxelKey& brick,
                                    uint16_t local) const {
  const int x = (brick.x << kBrickBits) + (local >> (2 * kBrickBits));
  const int y = (brick.y << kBrickBits) + ((local >> kBrickBits) & 15);
  const int z = (brick.z << kBrickBits) + (local & 15);
  return Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5) * voxel_size_m_;
}

StatusOr<VisibleSet> SurfaceGrid::Visible(const Camera& camera,
                                          const Rigid3d& world_from_camera,
                                          const cv::Mat& depth_m,
                                          const VisibilityOptions& options,
                                          Votes* votes) const {
  RIR_RETURN_IF_ERROR(CheckDepthImage(camera, depth_m));
  if (!finalized_) {
    return FailedPreconditionError("SurfaceGrid: Visible before Finalize");
  }
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  const Eigen::Matrix3d r = camera_from_world.rotation.toRotationMatrix();
  const Eigen::Vector3d t = camera_from_world.translation;
  // Frustum side planes through the optical centre, inward unit normals:
  // a brick is skipped when its bounding sphere is wholly outside one.
  const double left = (-0.5 - camera.cx) / camera.fx;
  const double right = (camera.width - 0.5 - camera.cx) / camera.fx;
  const double top = (-0.5 - camera.cy) / camera.fy;
  const double bottom = (camera.height - 0.5 - camera.cy) / camera.fy;
  const Eigen::Vector3d planes[4] = {
      Eigen::Vector3d(1, 0, -left).normalized(),
      Eigen::Vector3d(-1, 0, right).normalized(),
      Eigen::Vector3d(0, 1, -top).normalized(),
      Eigen::Vector3d(0, -1, bottom).normalized()};
  const double radius_m = std::sqrt(3.0) * 0.5 * kBrickSide * voxel_size_m_;
  // Normals only when the angle test is on (it costs a pass over the image).
  cv::Mat normals;
  const bool angle_test = options.max_view_angle_deg < 90.0;
  const double min_cos = std::cos(options.max_view_angle_deg * M_PI / 180.0);
  if (angle_test) {
    RIR_ASSIGN_OR_RETURN(normals, NormalsFromDepth(camera, depth_m));
  }
  VisibleSet out;
  std::vector<uint64_t> words;
  for (size_t bi = 0; bi < bricks_.size(); ++bi) {
    const Brick& b = bricks_[bi];
    const Eigen::Vector3d centre =
        r * (Eigen::Vector3d(b.key.x + 0.5, b.key.y + 0.5, b.key.z + 0.5) *
             (kBrickSide * voxel_size_m_)) +
        t;
    if (centre.z() + radius_m < camera.depth_min_m ||
        centre.z() - radius_m > camera.depth_max_m) {
      continue;
    }
    bool outside = false;
    for (const Eigen::Vector3d& n : planes)
      outside |= n.dot(centre) < -radius_m;
    if (outside) continue;
    words.assign(word_begin_[bi + 1] - word_begin_[bi], 0);
    bool any = false;
    for (size_t j = 0; j < b.surface.size(); ++j) {
      const Eigen::Vector3d p = r * Centre(b.key, b.surface[j]) + t;
      const double z = p.z();
      if (!(z >= camera.depth_min_m) || !(z <= camera.depth_max_m)) continue;
      const double u = camera.fx * p.x() / z + camera.cx;
      const double v = camera.fy * p.y() / z + camera.cy;
      if (!(u >= -0.5 && v >= -0.5 && u < camera.width - 0.5 &&
            v < camera.height - 0.5)) {
        continue;
      }
      const int row = static_cast<int>(std::floor(v + 0.5));
      const int col = static_cast<int>(std::floor(u + 0.5));
      const double d = depth_m.at<float>(row, col);
      if (!(d > 0.0) || !std::isfinite(d)) continue;
      if (angle_test) {
        const cv::Vec3f& n = normals.at<cv::Vec3f>(row, col);
        // n points towards the camera: cos of the angle to the ray back.
        const double cos_angle =
            -(n[0] * p.x() + n[1] * p.y() + n[2] * p.z()) / p.norm();
        if (!(cos_angle >= min_cos)) continue;  // also no normal (NaN)
      }
      const double tol = std::max(options.max_depth_diff_m,
                                  options.max_relative_depth_diff * z);
      const size_t bit = word_begin_[bi] * 64 + j;
      if (z < d - tol) {
        if (votes != nullptr) SaturatingAdd(&votes->through[bit]);
        continue;
      }
      if (z > d + tol) continue;  // occluded
      words[j / 64] |= uint64_t{1} << (j % 64);
      any = true;
      if (votes != nullptr) SaturatingAdd(&votes->seen[bit]);
    }
    if (!any) continue;
    out.bricks.push_back(static_cast<uint32_t>(bi));
    out.words.insert(out.words.end(), words.begin(), words.end());
  }
  out.bricks.shrink_to_fit();
  out.words.shrink_to_fit();
  return out;
}

int64_t SurfaceGrid::CountNew(const VisibleSet& set,
                              const std::vector<uint64_t>& state) const {
  int64_t n = 0;
  size_t k = 0;
  for (uint32_t bi : set.bricks) {
    for (size_t w = word_begin_[bi]; w < word_begin_[bi + 1]; ++w, ++k) {
      n += Popcount(set.words[k] & ~state[w]);
    }
  }
  return n;
}

void SurfaceGrid::Mark(const VisibleSet& set,
                       std::vector<uint64_t>* state) const {
  size_t k = 0;
  for (uint32_t bi : set.bricks) {
    for (size_t w = word_begin_[bi]; w < word_begin_[bi + 1]; ++w, ++k) {
      (*state)[w] |= set.words[k];
    }
  }
}

VisibleSet SurfaceGrid::Union(const VisibleSet& a, const VisibleSet& b) const {
  VisibleSet out;
  size_t i = 0, j = 0, ka = 0, kb = 0;  // brick and word cursors
  while (i < a.bricks.size() || j < b.bricks.size()) {
    const bool take_a =
        j == b.bricks.size() || (i < a.bricks.size() && a.bricks[i] <= b.bricks[j]);
    const bool take_b =
        i == a.bricks.size() || (j < b.bricks.size() && b.bricks[j] <= a.bricks[i]);
    const uint32_t bi = take_a ? a.bricks[i] : b.bricks[j];
    const size_t n = word_begin_[bi + 1] - word_begin_[bi];
    out.bricks.push_back(bi);
    for (size_t w = 0; w < n; ++w) {
      out.words.push_back((take_a ? a.words[ka + w] : 0) |
                          (take_b ? b.words[kb + w] : 0));
    }
    if (take_a) ++i, ka += n;
    if (take_b) ++j, kb += n;
  }
  return out;
}

void SurfaceGrid::ForEachSurfaceVoxel(
    const std::function<void(const Eigen::Vector3d&, size_t)>& fn) const {
  for (size_t bi = 0; bi < bricks_.size(); ++bi) {
    const Brick& b = bricks_[bi];
    for (size_t j = 0; j < b.surface.size(); ++j) {
      fn(Centre(b.key, b.surface[j]), word_begin_[bi] * 64 + j);
    }
  }
}

}  // namespace rir
