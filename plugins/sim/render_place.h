#pragma once
// Registration of the sim plugin's node types: sim/RenderPlace
// (render_place.cc) and sim/WriteGroundTruth (write_ground_truth.cc).

#include "engine/runtime/node_registry.h"
#include "engine/runtime/status.h"

namespace rir::sim {

// Registers sim/RenderPlace.
Status RegisterRenderPlace(NodeRegistry& registry);
// Registers sim/WriteGroundTruth.
Status RegisterWriteGroundTruth(NodeRegistry& registry);

}  // namespace rir::sim
