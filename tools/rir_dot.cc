// rir dot: a graph file as Graphviz DOT. Nodes are labelled name + type;
// stream edges are solid, side edges dashed, each labelled with its stream.

#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {
namespace {

std::string Quote(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '\n') {
      out += "\\n";  // DOT's own line break inside a label
      continue;
    }
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

// Side or stream, from the consumer's contract (then the producer's); a
// type that is not registered is drawn as a stream.
bool IsSideEdge(const NodeConfig& consumer, const std::string& in_port,
                const NodeConfig* producer, const std::string& out_port) {
  const NodeRegistry& registry = NodeRegistry::Global();
  if (const NodeTypeEntry* e = registry.Find(consumer.type)) {
    if (const PortSpec* p = e->contract.FindInput(in_port)) {
      return p->kind == PortKind::kSide;
    }
  }
  if (producer != nullptr) {
    if (const NodeTypeEntry* e = registry.Find(producer->type)) {
      if (const PortSpec* p = e->contract.FindOutput(out_port)) {
        return p->kind == PortKind::kSide;
      }
    }
  }
  return false;
}

std::string GraphToDot(const GraphConfig& config) {
  std::ostringstream out;
  out << "digraph " << Quote(config.name.empty() ? "graph" : config.name)
      << " {\n  rankdir=LR;\n  node [shape=box, style=rounded, "
         "fontname=\"Helvetica\"];\n  edge [fontname=\"Helvetica\", "
         "fontsize=10];\n";
  // stream -> (producer node, output port)
  std::map<std::string, std::pair<const NodeConfig*, std::string>> producers;
  for (const NodeConfig& node : config.nodes) {
    out << "  " << Quote(node.name)
        << " [label=" << Quote(node.name + "\n" + node.type) << "];\n";
    for (const auto& [port, stream] : node.outputs) {
      producers.emplace(stream, std::make_pair(&node, port));
    }
  }
  for (const NodeConfig& node : config.nodes) {
    for (const auto& [port, stream] : node.inputs) {
      auto it = producers.find(stream);
      const NodeConfig* producer =
          it == producers.end() ? nullptr : it->second.first;
      const std::string out_port =
          it == producers.end() ? "" : it->second.second;
      std::string from;
      if (producer != nullptr) {
        from = Quote(producer->name);
      } else {
        // Drawn so that the missing producer is visible, not hidden.
        from = Quote("missing:" + stream);
        out << "  " << from << " [label=" << Quote(stream + "\n(no producer)")
            << ", shape=plaintext, fontcolor=red];\n";
      }
      const bool side = IsSideEdge(node, port, producer, out_port);
      out << "  " << from << " -> " << Quote(node.name)
          << " [label=" << Quote(stream) << (side ? ", style=dashed" : "")
          << "];\n";
    }
  }
  out << "}\n";
  return out.str();
}

}  // namespace

int CmdDot(int argc, char** argv) {
  std::vector<std::string> graph_files, sets;
  ArgParser parser(
      "dot", "dot GRAPH [--set k=v]...",
      "Prints GRAPH in Graphviz DOT on stdout: one box per node (name and\n"
      "type), solid edges for streams and dashed edges for side values, each\n"
      "labelled with its stream name. The graph's plugins are loaded to tell\n"
      "side ports from streams; the graph need not be valid otherwise.");
  parser.Positionals("GRAPH", 1, 1, &graph_files, "the graph file (YAML)");
  parser.Repeated("set", "k=v", &sets, "override, as for rir run");
  parser.Epilog(
      "example:\n  rir dot graphs/engine_demo.yaml | dot -Tsvg > "
      "demo.svg");
  if (auto code = parser.Parse(argc, argv)) return *code;

  std::unique_ptr<LoadedGraph> loaded =
      LoadGraph(graph_files[0], sets, /*validate=*/false, std::cerr);
  if (!loaded) return kExitUsage;
  std::cout << GraphToDot(loaded->config);
  return kExitOk;
}

}  // namespace rir::cli
