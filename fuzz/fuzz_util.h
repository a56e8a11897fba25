#pragma once
// Shared checks of the libFuzzer harnesses: a parser may refuse any input,
// but its message must name the file it was given; anything else (a crash,
// an exception escaping, a message without the file) aborts, which libFuzzer
// reports as a crash with the input.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace rir::fuzz {

inline std::string Text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Aborts unless `message` mentions `source`.
inline void RequireNamesFile(const std::string& message,
                             const std::string& source) {
  if (message.find(source) == std::string::npos) {
    std::fprintf(stderr, "error message does not name %s: %s\n", source.c_str(),
                 message.c_str());
    std::abort();
  }
}

// Aborts with `what` when `ok` is false: an invariant of a parsed value.
inline void Require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "invariant broken: %s\n", what);
    std::abort();
  }
}

}  // namespace rir::fuzz
