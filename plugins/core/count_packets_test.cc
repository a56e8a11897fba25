// core/CountPackets through NodeRunner: the side count and the counter.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "engine/runtime/node_runner.h"
#include "engine/runtime/plugin_loader.h"

namespace rir {
namespace {

class CountPacketsTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    StatusOr<const PluginInfo*> info =
        PluginLoader::Global().Load("core", NodeRegistry::Global());
    ASSERT_TRUE(info.ok()) << info.status();
  }
};

TEST_F(CountPacketsTest, CountsEveryPacketOfAnyType) {
  NodeRunner runner("type: core/CountPackets\n");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  // Ticks with gaps and out of order: the count is of packets, not ticks.
  for (int64_t t : {9, 0, 4, 2, 7, 30, 1}) {
    runner.AddInput("IN", Packet::Make<std::string>("x", t, 0.0));
  }
  Status run = runner.Run();
  ASSERT_TRUE(run.ok()) << run;
  const std::vector<Packet>& count = runner.Outputs("COUNT");
  ASSERT_EQ(count.size(), 1u);
  EXPECT_EQ(count[0].tick(), kSideTick);
  EXPECT_EQ(*count[0].Get<int64_t>().value(), 7);
  ASSERT_EQ(runner.counters().count("packets"), 1u);
  EXPECT_DOUBLE_EQ(runner.counters().at("packets"), 7.0);
}

TEST_F(CountPacketsTest, SinglePacket) {
  NodeRunner runner("type: core/CountPackets\n");
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  runner.AddInput("IN", Packet::Make<double>(1.5, 0, 0.0));
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(*runner.Outputs("COUNT").at(0).Get<int64_t>().value(), 1);
}

TEST_F(CountPacketsTest, UnknownParameterIsRejected) {
  NodeRunner runner("type: core/CountPackets\nparams: {limit: 3}\n");
  ASSERT_FALSE(runner.status().ok());
  EXPECT_NE(runner.status().ToString().find("limit"), std::string::npos)
      << runner.status();
}

}  // namespace
}  // namespace rir
