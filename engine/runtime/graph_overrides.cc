// --set overrides of graph args and node parameters.

#include <string>
#include <vector>

#include "engine/runtime/closest_name.h"
#include "engine/runtime/graph.h"
#include "engine/runtime/graph_substitute.h"

namespace rir {

namespace {
const char* const kCommandLine = "<command line>";
}  // namespace

void ApplyOverrides(const std::vector<std::string>& settings,
                    GraphConfig* config, Diagnostics* diags) {
  const SourceLocation where{kCommandLine, 0, 0};
  std::vector<std::string> arg_names, node_names;
  for (const auto& [name, arg] : config->args) arg_names.push_back(name);
  for (const NodeConfig& n : config->nodes) node_names.push_back(n.name);
  for (const std::string& setting : settings) {
    const std::string prefix = "--set " + setting + ": ";
    const size_t eq = setting.find('=');
    if (eq == std::string::npos || eq == 0) {
      diags->Add(where, prefix + "expected ARG=VALUE or NODE.PARAM=VALUE");
      continue;
    }
    const std::string key = setting.substr(0, eq);
    const std::string value = setting.substr(eq + 1);
    const size_t dot = key.find('.');
    if (dot == std::string::npos) {
      auto it = config->args.find(key);
      if (it == config->args.end()) {
        std::string message = prefix + "unknown graph argument '" + key + "'";
        const std::string closest = ClosestName(key, arg_names);
        if (!closest.empty()) message += "; did you mean '" + closest + "'?";
        message += " (graph arguments: " + JoinNames(arg_names) +
                   "; set a node parameter with NODE.PARAM=VALUE)";
        diags->Add(where, message);
        continue;
      }
      it->second.value = value;
      it->second.from_command_line = true;
      continue;
    }
    const std::string node_name = key.substr(0, dot);
    const std::string param = key.substr(dot + 1);
    NodeConfig* node = nullptr;
    for (NodeConfig& n : config->nodes) {
      if (n.name == node_name) node = &n;
    }
    if (node == nullptr) {
      std::string message = prefix + "unknown node '" + node_name + "'";
      const std::string closest = ClosestName(node_name, node_names);
      if (!closest.empty()) message += "; did you mean '" + closest + "'?";
      message += " (nodes: " + JoinNames(node_names) + ")";
      diags->Add(where, message);
      continue;
    }
    if (param.empty()) {
      diags->Add(where,
                 prefix + "no parameter name after '" + node_name + ".'");
      continue;
    }
    // Unknown parameter names are reported by validation, which knows the
    // node's contract.
    ParamSetting& s = node->params[param];
    s.raw_text = value;
    s.text = value;
    s.where = where;
    s.from_command_line = true;
  }
  SubstituteParams(config, /*only_command_line=*/true, diags);
}

}  // namespace rir
