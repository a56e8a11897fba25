#pragma once
// The dense labelled point cloud of a place (cloud.ply, for MeshLab,
// CloudCompare, Open3D): every training image's depth points in world
// coordinates (training trajectory poses), thinned by a voxel filter that
// keeps, per occupied voxel, the mean position, the mean colour and the
// majority instance label of the points that fell into it.
//
// Memory grows with the number of occupied voxels (about 70 bytes each in a
// hash map), never with the number of images: the tea area's 21,175 frames
// add points to the same voxels. The voxel filter is what PCL's VoxelGrid
// does (PCL is not a dependency), with a label vote added.
//
// Label vote per voxel: the candidates of the Misra–Gries summary with
// kLabelSlots slots — a label held by more than 1 / (kLabelSlots + 1) of
// the voxel's labelled points is kept, so a true majority always wins,
// with fixed memory per voxel. Unlabelled points (id 0: the propagation
// was unsure there) do not vote; a voxel without labelled points gets 0.

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/io/ply_writer.h"
#include "engine/vision/types.h"

namespace rir {

struct DenseCloudOptions {
  // 2 cm, the background model's resolution: the sensor's depth noise at
  // 2-4 m is 1-3 cm, so a finer grid resolves noise, and memory and file
  // grow as 1/voxel^2 of the surface (the tea area: 33 M points, 670 MB
  // and ~3.5 GB while building at 1 cm; a quarter of that at 2 cm).
  double voxel_size_m = 0.02;
  // Every 2nd pixel per axis: at 570 px focal a 2 cm voxel still gets a
  // point from every image up to ~5 m, and overlapping images add more.
  int pixel_stride = 2;
};

class DenseCloudBuilder {
 public:
  static constexpr int kLabelSlots = 3;

  static StatusOr<DenseCloudBuilder> Create(const DenseCloudOptions& options);
  DenseCloudBuilder(DenseCloudBuilder&&) noexcept;
  DenseCloudBuilder& operator=(DenseCloudBuilder&&) noexcept;
  ~DenseCloudBuilder();

  // Adds the pixels with depth in the camera's range. `labels` is CV_32SC1
  // of the image's size, or empty (no labels). Fails naming the camera when
  // the images do not fit it.
  Status Add(const Camera& camera, const Rigid3d& world_from_camera,
             const RgbdImage& image, const cv::Mat& labels);

  int64_t num_voxels() const;
  int64_t num_points_added() const { return points_added_; }

  // The voxels as points sorted by voxel key; category ids index the
  // sorted category names of `instances` from 1 (0: none).
  LabelledCloud Finish(const InstanceTable& instances) const;

 private:
  struct Impl;
  explicit DenseCloudBuilder(const DenseCloudOptions& options);
  std::unique_ptr<Impl> impl_;
  int64_t points_added_ = 0;
};

}  // namespace rir
