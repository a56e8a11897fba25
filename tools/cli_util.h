#pragma once
// Shared pieces of the `rir` subcommands: exit codes, a small argument
// parser with generated --help, and loading + validating a graph file with
// its plugins.
//
// Exit codes (every subcommand): 0 success, 1 the run failed, 2 usage or
// validation error. Errors go to stderr, results to stdout.

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/runtime/graph.h"
#include "engine/runtime/node_registry.h"
#include "engine/runtime/status.h"

namespace rir::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitUsage = 2;

// Parses "--name value", "--name=value", boolean "--name", repeated options
// and positionals. Unknown options, missing values and a wrong number of
// positionals are usage errors that name the offending argument.
class ArgParser {
 public:
  // `usage` is the synopsis line after "rir ", `summary` one paragraph.
  ArgParser(std::string command, std::string usage, std::string summary);

  void Flag(const std::string& name, bool* value, std::string doc);
  void Option(const std::string& name, const std::string& metavar,
              std::string* value, std::string doc);
  void Repeated(const std::string& name, const std::string& metavar,
                std::vector<std::string>* values, std::string doc);
  // Positional arguments; `max` < 0 means unbounded.
  void Positionals(const std::string& metavar, int min, int max,
                   std::vector<std::string>* values, std::string doc);
  // Free text appended to --help (examples, notes).
  void Epilog(std::string text) { epilog_ = std::move(text); }

  // Parses argv[1..argc) (argv[0] is the subcommand name). Returns an exit
  // code when the command must stop now: 0 after printing --help to stdout,
  // 2 after printing a usage error and the synopsis to stderr. Returns
  // nullopt when the command should go on.
  std::optional<int> Parse(int argc, char** argv);
  std::string Help() const;

 private:
  struct Opt {
    std::string name;  // without "--"
    std::string metavar;
    std::string doc;
    bool* flag = nullptr;
    std::string* value = nullptr;
    std::vector<std::string>* values = nullptr;
  };
  const Opt* FindOpt(const std::string& name) const;
  int UsageError(const std::string& message) const;

  std::string command_, usage_, summary_, epilog_;
  std::vector<Opt> opts_;
  std::string pos_metavar_, pos_doc_;
  int pos_min_ = 0, pos_max_ = 0;
  std::vector<std::string>* positionals_ = nullptr;
};

// A parsed, overridden and validated graph. Not movable: the validated graph
// points into the config.
struct LoadedGraph {
  GraphConfig config;
  ValidatedGraph graph;
  LoadedGraph() = default;
  LoadedGraph(const LoadedGraph&) = delete;
  LoadedGraph& operator=(const LoadedGraph&) = delete;
};

// Loads the plugins a graph lists into the global registry. Each failure is
// a diagnostic at the line of its entry in `plugins:` (found by re-reading
// the file with yaml-cpp, since GraphConfig keeps no location for it).
void LoadGraphPlugins(const GraphConfig& config, Diagnostics* diags);

// Parse, apply `overrides` ("k=v"), load plugins, validate. Returns nullptr
// after printing every diagnostic to `err` ("file:line:col: error: ...").
// With `validate` false, stops after loading plugins (for `rir dot`).
std::unique_ptr<LoadedGraph> LoadGraph(
    const std::string& path, const std::vector<std::string>& overrides,
    bool validate, std::ostream& err);

// Loads every plugin library on the search path. Failures are returned one
// per library (the rest still load), as "path: message".
std::vector<std::string> LoadAllPlugins();

// Every librir_*.so on the plugin search path, first hit per plugin name,
// sorted by name: (name, absolute path).
std::vector<std::pair<std::string, std::string>> FindPluginLibraries();

// Human name of a payload key for output: "std.double (number)", or "*"
// as "any type".
std::string DescribeTypeKey(const std::string& key);

}  // namespace rir::cli
