#pragma once
// Surface voxels of the fused depth of all images, and which of them one
// image sees by projection: the coverage sets of greedy view selection
// (annotation/SelectViews, paper §4.4).
//
// Surface (pass 1, AddDepth for every image, then Finalize): every image's
// depth, back-projected with its pose, counts points per voxel of a regular
// grid of size s (voxel (i, j, k) covers [i s, (i + 1) s) per axis, as in
// VoxelGrid). Voxels holding >= min_points points are surface voxels. The
// counts live in bricks of 16^3 voxels, one saturating byte per voxel
// (4 KiB per brick any point fell in): memory grows with the scene's volume,
// not with the number of images.
//
// Seen (pass 2, Visible): a surface voxel is seen by an image when its
// centre
//  - is in front of the camera at depth z within [depth_min_m, depth_max_m],
//  - projects onto the image (its nearest pixel exists), and
//  - the image's depth d at that pixel is valid and |z - d| <= tol(z),
//    tol(z) = max(max_depth_diff_m, max_relative_depth_diff * z).
// z > d + tol: occluded, something nearer is in the way. z < d - tol: the
// image looks through the voxel; that is a "through" vote. A voxel seen
// through by more images than see it is not surface but free space holding
// outliers (flying pixels at depth edges, noise), see Votes. Optional
// viewing-angle test (max_view_angle_deg < 90): the image's surface normal
// at the pixel (NormalsFromDepth) must be within that angle of the ray to
// the camera; pixels without a normal (depth edges, holes) see nothing. Off,
// a grazing view that still measures the voxel's depth counts as seeing it.
//
// A seen set is a bitset over the surface voxels of the bricks the image
// touches. Surface voxels are numbered brick by brick, each brick padded to
// whole 64-bit words, so sets and the coverage state are plain word arrays
// and a gain is a popcount (a few KiB per image).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"
#include "engine/vision/geometry/voxel_grid.h"

namespace rir {

struct VisibilityOptions {
  double max_depth_diff_m = 0.03;         // tolerance floor
  double max_relative_depth_diff = 0.03;  // tolerance per metre of depth
  double max_view_angle_deg = 90.0;       // >= 90: no normal test
};

// The surface voxels one image sees: for each touched brick (ascending brick
// index) the brick's words, concatenated.
struct VisibleSet {
  std::vector<uint32_t> bricks;
  std::vector<uint64_t> words;
  int64_t Count() const;  // number of voxels seen
};

// Per surface voxel (indexed by bit, see SurfaceGrid), saturating counts of
// the images that see it and of those that look through it.
struct Votes {
  std::vector<uint16_t> seen, through;
};

class SurfaceGrid {
 public:
  // voxel_size_m must be finite and > 0.
  static StatusOr<SurfaceGrid> Create(double voxel_size_m);

  // Pass 1: adds the points of every pixel_stride-th pixel (per axis) of
  // `depth_m` (CV_32FC1 of the camera's size, 0 = invalid) whose depth is in
  // the camera's range. Fails naming the mismatch when the depth image does
  // not fit the camera.
  Status AddDepth(const Camera& camera, const Rigid3d& world_from_camera,
                  const cv::Mat& depth_m, int pixel_stride);
  // Ends pass 1: keeps the voxels with >= min_points (1..255) points and
  // frees the counts. AddDepth must not be called afterwards.
  void Finalize(int min_points);

  int64_t num_surface_voxels() const { return num_surface_; }
  // Words of a coverage bitset (bits past a brick's voxels stay 0).
  size_t num_words() const {
    return word_begin_.empty() ? 0 : word_begin_.back();
  }
  size_t num_bricks_touched() const { return bricks_.size(); }

  // Pass 2: the surface voxels `depth_m` sees from `world_from_camera`.
  // With `votes` (sized num_words() * 64 by the caller), adds this image's
  // seen and through votes. Same errors as AddDepth.
  StatusOr<VisibleSet> Visible(const Camera& camera,
                               const Rigid3d& world_from_camera,
                               const cv::Mat& depth_m,
                               const VisibilityOptions& options,
                               Votes* votes = nullptr) const;

  // Voxels of `set` whose bit in `state` is 0.
  int64_t CountNew(const VisibleSet& set,
                   const std::vector<uint64_t>& state) const;
  // Sets the bits of `set` in `state` (num_words() long).
  void Mark(const VisibleSet& set, std::vector<uint64_t>* state) const;
  // The voxels of `a` or `b` (sets of this grid): what several images seen
  // together cover, e.g. all cameras of a rig frame.
  VisibleSet Union(const VisibleSet& a, const VisibleSet& b) const;

  // Calls fn(centre, bit) for every surface voxel, bit being its global bit
  // index (word bit / 64, bit % 64).
  void ForEachSurfaceVoxel(
      const std::function<void(const Eigen::Vector3d&, size_t)>& fn) const;

 private:
  struct Brick {
    VoxelKey key;                       // brick coordinates (voxel key / 16)
    std::unique_ptr<uint8_t[]> counts;  // pass 1: 16^3 point counts
    std::vector<uint16_t> surface;      // after Finalize: local offsets
  };
  explicit SurfaceGrid(double voxel_size_m) : voxel_size_m_(voxel_size_m) {}
  Eigen::Vector3d Centre(const VoxelKey& brick, uint16_t local) const;

  double voxel_size_m_;
  bool finalized_ = false;
  int64_t num_surface_ = 0;
  std::unordered_map<VoxelKey, uint32_t, VoxelKeyHash> index_;  // pass 1
  std::vector<Brick> bricks_;
  std::vector<size_t> word_begin_;  // per brick, plus the end
};

}  // namespace rir
