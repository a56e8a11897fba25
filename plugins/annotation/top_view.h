#pragma once
// Top view (world x-y, z up) of view selection, the paper's Fig. 8 left:
// surface voxels (green when a selected image sees them, red when none
// does), the trajectory of camera centres (grey line, tick order of the
// first camera), and the selected views (blue dots with a line along the
// viewing direction). North-up: +y of the world is up in the image.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/runtime/status.h"
#include "engine/vision/io/frame_views.h"

namespace rir::annotation {

// `picked` indexes views.views; `seen[i]` says whether surface voxel centre
// `centres[i]` is covered. Writes a PNG (at most 1000 px a side) atomically.
Status WriteTopView(const FrameViews& views, const std::vector<size_t>& picked,
                    const std::vector<Eigen::Vector3d>& centres,
                    const std::vector<uint8_t>& seen, const std::string& path);

}  // namespace rir::annotation
