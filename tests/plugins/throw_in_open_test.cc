// A plugin node that throws in Open: the scheduler must turn the exception
// into a kInternal status naming the node and the call, fill the run
// report, and not crash — with one worker thread and with several.

#include <gtest/gtest.h>

#include <string>

#include "engine/runtime/graph.h"
#include "engine/runtime/plugin_loader.h"
#include "engine/runtime/scheduler.h"

namespace rir {
namespace {

constexpr char kGraph[] = R"(
graph: throw_in_open
description: A source that throws in Open, feeding a normal node.
nodes:
  - name: exploding
    type: fixture/ThrowInOpen
    outputs: {OUT: numbers}
  - name: doubled
    type: fixture/Twice
    inputs: {IN: numbers}
    outputs: {OUT: doubled}
)";

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

class ThrowInOpenTest : public testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    const std::string dir = RIR_FIXTURE_PLUGIN_DIR;
    for (const char* name : {"good", "throw_open"}) {
      StatusOr<const PluginInfo*> info = PluginLoader::Global().Load(
          dir + "/librir_fixture_" + name + ".so", registry_);
      ASSERT_TRUE(info.ok()) << info.status();
    }
  }
  NodeRegistry registry_;
};

TEST_P(ThrowInOpenTest, ExceptionBecomesStatusNamingNodeAndCall) {
  Diagnostics diags;
  GraphConfig config = ParseGraphString(kGraph, "throw_in_open.yaml", &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();
  ValidatedGraph graph = ValidateGraph(config, registry_, &diags);
  ASSERT_TRUE(diags.empty()) << diags.ToString();

  RunOptions options;
  options.threads = GetParam();
  RunReport report;
  Status status = RunGraph(graph, options, &report);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kInternal) << status;
  const std::string message = status.ToString();
  EXPECT_TRUE(Contains(message, "exploding")) << message;
  EXPECT_TRUE(Contains(message, "Open")) << message;
  EXPECT_TRUE(Contains(message, "fixture: device unplugged")) << message;
  // A failed run still fills its report.
  EXPECT_NE(report.status, "ok");
  EXPECT_NE(report.status, "not run");
}

INSTANTIATE_TEST_SUITE_P(Threads, ThrowInOpenTest, testing::Values(1, 2, 4));

}  // namespace
}  // namespace rir
