#pragma once
// Registration of the sim plugin's node types (see render_place.cc).

#include "engine/runtime/node_registry.h"
#include "engine/runtime/status.h"

namespace rir::sim {

// Registers sim/RenderPlace.
Status RegisterRenderPlace(NodeRegistry& registry);

}  // namespace rir::sim
