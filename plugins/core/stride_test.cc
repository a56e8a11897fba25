// core/Stride through NodeRunner: which ticks survive, payloads unchanged,
// any payload type, and parameter errors.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"

namespace rir {
namespace {

class StrideTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("core", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }

  static std::vector<int64_t> KeptTicks(const NodeRunner& runner) {
    std::vector<int64_t> ticks;
    for (const Packet& p : runner.Outputs("OUT")) ticks.push_back(p.tick());
    return ticks;
  }
};

TEST_F(StrideTest, KeepsEveryKthTickWithinRange) {
  NodeRunner runner(R"(
    type: core/Stride
    params: {every: 3, first: 2, last: 10}
  )");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  std::vector<Packet> inputs;
  for (int64_t t = 0; t < 15; ++t) {
    inputs.push_back(Packet::Make<int64_t>(100 + t, t, t / 30.0));
    runner.AddInput("IN", inputs.back());
  }
  Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  EXPECT_EQ(KeptTicks(runner), (std::vector<int64_t>{2, 5, 8}));
  // Packets are passed on, not copied: same payload, tick and timestamp.
  const Packet& kept = runner.Outputs("OUT")[1];
  EXPECT_EQ(kept.raw().get(), inputs[5].raw().get());
  EXPECT_DOUBLE_EQ(kept.timestamp_s(), 5 / 30.0);
  EXPECT_EQ(*kept.Get<int64_t>().value(), 105);
}

TEST_F(StrideTest, DefaultsKeepEverythingOfAnyType) {
  NodeRunner runner("type: core/Stride\n");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  for (int64_t t = 0; t < 4; ++t) {
    runner.AddInput(
        "IN", Packet::Make<std::string>("frame" + std::to_string(t), t, 0.0));
  }
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(KeptTicks(runner), (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(runner.Outputs("OUT")[2].type_key(), "std.string");
  EXPECT_EQ(*runner.Outputs("OUT")[2].Get<std::string>().value(), "frame2");
}

TEST_F(StrideTest, GapsInTheInputDoNotShiftThePhase) {
  // The decision depends on the tick index, not on the packet count.
  NodeRunner runner("type: core/Stride\nparams: {every: 2}\n");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  for (int64_t t : {1, 2, 3, 6, 7, 8}) {
    runner.AddInput("IN", Packet::Make<double>(0.5 * t, t, 0.0));
  }
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(KeptTicks(runner), (std::vector<int64_t>{2, 6, 8}));
}

TEST_F(StrideTest, LastBeforeFirstFailsInOpen) {
  NodeRunner runner("type: core/Stride\nparams: {first: 5, last: 3}\n");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.AddInput("IN", Packet::Make<int64_t>(0, 0, 0.0));
  Status run = runner.Run();
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(run.ToString().find("last = 3"), std::string::npos) << run;
  EXPECT_TRUE(runner.Outputs("OUT").empty());
}

TEST_F(StrideTest, ZeroStrideIsRejectedNamingTheParameter) {
  NodeRunner runner("type: core/Stride\nparams: {every: 0}\n");
  ASSERT_FALSE(runner.status().ok());
  EXPECT_NE(runner.status().ToString().find("every"), std::string::npos)
      << runner.status();
}

}  // namespace
}  // namespace rir
