#pragma once
// Text forms of parameter values, shared by params.cc and the graph code.
// ParseParamValue itself is declared in params.h.

#include <string>

namespace rir {

// Shortest decimal text that reads back as exactly `x` ("0.3", "2", "1e-06").
std::string FormatNumber(double x);

// `s` as a YAML scalar: plain when that reads back as the same string,
// otherwise double-quoted with \" and \\ escaped.
std::string QuoteIfNeeded(const std::string& s);

}  // namespace rir
