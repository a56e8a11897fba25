// Entry points of librir_core.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "plugins/core/core_nodes.h"

RIR_PLUGIN("core: generic sources, filters, counters and text writers") {
  RIR_RETURN_IF_ERROR(rir::core::RegisterTicks(registry));
  RIR_RETURN_IF_ERROR(rir::core::RegisterStride(registry));
  RIR_RETURN_IF_ERROR(rir::core::RegisterCountPackets(registry));
  RIR_RETURN_IF_ERROR(rir::core::RegisterWriteText(registry));
  return rir::Status::Ok();
}
