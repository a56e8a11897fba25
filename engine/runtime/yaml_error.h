#pragma once
// Text of a yaml-cpp exception for a message that names the file and line.
//
// yaml-cpp stops at a fixed nesting depth (lists and maps inside each other)
// with the text "bad file"; YamlErrorText says instead that the nesting is
// too deep and what the limit is. Every other exception keeps yaml-cpp's
// own text ("end of map not found", ...).

#include <yaml-cpp/exceptions.h>

#include <string>

namespace rir {

// What is wrong, without the location.
std::string YamlErrorText(const YAML::Exception& e);

// True when `e` is yaml-cpp's nesting limit (not a syntax error).
bool IsYamlDepthLimit(const YAML::Exception& e);

}  // namespace rir
