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

// Every output the run will write, checked before any node runs
// (output_check.h): the writer nodes' output params, the graph's `output`
// folder, the report and the trace.
Status CheckOutputs(const LoadedGraph& loaded, const std::string& report_path,
                    const std::string& trace_path) {
  std::vector<OutputPath> outputs = GraphOutputPaths(loaded.graph);
  outputs.push_back({"graph arg output", OutputFolder(loaded.config), true});
  outputs.push_back({"the run report", report_path, false});
  outputs.push_back({"--trace", trace_path, false});
  return CheckOutputPaths(outputs);
}

}  // namespace

int CmdRun(int argc, char** argv) {
  std::vector<std::string> graph_files, sets;
  std::string threads_text, report_flag, trace_path;
  bool no_report = false;
  ArgParser parser(
      "run",
      "run GRAPH [--set k=v]... [--threads N] [--report FILE] "
      "[--trace FILE]",
      "Parses GRAPH, applies the --set overrides, loads the plugins it lists,\n"
      "validates it (every error is printed; exit 2), checks that every\n"
      "output it names can be written (exit 2 otherwise) and runs it. At the "
      "end\n"
      "it prints a per-node timing table and writes the run report (JSON).\n"
      "A failed run prints its status, still writes the report, and exits 1.");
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

  const std::string report_path =
      ReportPath(loaded->config, report_flag, no_report);
  const Status writable = CheckOutputs(*loaded, report_path, trace_path);
  if (!writable.ok()) {
    std::cerr << "rir run: " << graph_files[0]
              << ": an output cannot be written; nothing was run:\n"
              << writable.message() << "\n";
    return kExitUsage;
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
