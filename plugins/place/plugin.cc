// Entry points of librir_place.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "engine/vision/labels/annotation_types.h"

namespace rir::place {
Status RegisterSelectKeyframes(NodeRegistry& registry);  // select_keyframes.cc
Status RegisterDenseCloud(NodeRegistry& registry);       // dense_cloud_node.cc
}  // namespace rir::place

RIR_PLUGIN("place: keyframes and the dense labelled cloud of a place") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::RegisterAnnotationTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::place::RegisterSelectKeyframes(registry));
  RIR_RETURN_IF_ERROR(rir::place::RegisterDenseCloud(registry));
  return rir::Status::Ok();
}
