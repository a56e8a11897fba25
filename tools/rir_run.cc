// rir run: parse, override, load plugins, validate, run, report.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "engine/runtime/output_check.h"
#include "engine/runtime/report.h"
#include "engine/runtime/scheduler.h"
#include "tools/cli_util.h"
#include "tools/commands.h"

namespace rir::cli {
namespace {

constexpr char kReportFileName[] = "run_report.json";
constexpr char kCacheSuffix[] = ".rir-cache";

// --threads must be a whole number >= 1; 0 and garbage are usage errors so
// that a typo never silently means "all cores".
bool ParseThreads(const std::string& text, int* threads) {
  if (text.empty()) return true;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || value < 1 || value > 1024) {
    return false;
  }
  *threads = static_cast<int>(value);
  return true;
}

// The report goes where --report says; otherwise into the graph's `output`
// folder when it has a non-empty `output` arg (design §5); otherwise nowhere.
// A relative default resolves against the graph file's folder, a relative
// --set value against the current directory: the same rule as kPath params.
std::string OutputFolder(const GraphConfig& config) {
  namespace fs = std::filesystem;
  auto it = config.args.find("output");
  if (it == config.args.end() || it->second.value.empty()) return "";
  fs::path output(it->second.value);
  if (output.is_relative() && !it->second.from_command_line &&
      !config.file.empty()) {
    output = fs::path(config.file).parent_path() / output;
  }
  return output.lexically_normal().string();
}

std::string ReportPath(const GraphConfig& config, const std::string& flag,
                       bool no_report) {
  if (no_report) return "";
  if (!flag.empty()) return flag;
  const std::string output = OutputFolder(config);
  if (output.empty()) return "";
  return (std::filesystem::path(output) / kReportFileName).string();
}

// The run cache (engine/runtime/run_cache.h): --cache DIR, else OUTPUT +
// ".rir-cache" beside the graph's `output` folder, else none. Beside, not
// inside: the output folder holds exactly what the writers make (a place
// directory lists its files), and deleting OUTPUT and OUTPUT.rir-cache
// together is plain. A run records its cacheable nodes' side values there;
// --resume and --cache also reuse them.
std::string CacheFolder(const GraphConfig& config, const std::string& flag) {
  if (!flag.empty()) return flag;
  std::string output = OutputFolder(config);
  while (output.size() > 1 && output.back() == '/') output.pop_back();
  return output.empty() ? "" : output + kCacheSuffix;
}

// Every output the run will write, checked before any node runs
// (output_check.h): the writer nodes' output params, the graph's `output`
// folder, the report, the trace and the run cache.
Status CheckOutputs(const LoadedGraph& loaded, const std::string& report_path,
                    const std::string& trace_path,
                    const std::string& cache_dir) {
  std::vector<OutputPath> outputs = GraphOutputPaths(loaded.graph);
  outputs.push_back({"graph arg output", OutputFolder(loaded.config), true});
  outputs.push_back({"the run report", report_path, false});
  outputs.push_back({"--trace", trace_path, false});
  outputs.push_back({"the run cache", cache_dir, true});
  return CheckOutputPaths(outputs);
}

}  // namespace

int CmdRun(int argc, char** argv) {
  std::vector<std::string> graph_files, sets;
  std::string threads_text, report_flag, trace_path, cache_flag;
  bool no_report = false, resume = false, no_cache = false;
  ArgParser parser(
      "run",
      "run GRAPH [--set k=v]... [--threads N] [--report FILE] "
      "[--trace FILE] [--resume | --cache DIR | --no-cache]",
      "Parses GRAPH, applies the --set overrides, loads the plugins it lists,\n"
      "validates it (every error is printed; exit 2), checks that every\n"
      "output it names can be written (exit 2 otherwise) and runs it. At the "
      "end\n"
      "it prints a per-node timing table and writes the run report (JSON).\n"
      "A failed run prints its status, still writes the report, and exits 1.\n"
      "\n"
      "Run cache: the side values of cacheable nodes (SfM, view selection,\n"
      "annotation, association) are stored in OUTPUT.rir-cache beside the\n"
      "graph's `output` folder, keyed by a hash of the node's type, version,\n"
      "params, input files and everything upstream. With --resume (or\n"
      "--cache DIR) a rerun reuses them: a node whose values are stored and\n"
      "whose streams nothing needs does not run, nor does what only it\n"
      "needed; writers always run. Each node's decision (computed, reused,\n"
      "skipped) is printed once and kept in the run report. A killed run\n"
      "leaves only whole entries, so --resume continues it to the same\n"
      "bytes.");
  parser.Positionals("GRAPH", 1, 1, &graph_files, "the graph file (YAML)");
  parser.Repeated("set", "k=v", &sets,
                  "set graph arg k (no dot) or node parameter node.param");
  parser.Option("threads", "N", &threads_text,
                "worker threads (default: number of cores)");
  parser.Option("report", "FILE", &report_flag,
                "write the run report here (default: OUTPUT/" +
                    std::string(kReportFileName) +
                    " when the graph has an `output` arg, else none)");
  parser.Flag("no-report", &no_report, "write no run report");
  parser.Option("trace", "FILE", &trace_path,
                "write a Chrome trace (open in chrome://tracing or Perfetto)");
  parser.Flag("resume", &resume,
              "reuse the side values stored in OUTPUT" +
                  std::string(kCacheSuffix) + " by an earlier run");
  parser.Option("cache", "DIR", &cache_flag,
                "store and reuse side values in DIR (implies --resume)");
  parser.Flag("no-cache", &no_cache,
              "store nothing and reuse nothing (every node runs)");
  parser.Epilog(
      "example:\n  rir run graphs/engine_demo.yaml --set output=/tmp/demo "
      "--set ticks=100\n\nA progress line is shown when stdout is a "
      "terminal.");
  if (auto code = parser.Parse(argc, argv)) return *code;

  RunOptions options;
  if (!ParseThreads(threads_text, &options.threads)) {
    std::cerr << "rir run: --threads " << threads_text
              << " is not a whole number in [1, 1024]\n";
    return kExitUsage;
  }
  options.trace_path = trace_path;
  options.progress = isatty(STDOUT_FILENO) != 0;

  std::unique_ptr<LoadedGraph> loaded =
      LoadGraph(graph_files[0], sets, /*validate=*/true, std::cerr);
  if (!loaded) return kExitUsage;

  if (no_cache && (resume || !cache_flag.empty())) {
    std::cerr << "rir run: --no-cache cannot go with --resume or --cache\n";
    return kExitUsage;
  }
  if (!no_cache) {
    options.cache.dir = CacheFolder(loaded->config, cache_flag);
    options.cache.reuse = resume || !cache_flag.empty();
    options.cache.log = stderr;
  }
  if (resume && options.cache.dir.empty()) {
    std::cerr << "rir run: --resume: " << graph_files[0]
              << " has no `output` arg to put the cache beside; give "
                 "--cache DIR\n";
    return kExitUsage;
  }

  const std::string report_path =
      ReportPath(loaded->config, report_flag, no_report);
  const Status writable =
      CheckOutputs(*loaded, report_path, trace_path, options.cache.dir);
  if (!writable.ok()) {
    std::cerr << "rir run: " << graph_files[0]
              << ": an output cannot be written; nothing was run:\n"
              << writable.message() << "\n";
    return kExitUsage;
  }

  if (options.cache.reuse) {
    // What a killed run was writing when it died: never renamed into
    // place, so no reader trusts it, but it must not stay either.
    std::vector<OutputPath> outputs = GraphOutputPaths(loaded->graph);
    outputs.push_back({"", OutputFolder(loaded->config), true});
    outputs.push_back({"", options.cache.dir, true});
    int64_t removed = 0;
    for (const OutputPath& out : outputs) {
      removed += RemoveDeadTempFiles(out.path, out.folder);
    }
    if (removed > 0) {
      std::cerr << "rir run: removed " << removed
                << " temp file(s) of a killed run\n";
    }
  }

  RunReport report;
  const Status status = RunGraph(loaded->graph, options, &report);
  // The scheduler owns the timing fields; fill in what describes the run
  // configuration if it left it empty, so every report is self-contained.
  if (report.graph_file.empty()) report.graph_file = loaded->config.file;
  if (report.graph_name.empty()) report.graph_name = loaded->config.name;
  if (report.args.empty()) {
    for (const auto& [name, arg] : loaded->config.args) {
      report.args[name] = arg.value;
    }
  }
  if (report.params.empty()) report.params = loaded->graph.ResolvedParams();

  const std::string table = report.TimingTable();
  std::cout << table;
  if (!table.empty() && table.back() != '\n') std::cout << "\n";
  int code = kExitOk;
  if (!status.ok()) {
    std::cerr << "rir run: " << graph_files[0] << ": run failed: " << status
              << "\n";
    code = kExitRunFailed;
  }
  if (!report_path.empty()) {
    const Status written = report.WriteJson(report_path);
    if (!written.ok()) {
      std::cerr << "rir run: cannot write the run report: " << written << "\n";
      code = kExitRunFailed;
    } else {
      std::cout << "report: " << report_path << "\n";
    }
  }
  if (!trace_path.empty() && code == kExitOk) {
    std::cout << "trace: " << trace_path << "\n";
  }
  return code;
}

}  // namespace rir::cli
