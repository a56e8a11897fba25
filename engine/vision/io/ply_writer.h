#pragma once
// Coloured point clouds as PLY files that MeshLab, CloudCompare and Open3D
// open: "element vertex N" with float x y z (metres) and uchar red green
// blue, binary little-endian or ASCII. Written atomically.
//
// Build a cloud from RGB-D views with AppendRgbdToCloud, thin it with
// VoxelDownsample (voxel_grid.h), then WritePly.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"
#include "engine/vision/geometry/voxel_grid.h"

namespace rir {

enum class PlyEncoding { kBinary, kAscii };

// Points without colours are written white.
Status WritePly(const std::string& path, const ColoredCloud& cloud,
                PlyEncoding encoding = PlyEncoding::kBinary);

enum class CloudColoring {
  kRgb,       // the image colour
  kInstance,  // the instance's display colour; unlabelled pixels grey
};

// Appends every `pixel_stride`-th pixel (in both directions) with valid
// depth inside the camera's depth range, in world coordinates. kInstance
// needs `labels` (same size as the image); colours come from `instances`
// when it knows the id, else DefaultInstanceColor(id).
Status AppendRgbdToCloud(const Camera& camera, const Rigid3d& world_from_camera,
                         const RgbdImage& image, const LabelMap* labels,
                         const InstanceTable* instances, CloudColoring coloring,
                         int pixel_stride, ColoredCloud* cloud);

// A point cloud with instance and category labels (the place's cloud.ply).
struct LabelledCloud {
  std::vector<Eigen::Vector3f> points;  // metres, world
  std::vector<cv::Vec3b> colors_bgr;
  std::vector<int32_t> instances;            // 0: unlabelled
  std::vector<uint16_t> categories;          // 0: none, else names[id - 1]
  std::vector<std::string> category_names;   // id 1, 2, ...
};

// Binary little-endian PLY, version 1 of rir's labelled cloud: one vertex
// element with float x y z, uchar red green blue, int instance, ushort
// category (21 bytes per point); the header carries "comment rir
// labelled_cloud 1" and one "comment category ID NAME" per category.
// Viewers show x y z and colour and list the extra properties as scalars.
// All vectors must have points.size() entries; category names must be one
// line each.
Status WriteLabelledPly(const std::string& path, const LabelledCloud& cloud);

// Reads a file WriteLabelledPly wrote. Fails naming the file when it is
// missing, is not that layout or version, or is cut short (sizes are checked
// before anything is allocated).
StatusOr<LabelledCloud> ReadLabelledPly(const std::string& path);

}  // namespace rir
