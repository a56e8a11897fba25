// Entry points of librir_annotation.so (see engine/runtime/plugin_abi.h).

#include "engine/runtime/plugin_abi.h"
#include "engine/vision/io/vision_types_io.h"
#include "engine/vision/labels/annotation_types.h"
#include "plugins/annotation/annotation_nodes.h"

RIR_PLUGIN(
    "annotation: view selection, simulated annotator, instance "
    "association, label propagation, place directory, SfM results read "
    "back") {
  RIR_RETURN_IF_ERROR(rir::RegisterVisionTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::RegisterAnnotationTypes(registry.types()));
  RIR_RETURN_IF_ERROR(rir::annotation::RegisterSelectViews(registry));
  RIR_RETURN_IF_ERROR(rir::annotation::RegisterSimulatedAnnotator(registry));
  RIR_RETURN_IF_ERROR(rir::annotation::RegisterAssociateInstances(registry));
  RIR_RETURN_IF_ERROR(rir::annotation::RegisterPropagateLabels(registry));
  RIR_RETURN_IF_ERROR(rir::annotation::RegisterWriteResults(registry));
  RIR_RETURN_IF_ERROR(rir::annotation::RegisterReadSfm(registry));
  RIR_RETURN_IF_ERROR(rir::annotation::RegisterReadPlace(registry));
  RIR_RETURN_IF_ERROR(rir::annotation::RegisterPlaceManifest(registry));
  return rir::Status::Ok();
}
