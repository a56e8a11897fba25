// Exit codes, --help, and the output of every `rir` subcommand, run as a
// child process on the demo graph and on small graphs written here.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/runtime/plugin_abi.h"
#include "tests/cli/cli_runner.h"

namespace rir::cli_test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kDemo =
    std::string(RIR_SOURCE_DIR) + "/graphs/engine_demo.yaml";

bool Contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = MakeTempDir("rir_cli_test_"); }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string dir_;
};

TEST_F(CliTest, TopLevelUsageAndUnknownCommand) {
  RunResult help = RunRir({"--help"});
  EXPECT_EQ(help.exit_code, 0) << help.err;
  for (const char* cmd : {"run", "validate", "plugins", "describe", "schema",
                          "dot", "new-plugin", "info", "convert", "sim"}) {
    EXPECT_TRUE(Contains(help.out, std::string("  ") + cmd)) << cmd;
  }
  EXPECT_EQ(RunRir({}).exit_code, 2);
  RunResult bogus = RunRir({"bogus"});
  EXPECT_EQ(bogus.exit_code, 2);
  EXPECT_TRUE(Contains(bogus.err, "unknown command 'bogus'")) << bogus.err;
}

TEST_F(CliTest, EverySubcommandHasHelpAndRejectsUnknownOptions) {
  for (const char* cmd : {"run", "validate", "plugins", "describe", "schema",
                          "dot", "new-plugin"}) {
    RunResult help = RunRir({cmd, "--help"});
    EXPECT_EQ(help.exit_code, 0) << cmd << ": " << help.err;
    EXPECT_TRUE(Contains(help.out, std::string("usage: rir ") + cmd))
        << help.out;
    RunResult bad = RunRir({cmd, "--no-such-option"});
    EXPECT_EQ(bad.exit_code, 2) << cmd;
    EXPECT_TRUE(Contains(bad.err, "unknown option --no-such-option"))
        << bad.err;
  }
  EXPECT_EQ(RunRir({"run"}).exit_code, 2);       // missing GRAPH
  EXPECT_EQ(RunRir({"describe"}).exit_code, 2);  // missing TYPE
  RunResult threads = RunRir({"run", kDemo, "--threads", "zero"});
  EXPECT_EQ(threads.exit_code, 2);
  EXPECT_TRUE(Contains(threads.err, "--threads zero")) << threads.err;
}

TEST_F(CliTest, ValidateReportsEveryErrorWithFileAndLine) {
  const std::string bad = dir_ + "/bad.yaml";
  WriteFileOrDie(bad,
                 "graph: bad\n"
                 "plugins: [core]\n"
                 "nodes:\n"
                 "  - name: clock\n"
                 "    type: core/Ticks\n"
                 "    outputs: {TICKS: ticks}\n"
                 "    params: {count: -5}\n"
                 "  - name: typo\n"
                 "    type: core/Strid\n"
                 "    inputs: {IN: ticks}\n");
  RunResult r = RunRir({"validate", bad});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_TRUE(Contains(r.err, bad + ":7:")) << r.err;  // count: -5
  EXPECT_TRUE(Contains(r.err, "count")) << r.err;
  EXPECT_TRUE(Contains(r.err, bad + ":9:")) << r.err;    // unknown type
  EXPECT_TRUE(Contains(r.err, "core/Stride")) << r.err;  // closest name

  RunResult ok = RunRir({"validate", kDemo});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  // One bad graph among good ones still fails the command.
  EXPECT_EQ(RunRir({"validate", kDemo, bad}).exit_code, 2);
  RunResult missing = RunRir({"validate", dir_ + "/none.yaml"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(Contains(missing.err, "none.yaml")) << missing.err;
  RunResult bad_set = RunRir({"validate", kDemo, "--set", "nosuchnode.x=1"});
  EXPECT_EQ(bad_set.exit_code, 2);
  EXPECT_TRUE(Contains(bad_set.err, "nosuchnode")) << bad_set.err;
}

// The writers of engine_demo write at the end of the run; an output they
// cannot write is found before the first tick. A path under a regular file
// cannot be created by anyone, root included (tests may run as root, whom
// permission bits do not stop), and neither can a file in /proc.
TEST_F(CliTest, RunRefusesAnUnwritableOutputBeforeComputing) {
  WriteFileOrDie(dir_ + "/file", "not a folder\n");
  const std::string out = dir_ + "/file/sub";
  // Millions of ticks: computing them takes far longer than the second the
  // check may take.
  const auto start = std::chrono::steady_clock::now();
  const RunResult r = RunRir({"run", kDemo, "--set", "output=" + out, "--set",
                              "ticks=3000000", "--threads", "1"});
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_LT(elapsed_s, 1.0);
  EXPECT_TRUE(Contains(r.err, "an output cannot be written; nothing was run"))
      << r.err;
  EXPECT_TRUE(Contains(r.err, "node 'write_kept' param path: " + out +
                                  "/kept_ticks.txt: cannot write this file: " +
                                  dir_ + "/file is a file, not a folder"))
      << r.err;
  EXPECT_TRUE(Contains(
      r.err, "node 'write_count' param path: " + out + "/kept_count.txt"))
      << r.err;
  EXPECT_TRUE(Contains(r.err, "graph arg output: " + out)) << r.err;
  // No timing table, no report: nothing ran.
  EXPECT_EQ(r.out, "");

  const RunResult proc =
      RunRir({"run", kDemo, "--set", "output=/proc/rir_forbidden", "--set",
              "ticks=3000000", "--threads", "1"});
  EXPECT_EQ(proc.exit_code, 2) << proc.out;
  EXPECT_TRUE(Contains(proc.err,
                       "node 'write_kept' param path: "
                       "/proc/rir_forbidden/kept_ticks.txt: cannot write this "
                       "file: cannot create files in /proc: "))
      << proc.err;
  EXPECT_EQ(proc.out, "");
}

TEST_F(CliTest, RunDemoGraphWritesOutputsAndReport) {
  const std::string out = dir_ + "/demo";
  const std::string trace = dir_ + "/trace.json";
  RunResult r = RunRir({"run", kDemo, "--set", "output=" + out, "--set",
                        "ticks=95", "--threads", "2", "--trace", trace});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "subsample")) << r.out;  // timing table
  // Default report location: OUTPUT/run_report.json.
  const std::string report_text = ReadFileOrEmpty(out + "/run_report.json");
  ASSERT_FALSE(report_text.empty());
  const json report = json::parse(report_text);
  EXPECT_EQ(report["status"], "ok");
  bool saw_count_kept = false;
  for (const json& node : report["nodes"]) {
    if (node["name"] == "count_kept") {
      saw_count_kept = true;
      EXPECT_EQ(node["counters"]["packets"], 10);  // ticks 0, 10, ..., 90
    }
  }
  EXPECT_TRUE(saw_count_kept) << report_text;
  std::string expected;
  for (int tick = 0; tick < 95; tick += 10) {
    expected += std::to_string(tick) + " " + std::to_string(tick) + "\n";
  }
  EXPECT_EQ(ReadFileOrEmpty(out + "/kept_ticks.txt"), expected);
  // A collector's side value, written by a writer after the streams ended.
  EXPECT_EQ(ReadFileOrEmpty(out + "/kept_count.txt"), "10\n");
  EXPECT_NO_THROW(json::parse(ReadFileOrEmpty(trace))) << trace;

  // --report overrides the location.
  const std::string report_path = dir_ + "/elsewhere/report.json";
  RunResult r2 =
      RunRir({"run", kDemo, "--set", "output=" + out, "--report", report_path});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_EQ(json::parse(ReadFileOrEmpty(report_path))["status"], "ok");
}

TEST_F(CliTest, FailedRunExitsOneAndStillWritesReport) {
  const std::string out = dir_ + "/failed";
  // Stride refuses last < first when it opens.
  RunResult r = RunRir({"run", kDemo, "--set", "output=" + out, "--set",
                        "subsample.first=50", "--set", "subsample.last=10"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(Contains(r.err, "run failed")) << r.err;
  EXPECT_TRUE(Contains(r.err, "last")) << r.err;
  const std::string report_text = ReadFileOrEmpty(out + "/run_report.json");
  ASSERT_FALSE(report_text.empty());
  EXPECT_NE(json::parse(report_text)["status"], "ok");
}

TEST_F(CliTest, DotDrawsStreamsSolidAndSideValuesDashed) {
  RunResult demo = RunRir({"dot", kDemo});
  ASSERT_EQ(demo.exit_code, 0) << demo.err;
  EXPECT_EQ(demo.out.rfind("digraph \"engine_demo\" {", 0), 0u) << demo.out;
  EXPECT_TRUE(Contains(demo.out, "\"clock\" [label=\"clock\\ncore/Ticks\"]"))
      << demo.out;
  EXPECT_TRUE(
      Contains(demo.out, "\"clock\" -> \"subsample\" [label=\"ticks\"];"))
      << demo.out;

  const std::string side = dir_ + "/side.yaml";
  WriteFileOrDie(side,
                 "graph: side\nplugins: [core]\nnodes:\n"
                 "  - {name: clock, type: core/Ticks, outputs: {TICKS: t}}\n"
                 "  - {name: count, type: core/CountPackets, inputs: {IN: t},"
                 " outputs: {COUNT: n}}\n"
                 "  - {name: write, type: core/WriteText, inputs: {VALUE: n},"
                 " params: {path: x.txt}}\n");
  RunResult r = RunRir({"dot", side});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(
      Contains(r.out, "\"count\" -> \"write\" [label=\"n\", style=dashed];"))
      << r.out;
  EXPECT_TRUE(Contains(r.out, "\"clock\" -> \"count\" [label=\"t\"];"))
      << r.out;
}

TEST_F(CliTest, DescribeAndPlugins) {
  RunResult d = RunRir({"describe", "core/Ticks"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  for (const char* what :
       {"core/Ticks", "source", "serial", "TICKS", "std.int64",
        "count: int = 10", ">= 0", "[ticks]", "rate_hz: double"}) {
    EXPECT_TRUE(Contains(d.out, what)) << what << " in\n" << d.out;
  }
  EXPECT_FALSE(Contains(d.out, "cacheable")) << d.out;
  // A cacheable node says so, with the version its cache keys carry.
  RunResult sfm = RunRir({"describe", "sfm/PanoramicSfm"});
  ASSERT_EQ(sfm.exit_code, 0) << sfm.err;
  EXPECT_TRUE(Contains(sfm.out, "[collector, serial, version 1, cacheable]"))
      << sfm.out;
  RunResult md = RunRir({"describe", "core/Stride", "--markdown"});
  ASSERT_EQ(md.exit_code, 0) << md.err;
  EXPECT_TRUE(Contains(md.out, "| `every` | int | `1` | value >= 1 | ticks |"))
      << md.out;
  RunResult typo = RunRir({"describe", "core/Tiks"});
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_TRUE(Contains(typo.err, "did you mean core/Ticks")) << typo.err;

  RunResult p = RunRir({"plugins"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_TRUE(Contains(p.out, "librir_core.so")) << p.out;
  EXPECT_TRUE(Contains(p.out, "core/WriteText")) << p.out;
  EXPECT_TRUE(Contains(
      p.out, "abi " + std::to_string(RIR_PLUGIN_ABI_VERSION) + ", engine"))
      << p.out;
}

TEST_F(CliTest, ReadmeNodeTablesAreCurrent) {
  // The node tables of the plugin READMEs are `rir describe` output; when a
  // contract changes this fails and prints the command that regenerates
  // them.
  const std::string src = RIR_SOURCE_DIR;
  RunResult r =
      RunRir({"describe", "--check-readme", src + "/plugins/core/README.md",
              src + "/plugins/sfm/README.md", src + "/plugins/sim/README.md",
              src + "/plugins/sources/README.md",
              src + "/plugins/evaluation/README.md",
              src + "/plugins/annotation/README.md",
              src + "/plugins/place/README.md",
              src + "/plugins/objects/README.md",
              src + "/plugins/background/README.md"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(CliTest, DescribeUpdateReadmeRewritesOnlyStaleTables) {
  const std::string readme = dir_ + "/README.md";
  const std::string head =
      "# x\n\nprose stays\n<!-- rir describe core/Ticks -->\n";
  WriteFileOrDie(readme,
                 head + "| old | table |\n<!-- end rir describe -->\ntail\n");
  RunResult stale = RunRir({"describe", "--check-readme", readme});
  EXPECT_EQ(stale.exit_code, 1);
  EXPECT_TRUE(Contains(stale.err, readme + ": core/Ticks")) << stale.err;
  EXPECT_TRUE(Contains(stale.err, "rir describe --update-readme " + readme))
      << stale.err;
  ASSERT_EQ(RunRir({"describe", "--update-readme", readme}).exit_code, 0);
  const std::string text = ReadFileOrEmpty(readme);
  EXPECT_EQ(text.rfind(head, 0), 0u) << text;
  EXPECT_TRUE(Contains(text, "| `count` | int | `10` | value >= 0 | ticks |"))
      << text;
  EXPECT_FALSE(Contains(text, "| old | table |")) << text;
  EXPECT_TRUE(Contains(text, "<!-- end rir describe -->\ntail\n")) << text;
  EXPECT_EQ(RunRir({"describe", "--check-readme", readme}).exit_code, 0);

  WriteFileOrDie(readme, "a\n<!-- rir describe core/Ticks -->\nno end\n");
  RunResult open = RunRir({"describe", "--check-readme", readme});
  EXPECT_EQ(open.exit_code, 2);
  EXPECT_TRUE(Contains(open.err, readme + ":2: the block of core/Ticks has no"))
      << open.err;
  WriteFileOrDie(readme, "<!-- rir describe core/Tiks -->\n");
  RunResult typo = RunRir({"describe", "--check-readme", readme});
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_TRUE(Contains(typo.err, readme + ":1: unknown node type 'core/Tiks'"))
      << typo.err;
}

TEST_F(CliTest, SchemaCheckPassesOnCommittedSchemas) {
  RunResult r = RunRir({"schema", "--check"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(CliTest, SchemaGenerationIsDeterministicAndCheckFindsStaleFiles) {
  const std::string out = dir_ + "/schemas";
  ASSERT_EQ(RunRir({"schema", "--out", out}).exit_code, 0);
  const std::string graph_schema = ReadFileOrEmpty(out + "/graph.schema.json");
  const json graph = json::parse(graph_schema);
  EXPECT_EQ(graph["$schema"], "https://json-schema.org/draft/2020-12/schema");
  const json ticks =
      json::parse(ReadFileOrEmpty(out + "/nodes/core/Ticks.schema.json"));
  const json count = ticks["properties"]["params"]["properties"]["count"];
  EXPECT_EQ(count["default"], 10);
  EXPECT_EQ(count["anyOf"][0]["type"], "integer");
  EXPECT_EQ(count["anyOf"][0]["minimum"], 0);
  EXPECT_EQ(RunRir({"schema", "--check", "--out", out}).exit_code, 0);

  // A second run rewrites nothing: byte-identical output.
  RunResult again = RunRir({"schema", "--out", out});
  EXPECT_TRUE(Contains(again.out, "(0 written, 0 removed)")) << again.out;
  EXPECT_EQ(ReadFileOrEmpty(out + "/graph.schema.json"), graph_schema);

  WriteFileOrDie(out + "/nodes/core/Ticks.schema.json", "{}\n");
  WriteFileOrDie(out + "/nodes/gone/Old.schema.json", "{}\n");
  RunResult stale = RunRir({"schema", "--check", "--out", out});
  EXPECT_EQ(stale.exit_code, 1);
  EXPECT_TRUE(Contains(stale.err, "Ticks.schema.json (differs)")) << stale.err;
  EXPECT_TRUE(Contains(stale.err, "Old.schema.json")) << stale.err;
  ASSERT_EQ(RunRir({"schema", "--out", out}).exit_code, 0);
  EXPECT_FALSE(fs::exists(out + "/nodes/gone/Old.schema.json"));
  EXPECT_EQ(RunRir({"schema", "--check", "--out", out}).exit_code, 0);
}

}  // namespace
}  // namespace rir::cli_test
