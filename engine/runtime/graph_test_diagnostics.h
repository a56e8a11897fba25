#pragma once
// A gtest check of the validator's diagnostics, for the graph tests.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "engine/runtime/graph.h"

namespace rir::testing {

// Exactly one diagnostic in `diags`, at `line`, containing every needle.
inline ::testing::AssertionResult OneDiagnostic(
    const Diagnostics& diags, int line,
    const std::vector<std::string>& needles) {
  if (diags.items().size() != 1) {
    return ::testing::AssertionFailure()
           << "expected 1 diagnostic, got " << diags.items().size() << ":\n"
           << diags.ToString();
  }
  const Diagnostic& d = diags.items()[0];
  if (d.where.line != line) {
    return ::testing::AssertionFailure()
           << "expected line " << line << ": " << d.ToString();
  }
  for (const std::string& needle : needles) {
    if (d.message.find(needle) == std::string::npos) {
      return ::testing::AssertionFailure()
             << "expected '" << needle << "' in: " << d.ToString();
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace rir::testing
