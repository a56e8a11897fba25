// Entry points of librir_background.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "engine/vision/labels/annotation_types.h"

namespace rir::background {
Status RegisterBuildBackground(NodeRegistry& registry);  // build_background.cc
}  // namespace rir::background

RIR_PLUGIN("background: the OctoMap background model of a place") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::RegisterAnnotationTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::background::RegisterBuildBackground(registry));
  return rir::Status::Ok();
}
