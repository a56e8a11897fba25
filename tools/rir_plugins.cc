// rir plugins: every plugin library on the search path, its header, and the
// node types it registers.

#include <iostream>
#include <string>
#include <vector>

#include "engine/runtime/node_registry.h"
#include "engine/runtime/plugin_loader.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {

int CmdPlugins(int argc, char** argv) {
  bool names_only = false;
  ArgParser parser(
      "plugins", "plugins [--names]",
      "Lists every librir_<name>.so found on the plugin search path (first\n"
      "hit per name), loads it, and prints its plain-C header (ABI, engine\n"
      "and library versions, build type) and the node types it registers.\n"
      "A library that fails to load is listed with the reason; the exit code\n"
      "is then 1.");
  parser.Flag("names", &names_only, "print only the node type names");
  parser.Epilog(
      "search path: RIR_PLUGIN_PATH (colon-separated), then the build "
      "tree's\nplugin folder, then the install folder.");
  if (auto code = parser.Parse(argc, argv)) return *code;

  PluginLoader& loader = PluginLoader::Global();
  if (!names_only) {
    std::cout << "search path:\n";
    for (const std::string& dir : loader.SearchPath()) {
      std::cout << "  " << dir << "\n";
    }
  }
  int failures = 0;
  const auto libraries = FindPluginLibraries();
  if (libraries.empty() && !names_only) {
    std::cout << "no plugin libraries found\n";
  }
  for (const auto& [name, path] : libraries) {
    StatusOr<const PluginInfo*> loaded =
        loader.Load(path, NodeRegistry::Global());
    if (!loaded.ok()) {
      ++failures;
      std::cerr << "rir plugins: " << path << ": " << loaded.status() << "\n";
      continue;
    }
    const PluginInfo& info = **loaded;
    if (names_only) {
      for (const std::string& type : info.node_types) std::cout << type << "\n";
      continue;
    }
    std::cout << "\n"
              << info.name << "  " << info.path << "\n"
              << "  " << info.description << "\n"
              << "  abi " << info.abi_version << ", engine "
              << info.engine_version << ", " << info.compiler << ", "
              << info.stdlib_abi << ", build " << info.build_type << "\n"
              << "  eigen " << info.eigen_version << ", opencv "
              << info.opencv_version << ", pcl " << info.pcl_version
              << ", ceres " << info.ceres_version << ", octomap "
              << info.octomap_version << "\n"
              << "  node types (" << info.node_types.size() << "):\n";
    for (const std::string& type : info.node_types) {
      const NodeTypeEntry* entry = NodeRegistry::Global().Find(type);
      std::cout << "    " << type;
      if (entry != nullptr) {
        std::cout << "  [" << NodeRoleName(entry->contract.Role()) << "]  "
                  << entry->contract.doc;
      }
      std::cout << "\n";
    }
  }
  return failures == 0 ? kExitOk : kExitRunFailed;
}

}  // namespace rir::cli
