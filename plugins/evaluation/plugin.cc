// Entry points of librir_evaluation.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/labels/annotation_types.h"
#include "engine/vision/io/vision_types_io.h"

namespace rir::evaluation {
Status RegisterLabelMetrics(NodeRegistry& registry);  // label_metrics_node.cc
}  // namespace rir::evaluation

RIR_PLUGIN("evaluation: the paper's per-pixel recall and precision") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::RegisterAnnotationTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::evaluation::RegisterLabelMetrics(registry));
  return rir::Status::Ok();
}
