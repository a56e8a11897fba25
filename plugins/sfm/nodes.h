#pragma once
// Node registration of plugins/sfm (see README.md for the nodes' contracts).

#include "engine/runtime/node_registry.h"
#include "engine/vision/geometry/voxel_grid.h"

RIR_DECLARE_TYPE_KEY(rir::ColoredCloud, "rir.ColoredCloud");

namespace rir::sfm {

Status RegisterKeypointsNode(NodeRegistry& registry);
Status RegisterPanoramicSfmNode(NodeRegistry& registry);
Status RegisterWriteSfmNode(NodeRegistry& registry);

}  // namespace rir::sfm
