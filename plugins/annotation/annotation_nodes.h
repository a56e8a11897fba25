#pragma once
// Registration functions of the annotation plugin's node types (paper §4.4).
// Each node class lives in its own source file; plugin.cc calls these.

#include "engine/runtime/node_registry.h"
#include "engine/runtime/status.h"

namespace rir::annotation {

Status RegisterSelectViews(NodeRegistry& registry);  // SelectViews
Status RegisterSimulatedAnnotator(
    NodeRegistry& registry);  // SimulatedAnnotator
Status RegisterAssociateInstances(
    NodeRegistry& registry);                             // AssociateInstances
Status RegisterPropagateLabels(NodeRegistry& registry);  // PropagateLabels
Status RegisterWriteResults(NodeRegistry& registry);     // WriteResults
Status RegisterReadSfm(NodeRegistry& registry);          // ReadSfm
Status RegisterReadPlace(NodeRegistry& registry);        // ReadPlace
Status RegisterPlaceManifest(NodeRegistry& registry);    // PlaceManifest

}  // namespace rir::annotation
