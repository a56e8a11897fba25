// The core nodes together in a real graph run by the scheduler: Ticks ->
// Stride -> CountPackets -> WriteText, at several thread counts. Checks the
// "*" ports pass the payload type through and the files are complete.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/runtime/graph.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/runtime/scheduler.h"

namespace rir {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

const NodeStats* FindStats(const RunReport& report, const std::string& name) {
  for (const NodeStats& stats : report.nodes) {
    if (stats.name == name) return &stats;
  }
  return nullptr;
}

constexpr char kGraph[] = R"(
graph: core_pipeline
description: Every 7th of 100 ticks, counted and written.
plugins: [core]
args:
  output: {default: out, doc: "result folder"}
nodes:
  - name: clock
    type: core/Ticks
    outputs: {TICKS: ticks}
    params: {count: 100, rate_hz: 10}
  - name: every7
    type: core/Stride
    inputs: {IN: ticks}
    outputs: {OUT: kept}
    params: {every: 7}
  - name: count
    type: core/CountPackets
    inputs: {IN: kept}
    outputs: {COUNT: kept_count}
  - name: write_kept
    type: core/WriteText
    inputs: {VALUES: kept}
    params: {path: "${output}/kept.txt", with_tick: true}
  - name: write_count
    type: core/WriteText
    inputs: {VALUE: kept_count}
    params: {path: "${output}/count.txt"}
)";

class CoreGraphTest : public testing::TestWithParam<int> {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("core", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("rir_core_graph_" + std::to_string(::getpid()) + "_" +
            std::to_string(GetParam()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_P(CoreGraphTest, StrideCountAndWriteAtAnyThreadCount) {
  Diagnostics diags;
  GraphConfig config = ParseGraphString(kGraph, "core_pipeline.yaml", &diags);
  ApplyOverrides({"output=" + dir_.string()}, &config, &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();
  ValidatedGraph graph = ValidateGraph(config, NodeRegistry::Global(), &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();

  RunOptions options;
  options.threads = GetParam();
  RunReport report;
  Status status = RunGraph(graph, options, &report);
  ASSERT_TRUE(status.ok()) << status;

  // Ticks 0, 7, ..., 98: 15 of them, in tick order whatever the threads.
  std::string expected_kept;
  for (int t = 0; t < 100; t += 7) {
    expected_kept += std::to_string(t) + " " + std::to_string(t) + "\n";
  }
  EXPECT_EQ(ReadFile(dir_ / "kept.txt"), expected_kept);
  EXPECT_EQ(ReadFile(dir_ / "count.txt"), "15\n");

  const NodeStats* count = FindStats(report, "count");
  ASSERT_NE(count, nullptr);
  EXPECT_DOUBLE_EQ(count->counters.at("packets"), 15.0);
  const NodeStats* writer = FindStats(report, "write_kept");
  ASSERT_NE(writer, nullptr);
  EXPECT_DOUBLE_EQ(writer->counters.at("lines"), 15.0);
}

INSTANTIATE_TEST_SUITE_P(Threads, CoreGraphTest, testing::Values(1, 2, 4));

TEST(CorePluginTest, RegistersItsFourNodeTypesFromItsLibrary) {
  StatusOr<const PluginInfo*> info =
      PluginLoader::Global().Load("core", NodeRegistry::Global());
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ((*info)->name, "core");
  EXPECT_EQ((*info)->node_types,
            (std::vector<std::string>{"core/CountPackets", "core/Stride",
                                      "core/Ticks", "core/WriteText"}));
  for (const std::string& type : (*info)->node_types) {
    EXPECT_EQ(NodeRegistry::Global().Find(type)->library, (*info)->path);
  }
}

}  // namespace
}  // namespace rir
