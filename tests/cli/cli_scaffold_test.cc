// `rir new-plugin` end to end: scaffold a domain, add a second node to it,
// build both with the repo's CMake helpers against this build's runtime
// (tests/cli/scaffold_project), run their unit tests, load the plugin with
// `rir describe`, and run a graph through the new node.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/cli/cli_runner.h"

namespace rir::cli_test {
namespace {

namespace fs = std::filesystem;

bool Contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

class ScaffoldTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("rir_scaffold_test_");
    src_ = dir_ + "/src";
    domain_dir_ = src_ + "/plugins/scaffoldcheck";
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir_, ec);  // kept for a post-mortem
  }
  std::string dir_, src_, domain_dir_;
};

TEST_F(ScaffoldTest, RejectsBadNames) {
  for (const char* bad :
       {"nodomain", "Bad/Name", "ok/lowercase", "new/Name", "a/b/C"}) {
    RunResult r = RunRir({"new-plugin", bad, "--root", src_});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_TRUE(Contains(r.err, "DOMAIN/NAME")) << r.err;
  }
  EXPECT_FALSE(fs::exists(src_ + "/plugins"));
}

TEST_F(ScaffoldTest, ScaffoldBuildsPassesItsTestsAndRuns) {
  RunResult first =
      RunRir({"new-plugin", "scaffoldcheck/ScaleTicks", "--root", src_});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  for (const char* file :
       {"CMakeLists.txt", "README.md", "plugin.cc", "scaffoldcheck_nodes.h",
        "scale_ticks.cc", "scale_ticks_test.cc"}) {
    EXPECT_TRUE(fs::exists(domain_dir_ + "/" + file)) << file;
  }
  // The same node again: refused, nothing touched.
  const std::string plugin_before = ReadFileOrEmpty(domain_dir_ + "/plugin.cc");
  RunResult again =
      RunRir({"new-plugin", "scaffoldcheck/ScaleTicks", "--root", src_});
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_TRUE(Contains(again.err, "already exists")) << again.err;
  EXPECT_EQ(ReadFileOrEmpty(domain_dir_ + "/plugin.cc"), plugin_before);

  // A second node in the existing domain: additive edits only.
  RunResult second =
      RunRir({"new-plugin", "scaffoldcheck/OffsetTicks", "--root", src_});
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_FALSE(Contains(second.out, "TODO")) << second.out;
  const std::string plugin_cc = ReadFileOrEmpty(domain_dir_ + "/plugin.cc");
  EXPECT_TRUE(Contains(plugin_cc, "RegisterScaleTicks(registry)"));
  EXPECT_TRUE(Contains(plugin_cc, "RegisterOffsetTicks(registry)"));

  const std::string build = dir_ + "/build";
  RunResult configure = RunProgram(
      RIR_CLI_CMAKE,
      {"-S", RIR_CLI_SCAFFOLD_PROJECT, "-B", build, "-G", RIR_CLI_GENERATOR,
       std::string("-DCMAKE_MAKE_PROGRAM=") + RIR_CLI_MAKE_PROGRAM,
       std::string("-DCMAKE_BUILD_TYPE=") + RIR_CLI_BUILD_TYPE,
       std::string("-DHOST_BUILD=") + RIR_CLI_HOST_BUILD,
       "-DSCAFFOLD_ROOT=" + src_});
  ASSERT_EQ(configure.exit_code, 0) << configure.out << configure.err;
  // Two jobs: the machine's cores are shared with other builds.
  RunResult compile = RunProgram(RIR_CLI_CMAKE, {"--build", build, "-j", "2"});
  ASSERT_EQ(compile.exit_code, 0) << compile.out << compile.err;
  RunResult tests =
      RunProgram(RIR_CLI_CTEST, {"--test-dir", build, "--output-on-failure"});
  ASSERT_EQ(tests.exit_code, 0) << tests.out << tests.err;
  EXPECT_TRUE(Contains(tests.out, "100% tests passed, 0 tests failed out of 2"))
      << tests.out;

  // The host loads the library: its plain-C header matches this build.
  const std::string plugin_path =
      build + "/plugins:" + std::string(RIR_CLI_PLUGIN_DIR);
  RunResult describe = RunRir({"describe", "scaffoldcheck/OffsetTicks"},
                              {{"RIR_PLUGIN_PATH", plugin_path}});
  ASSERT_EQ(describe.exit_code, 0) << describe.err;
  EXPECT_TRUE(Contains(describe.out, "factor: double = 1")) << describe.out;

  // And the README's example graph runs as written.
  const std::string graph = dir_ + "/example.yaml";
  WriteFileOrDie(graph,
                 "graph: scaffold_example\nplugins: [core, scaffoldcheck]\n"
                 "args:\n  output: {default: out}\nnodes:\n"
                 "  - {name: clock, type: core/Ticks, outputs: {TICKS: t},"
                 " params: {count: 4}}\n"
                 "  - {name: scaled, type: scaffoldcheck/ScaleTicks,"
                 " inputs: {IN: t}, outputs: {OUT: v},"
                 " params: {factor: 0.5, offset: 1}}\n"
                 "  - {name: write, type: core/WriteText, inputs: {VALUES: v},"
                 " params: {path: \"${output}/values.txt\"}}\n");
  RunResult run = RunRir({"run", graph, "--set", "output=" + dir_ + "/out"},
                         {{"RIR_PLUGIN_PATH", plugin_path}});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(ReadFileOrEmpty(dir_ + "/out/values.txt"), "1\n1.5\n2\n2.5\n");
}

}  // namespace
}  // namespace rir::cli_test
