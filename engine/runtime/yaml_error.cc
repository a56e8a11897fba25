#include "engine/runtime/yaml_error.h"

// Not included by yaml.h: DeepRecursion is declared here.
#include <yaml-cpp/depthguard.h>

namespace rir {

bool IsYamlDepthLimit(const YAML::Exception& e) {
  return dynamic_cast<const YAML::DeepRecursion*>(&e) != nullptr;
}

std::string YamlErrorText(const YAML::Exception& e) {
  if (const auto* deep = dynamic_cast<const YAML::DeepRecursion*>(&e)) {
    // depth() is the level at which the guard threw: the limit itself.
    return "lists and maps nested too deeply: the YAML reader (yaml-cpp) "
           "stops at nesting level " +
           std::to_string(deep->depth()) +
           " (a node inside a list or map is one level deeper)";
  }
  return e.msg;
}

}  // namespace rir
