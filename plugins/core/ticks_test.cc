// core/Ticks through NodeRunner: tick values, timestamps, parameter checks.

#include <gtest/gtest.h>

#include <cstdint>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"

namespace rir {
namespace {

class TicksTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("core", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
};

TEST_F(TicksTest, EmitsTickIndicesWithRateTimestamps) {
  NodeRunner runner(R"(
    type: core/Ticks
    params: {count: 5, rate_hz: 10, start_s: 2.0}
  )");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  const std::vector<Packet>& out = runner.Outputs("TICKS");
  ASSERT_EQ(out.size(), 5u);
  for (int64_t i = 0; i < 5; ++i) {
    EXPECT_EQ(out[i].tick(), i);
    EXPECT_EQ(*out[i].Get<int64_t>().value(), i);
    EXPECT_DOUBLE_EQ(out[i].timestamp_s(), 2.0 + 0.1 * i);
  }
}

TEST_F(TicksTest, TimestampsDoNotDriftOverLongRuns) {
  NodeRunner runner(R"(
    type: core/Ticks
    params: {count: 100000, rate_hz: 30}
  )");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  ASSERT_TRUE(runner.Run().ok());
  const std::vector<Packet>& out = runner.Outputs("TICKS");
  ASSERT_EQ(out.size(), 100000u);
  EXPECT_DOUBLE_EQ(out.back().timestamp_s(), 99999.0 / 30.0);
}

TEST_F(TicksTest, ZeroCountEmitsNothing) {
  NodeRunner runner("type: core/Ticks\nparams: {count: 0}\n");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_TRUE(runner.Outputs("TICKS").empty());
}

TEST_F(TicksTest, DefaultsEmitTenTicksAtThirtyHertz) {
  NodeRunner runner("type: core/Ticks\n");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  ASSERT_TRUE(runner.Run().ok());
  const std::vector<Packet>& out = runner.Outputs("TICKS");
  ASSERT_EQ(out.size(), 10u);
  EXPECT_DOUBLE_EQ(out[3].timestamp_s(), 0.1);
}

TEST_F(TicksTest, NonPositiveRateIsRejectedNamingTheParameter) {
  NodeRunner runner("type: core/Ticks\nparams: {rate_hz: 0}\n");
  ASSERT_FALSE(runner.status().ok());
  EXPECT_NE(runner.status().ToString().find("rate_hz"), std::string::npos)
      << runner.status();
}

TEST_F(TicksTest, NegativeCountIsRejected) {
  NodeRunner runner("type: core/Ticks\nparams: {count: -4}\n");
  ASSERT_FALSE(runner.status().ok());
  EXPECT_NE(runner.status().ToString().find("count"), std::string::npos)
      << runner.status();
}

}  // namespace
}  // namespace rir
