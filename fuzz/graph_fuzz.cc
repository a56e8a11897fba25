// Graph files: ParseGraphString, --set overrides and ValidateGraph against
// the parser tests' node types (engine/runtime/graph_test_nodes.h: a source,
// a parallel stream node, a collector, a side node and a writer with every
// parameter kind), so that type checks, cycles and parameter parsing run.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/graph.h"
#include "engine/runtime/graph_test_nodes.h"
#include "fuzz/fuzz_util.h"

namespace {

const rir::NodeRegistry& Registry() {
  static rir::NodeRegistry* registry = [] {
    auto* r = new rir::NodeRegistry();
    rir::testing::RegisterTestNodes(r);
    return r;
  }();
  return *registry;
}

// Every diagnostic names the graph file, or the command line for a value
// that came from --set.
void CheckDiagnostics(const rir::Diagnostics& diags) {
  for (const rir::Diagnostic& d : diags.items()) {
    if (d.where.file == "<command line>") continue;
    rir::fuzz::RequireNamesFile(d.ToString(), "fuzz.yaml");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = rir::fuzz::Text(data, size);
  rir::Diagnostics diags;
  rir::GraphConfig config = rir::ParseGraphString(text, "fuzz.yaml", &diags);
  CheckDiagnostics(diags);
  if (!diags.empty()) return 0;
  // A fixed override of an arg and of a parameter of the first node: the
  // substitution paths of --set.
  std::vector<std::string> sets;
  if (!config.args.empty()) sets.push_back(config.args.begin()->first + "=7");
  if (!config.nodes.empty()) sets.push_back(config.nodes[0].name + ".count=2");
  rir::Diagnostics override_diags;
  rir::ApplyOverrides(sets, &config, &override_diags);
  if (!override_diags.empty()) return 0;
  rir::ValidatedGraph graph = rir::ValidateGraph(config, Registry(), &diags);
  CheckDiagnostics(diags);
  if (diags.empty()) {
    rir::fuzz::Require(graph.nodes.size() == config.nodes.size(),
                       "a valid graph keeps every node");
    (void)graph.ResolvedParams();
  }
  // One node entry alone (NodeRunner's parser).
  rir::Diagnostics node_diags;
  (void)rir::ParseNodeString(text, "fuzz.yaml", &node_diags);
  CheckDiagnostics(node_diags);
  return 0;
}
