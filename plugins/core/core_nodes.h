#pragma once
// Registration functions of the core plugin's node types. Each node class
// lives in its own source file (in an anonymous namespace); plugin.cc calls
// these from the plugin's registration function.

#include "engine/runtime/node_registry.h"
#include "engine/runtime/status.h"

namespace rir::core {

Status RegisterTicks(NodeRegistry& registry);         // core/Ticks
Status RegisterStride(NodeRegistry& registry);        // core/Stride
Status RegisterCountPackets(NodeRegistry& registry);  // core/CountPackets
Status RegisterWriteText(NodeRegistry& registry);     // core/WriteText

}  // namespace rir::core
