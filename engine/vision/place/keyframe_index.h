#pragma once
// KeyframeIndex: which keyframe images overlap a camera view, by what they
// see, not by how far their cameras are. Each keyframe image's depth points
// are binned into coarse voxels (voxel_size_m, 0.2 m by default); an
// inverted index maps each occupied voxel to the images that saw points in
// it. A query tests every occupied voxel against the query camera's frustum
// and depth range [depth_min_m, depth_max_m], widened by the voxel's
// half-diagonal (a voxel partly inside counts), and ranks the images by the
// number of such voxels they share with the view. Occlusion is not tested:
// a keyframe seeing a wall's other side shares its voxels; the ranking and
// the caller's own depth test sort that out.
//
// Cost: one transform and projection per occupied voxel (a room of
// 5 x 5 x 3 m holds a few thousand surface voxels at 0.2 m) plus one
// increment per posting: microseconds (keyframe_index_bench).
//
// The index is built from a keyframe set (Build) or image by image from
// any images with depth and a pose (KeyframeIndexBuilder: e.g. every
// training image, for the nearest-view baselines); (frame, camera) in the
// results are what the caller passed.

#include <cstdint>
#include <utility>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/place/keyframes.h"
#include "engine/vision/types.h"

namespace rir {

struct KeyframeIndexOptions {
  // 0.2 m: coarser than any object testing looks for, so a room has few
  // voxels to test, fine enough that a wall's ends are told apart.
  double voxel_size_m = 0.2;
  int pixel_stride = 4;  // every n-th depth pixel per axis is binned
  int min_points = 4;    // points of an image a voxel needs (noise)
};

struct KeyframeOverlap {
  int frame = 0;   // KeyframeSet::frames index
  int camera = 0;  // rig camera
  int64_t shared_voxels = 0;
  double fraction = 0;  // shared / the keyframe image's voxels
};

class KeyframeIndexBuilder;

class KeyframeIndex {
 public:
  // Every image of `set`; frame = KeyframeSet::frames index.
  static StatusOr<KeyframeIndex> Build(
      const KeyframeSet& set, const KeyframeIndexOptions& options = {});

  // The keyframe images sharing >= min_shared voxels with the view of
  // `camera` (intrinsics, size, depth range) at `world_from_camera`, most
  // shared first (ties: smaller frame, then camera); the first
  // `max_results` of them (0: all).
  std::vector<KeyframeOverlap> Query(const Camera& camera,
                                     const Rigid3d& world_from_camera,
                                     int64_t min_shared = 1,
                                     size_t max_results = 0) const;

  size_t num_voxels() const { return centres_.size() / 3; }
  size_t num_images() const { return image_frame_.size(); }
  double voxel_size_m() const { return voxel_size_m_; }

 private:
  double voxel_size_m_ = 0.2;
  std::vector<float> centres_;        // x y z per voxel
  std::vector<uint64_t> post_begin_;  // per voxel, plus the end
  std::vector<uint32_t> postings_;    // image ids
  std::vector<int> image_frame_, image_camera_;
  std::vector<int64_t> image_voxels_;
  friend class KeyframeIndexBuilder;
};

class KeyframeIndexBuilder {
 public:
  // Fails on options out of range.
  static StatusOr<KeyframeIndexBuilder> Create(
      const KeyframeIndexOptions& options = {});
  // Adds the image of camera `cam` (intrinsics, size, depth range) at
  // `world_from_camera` with `depth` (CV_32FC1 metres of cam's size);
  // queries report it as (frame, camera).
  Status Add(int frame, int camera, const Camera& cam,
             const Rigid3d& world_from_camera, const cv::Mat& depth);
  // The index; the builder is empty afterwards.
  KeyframeIndex Finish();

 private:
  KeyframeIndexOptions options_;
  KeyframeIndex index_;
  std::vector<std::pair<uint64_t, uint32_t>> postings_;  // voxel, image
};

}  // namespace rir
