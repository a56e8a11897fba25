// SourceLocation, Diagnostic and Diagnostics of graph.h.

#include <algorithm>
#include <climits>
#include <utility>

#include "engine/runtime/graph.h"

namespace rir {

std::string SourceLocation::ToString() const {
  std::string out = file.empty() ? "<graph>" : file;
  if (line > 0) {
    out += ":" + std::to_string(line);
    if (col > 0) out += ":" + std::to_string(col);
  }
  return out;
}

std::string Diagnostic::ToString() const {
  return where.ToString() + ": error: " + message;
}

void Diagnostics::Add(SourceLocation where, std::string message) {
  // Keep file order: by line, then column; errors without a line (command
  // line, whole file) go last. Equal positions keep the order they came in.
  auto key = [](const SourceLocation& w) {
    return std::make_pair(w.line > 0 ? w.line : INT_MAX, w.col);
  };
  Diagnostic d{std::move(where), std::move(message)};
  auto it = std::upper_bound(items_.begin(), items_.end(), d,
                             [&](const Diagnostic& a, const Diagnostic& b) {
                               return key(a.where) < key(b.where);
                             });
  items_.insert(it, std::move(d));
}

std::string Diagnostics::ToString() const {
  std::string out;
  for (const Diagnostic& d : items_) {
    out += d.ToString();
    out += '\n';
  }
  return out;
}

Status Diagnostics::ToStatus() const {
  if (items_.empty()) return Status::Ok();
  std::string text = ToString();
  if (!text.empty() && text.back() == '\n') text.pop_back();
  const size_t n = items_.size();
  return InvalidArgumentError(std::to_string(n) +
                              (n == 1 ? " error" : " errors") +
                              " in the graph:\n" + text);
}

}  // namespace rir
