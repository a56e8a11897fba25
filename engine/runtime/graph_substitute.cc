#include "engine/runtime/graph_substitute.h"

#include <vector>

#include "engine/runtime/closest_name.h"

namespace rir {

bool SubstituteArgs(const std::string& raw,
                    const std::map<std::string, GraphArg>& args,
                    std::string* out, bool* used_command_line,
                    std::string* error) {
  std::string result;
  *used_command_line = false;
  size_t i = 0;
  while (i < raw.size()) {
    const char c = raw[i];
    if (c != '$') {
      result += c;
      ++i;
      continue;
    }
    if (i + 1 < raw.size() && raw[i + 1] == '$') {
      result += '$';
      i += 2;
      continue;
    }
    if (i + 1 >= raw.size() || raw[i + 1] != '{') {
      result += c;  // a lone "$" is just a character
      ++i;
      continue;
    }
    const size_t close = raw.find('}', i + 2);
    if (close == std::string::npos) {
      *error = "unterminated ${ in '" + raw + "' (write ${name})";
      return false;
    }
    const std::string name = raw.substr(i + 2, close - i - 2);
    auto it = args.find(name);
    if (it == args.end()) {
      std::vector<std::string> names;
      for (const auto& [n, arg] : args) names.push_back(n);
      *error = "unknown graph argument ${" + name + "} in '" + raw + "'";
      const std::string closest = ClosestName(name, names);
      if (!closest.empty()) *error += "; did you mean ${" + closest + "}?";
      *error += " (graph arguments: " + JoinNames(names) + ")";
      return false;
    }
    result += it->second.value;
    if (it->second.from_command_line) *used_command_line = true;
    i = close + 1;
  }
  *out = std::move(result);
  return true;
}

void SubstituteParams(GraphConfig* config, bool only_command_line,
                      Diagnostics* diags) {
  for (NodeConfig& node : config->nodes) {
    for (auto& [name, setting] : node.params) {
      bool used_command_line = false;
      std::string error;
      std::string text;
      if (SubstituteArgs(setting.raw_text, config->args, &text,
                         &used_command_line, &error)) {
        setting.text = std::move(text);
        setting.relative_to_cwd =
            setting.from_command_line || used_command_line;
      } else if (!only_command_line || setting.from_command_line) {
        std::string prefix = setting.from_command_line
                                 ? "--set " + node.name + "." + name + "=" +
                                       setting.raw_text + ": "
                                 : "";
        diags->Add(setting.where, prefix + "node '" + node.name +
                                      "': parameter " + name + ": " + error);
      }
    }
  }
}

}  // namespace rir
