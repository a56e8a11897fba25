// Entry points of librir_objects.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "engine/vision/labels/annotation_types.h"

namespace rir::objects {
Status RegisterBuildLibrary(NodeRegistry& registry);  // build_library.cc
}  // namespace rir::objects

RIR_PLUGIN("objects: the object library of a place (SIFT clusters, paper 5.2)") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::RegisterAnnotationTypes(registry.types()));
  return rir::objects::RegisterBuildLibrary(registry);
}
