#pragma once
// ${arg} substitution in graph parameter values.

#include <map>
#include <string>

#include "engine/runtime/graph.h"

namespace rir {

// Replaces every ${name} in `raw` by the value of graph argument `name`.
// "$$" stands for a literal "$". On success writes `out` and sets
// `*used_command_line` when a substituted arg was set by --set. On an
// unknown arg or an unterminated "${" returns false with `error` naming it.
bool SubstituteArgs(const std::string& raw,
                    const std::map<std::string, GraphArg>& args,
                    std::string* out, bool* used_command_line,
                    std::string* error);

}  // namespace rir
