// NodeRunner: a source, a stream node, a collector and a side node run
// alone; params validate as in a graph; errors name node, tick and call.

#include "engine/runtime/node_runner.h"

#include <gtest/gtest.h>

#include "engine/runtime/scheduler_test_nodes.h"

namespace rir::sched_test {
namespace {

std::vector<int64_t> Values(const std::vector<Packet>& packets) {
  std::vector<int64_t> out;
  for (const Packet& p : packets) out.push_back(*p.Get<int64_t>().value());
  return out;
}

std::vector<int64_t> Ticks(const std::vector<Packet>& packets) {
  std::vector<int64_t> out;
  for (const Packet& p : packets) out.push_back(p.tick());
  return out;
}

TEST(NodeRunnerTest, SourceRunsUntilStop) {
  NodeRunner runner("type: test/Count\nparams: {count: 4}\n", TestRegistry());
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  EXPECT_EQ(runner.params().GetInt("count"), 4);
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(Values(runner.Outputs("OUT")), (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(Ticks(runner.Outputs("OUT")), (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_DOUBLE_EQ(runner.Outputs("OUT")[3].timestamp_s(), 3 / 30.0);
  // The tick cap ends a source that would run longer.
  NodeRunner capped("type: test/Count\nparams: {count: 100}\n", TestRegistry());
  capped.set_max_source_ticks(2);
  ASSERT_TRUE(capped.Run().ok());
  EXPECT_EQ(capped.Outputs("OUT").size(), 2u);
}

TEST(NodeRunnerTest, StreamNodeRunsPerTickInOrder) {
  GetProbe().Reset();
  NodeRunner runner(R"(
    name: triple
    type: test/Work
    params: {factor: 3, skip_odd: 1}
  )",
                    TestRegistry());
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  // Given out of order: processed by tick.
  for (int64_t t : {3, 0, 2, 1, 4}) {
    runner.AddInput("IN", Packet::Make<int64_t>(t * 10, t, t * 0.1));
  }
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(GetProbe().ticks["triple"], (std::vector<int64_t>{0, 1, 2, 3, 4}));
  // Odd ticks emit nothing.
  EXPECT_EQ(Values(runner.Outputs("OUT")), (std::vector<int64_t>{0, 60, 120}));
  EXPECT_EQ(Ticks(runner.Outputs("OUT")), (std::vector<int64_t>{0, 2, 4}));
  EXPECT_DOUBLE_EQ(runner.Outputs("OUT")[1].timestamp_s(), 0.2);
  EXPECT_EQ(runner.counters().at("values"), 3);
}

TEST(NodeRunnerTest, OptionalStreamAndSideInputs) {
  NodeRunner runner("type: test/Serial\n", TestRegistry());
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  for (int64_t t = 0; t < 3; ++t) {
    runner.AddInput("IN", Packet::Make<int64_t>(t, t));
  }
  runner.AddInput("AUX", Packet::Make<int64_t>(100, 1));
  runner.SetSide("OFFSET", Packet::Make<double>(5.0));
  ASSERT_TRUE(runner.Run().ok());
  EXPECT_EQ(Values(runner.Outputs("OUT")), (std::vector<int64_t>{5, 106, 7}));
}

TEST(NodeRunnerTest, CollectorGetsWholeStreamSorted) {
  GetProbe().Reset();
  NodeRunner runner("{name: total, type: test/Sum}", TestRegistry());
  ASSERT_TRUE(runner.status().ok()) << runner.status();
  for (int64_t t : {2, 0, 1}) {
    runner.AddInput("IN", Packet::Make<int64_t>(t + 1, t));
  }
  ASSERT_TRUE(runner.Run().ok());
  ASSERT_EQ(runner.Outputs("SUM").size(), 1u);
  EXPECT_EQ(*runner.Outputs("SUM")[0].Get<double>().value(), 6.0);
  EXPECT_EQ(GetProbe().ticks["total"], (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(runner.counters().at("packets"), 3);
}

TEST(NodeRunnerTest, SideNode) {
  NodeRunner runner("type: test/Side\nparams: {value: 1.5}\n", TestRegistry());
  runner.SetSide("A", Packet::Make<double>(2.0));
  ASSERT_TRUE(runner.Run().ok()) << runner.status();
  ASSERT_EQ(runner.Outputs("OUT").size(), 1u);
  EXPECT_EQ(*runner.Outputs("OUT")[0].Get<double>().value(), 3.5);
}

TEST(NodeRunnerTest, ParamsValidateAsInAGraph) {
  NodeRunner bad("type: test/Work\nparams: {factor: abc}\n", TestRegistry());
  EXPECT_FALSE(bad.status().ok());
  EXPECT_NE(bad.status().ToString().find("factor"), std::string::npos)
      << bad.status();
  EXPECT_EQ(bad.Run().code(), bad.status().code());
  NodeRunner unknown_param("type: test/Work\nparams: {factr: 2}\n",
                           TestRegistry());
  EXPECT_NE(unknown_param.status().ToString().find("did you mean 'factor'"),
            std::string::npos)
      << unknown_param.status();
  NodeRunner range("type: test/Count\nparams: {count: -1}\n", TestRegistry());
  EXPECT_FALSE(range.status().ok());
  NodeRunner unknown_type("type: test/Wrk\n", TestRegistry());
  EXPECT_EQ(unknown_type.status().code(), StatusCode::kNotFound);
  EXPECT_NE(unknown_type.status().ToString().find("test/Work"),
            std::string::npos)
      << unknown_type.status();
}

TEST(NodeRunnerTest, ErrorsNameNodeTickAndCall) {
  NodeRunner runner("type: test/Work\nparams: {fail_at: 1, fail_how: throw}\n",
                    TestRegistry());
  for (int64_t t = 0; t < 3; ++t) {
    runner.AddInput("IN", Packet::Make<int64_t>(t, t));
  }
  Status status = runner.Run();
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_EQ(status.ToString(),
            "node 'test/Work' (type test/Work): tick 1: Process threw: boom "
            "at 1");
  EXPECT_EQ(runner.Outputs("OUT").size(), 1u);  // tick 0 went through

  NodeRunner wrong_port("type: test/Work\n", TestRegistry());
  wrong_port.AddInput("INPUT", Packet::Make<int64_t>(1, 0));
  EXPECT_EQ(wrong_port.Run().code(), StatusCode::kNotFound);
  NodeRunner side_as_stream("type: test/Serial\n", TestRegistry());
  side_as_stream.AddInput("OFFSET", Packet::Make<double>(1.0, 0));
  EXPECT_EQ(side_as_stream.Run().code(), StatusCode::kInvalidArgument);
  NodeRunner missing_side("type: test/Side\n", TestRegistry());
  EXPECT_TRUE(missing_side.Run().ok());  // A and B are optional
}

}  // namespace
}  // namespace rir::sched_test
