// rir validate: check graph files (with their plugins) without running them.

#include <iostream>
#include <string>
#include <vector>

#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {

int CmdValidate(int argc, char** argv) {
  std::vector<std::string> graph_files, sets;
  ArgParser parser(
      "validate", "validate GRAPH... [--set k=v]...",
      "Parses each GRAPH, loads the plugins it lists and checks everything\n"
      "that can be checked before a run: node types, ports, streams, types\n"
      "on edges, cycles, parameters. Prints every error as\n"
      "file:line:col: error: message, and exits 2 if any graph fails.");
  parser.Positionals("GRAPH...", 1, -1, &graph_files, "graph files (YAML)");
  parser.Repeated("set", "k=v", &sets,
                  "override applied to every graph before validation");
  if (auto code = parser.Parse(argc, argv)) return *code;

  int failed = 0;
  for (const std::string& file : graph_files) {
    std::unique_ptr<LoadedGraph> loaded =
        LoadGraph(file, sets, /*validate=*/true, std::cerr);
    if (!loaded) {
      ++failed;
      continue;
    }
    std::cout << file << ": ok (" << loaded->graph.nodes.size() << " nodes)\n";
  }
  if (failed > 0) {
    std::cerr << "rir validate: " << failed << " of " << graph_files.size()
              << " graph" << (graph_files.size() == 1 ? "" : "s")
              << " failed\n";
    return kExitUsage;
  }
  return kExitOk;
}

}  // namespace rir::cli
