// Entry points of librir_baselines.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "engine/vision/labels/annotation_types.h"
#include "plugins/baselines/baselines_nodes.h"

RIR_PLUGIN(
    "baselines: the paper's nearest-view baselines (NN pose, bg+fgwarp)") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::RegisterAnnotationTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::baselines::RegisterNearestPoseLabels(registry));
  RIR_RETURN_IF_ERROR(rir::baselines::RegisterWarpTrainingLabels(registry));
  return rir::Status::Ok();
}
