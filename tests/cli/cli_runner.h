#pragma once
// Runs the built `rir` binary (or any program) as a child process for the
// CLI tests, capturing exit code, stdout and stderr.

#include <map>
#include <string>
#include <vector>

namespace rir::cli_test {

struct RunResult {
  int exit_code = -1;   // the process's exit status; -1 if it did not exit
  std::string out;      // stdout
  std::string err;      // stderr
  std::string command;  // as run, for failure messages
};

// Runs `program args...` with extra environment variables `env` (added to
// this process's environment). Arguments are passed verbatim.
RunResult RunProgram(const std::string& program,
                     const std::vector<std::string>& args,
                     const std::map<std::string, std::string>& env = {});

// Runs the built rir binary with RIR_PLUGIN_PATH set to this build's plugin
// folder (unless `env` sets it).
RunResult RunRir(const std::vector<std::string>& args,
                 const std::map<std::string, std::string>& env = {});

// A fresh empty folder under the system temp folder, removed by the caller.
std::string MakeTempDir(const std::string& prefix);
std::string ReadFileOrEmpty(const std::string& path);
void WriteFileOrDie(const std::string& path, const std::string& contents);

}  // namespace rir::cli_test
