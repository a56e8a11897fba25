#pragma once
// The data-flow checks of graph validation that read the port
// declarations beyond names and types (PortSpec::same_source_as,
// PortSpec::artifacts), on an acyclic graph whose streams all resolve:
//  - lineage: an input declared SameSourceAs(Q) must descend from every
//    root node (a node without connected inputs: a source, a reader of
//    files) that input Q descends from, so that a TRAJECTORY is made from
//    the frames of the SEQUENCE it is combined with;
//  - artifacts: an input declaring artifact kinds must read an output that
//    declares each of them (a place manifest needs the records of the label
//    maps, not of a top view).
// Each error names the node, the port and the nodes involved, at the
// input's file:line:col.

#include <vector>

#include "engine/runtime/graph.h"

namespace rir {

// `entries[i]` is the type of config.nodes[i], or nullptr when unknown
// (such nodes and their edges are skipped: they were reported).
void CheckDataflow(const GraphConfig& config,
                   const std::vector<const NodeTypeEntry*>& entries,
                   Diagnostics* diags);

}  // namespace rir
