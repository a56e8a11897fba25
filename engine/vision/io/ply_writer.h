#pragma once
// Coloured point clouds as PLY files that MeshLab, CloudCompare and Open3D
// open: "element vertex N" with float x y z (metres) and uchar red green
// blue, binary little-endian or ASCII. Written atomically.
//
// Build a cloud from RGB-D views with AppendRgbdToCloud, thin it with
// VoxelDownsample (voxel_grid.h), then WritePly.

#include <string>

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

}  // namespace rir
