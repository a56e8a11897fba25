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

// Sets ParamSetting::text (and relative_to_cwd) of every node parameter from
// its raw_text and the current arg values. Failures are reported to `diags`
// for every setting, or only for --set ones when `only_command_line` (file
// settings were reported when the file was parsed).
void SubstituteParams(GraphConfig* config, bool only_command_line,
                      Diagnostics* diags);

}  // namespace rir
