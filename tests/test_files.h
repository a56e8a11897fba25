#pragma once
// Helpers of the whole-graph tests: read a file whole, run the rir binary
// with its output in a log file.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rir::testing {

// The bytes of `path`, or "" when it cannot be read.
inline std::string FileText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// Runs `binary args` with stdout and stderr in `log`; the system() status.
inline int RunLogged(const std::string& binary, const std::string& args,
                     const std::filesystem::path& log) {
  const std::string cmd = binary + " " + args + " > " + log.string() + " 2>&1";
  return std::system(cmd.c_str());
}

}  // namespace rir::testing
