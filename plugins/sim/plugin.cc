// Entry points of librir_sim.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "plugins/sim/render_place.h"

RIR_PLUGIN("sim: place simulator (rendered RGB-D rig frames with ground truth)") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::sim::RegisterRenderPlace(registry));
  RIR_RETURN_IF_ERROR(rir::sim::RegisterWriteGroundTruth(registry));
  return rir::Status::Ok();
}
