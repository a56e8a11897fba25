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

}  // namespace rir
