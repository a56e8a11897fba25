// Scheduler: tick order at 1, 2 and 4 threads, real concurrency of parallel
// nodes, the bound on ticks in flight, collectors, optional ports, empty
// ticks, end of stream and side-node ordering.

#include "engine/runtime/scheduler.h"

#include <gtest/gtest.h>

#include <numeric>

#include "engine/runtime/scheduler_test_nodes.h"

namespace rir::sched_test {
namespace {

std::vector<int64_t> Range(int64_t n) {
  std::vector<int64_t> v(n);
  std::iota(v.begin(), v.end(), 0);
  return v;
}

std::vector<std::string> EventsWithPrefix(const std::string& prefix) {
  std::vector<std::string> out;
  for (const std::string& e : GetProbe().events) {
    if (e.rfind(prefix, 0) == 0) out.push_back(e);
  }
  return out;
}

int IndexOf(const std::string& event) {
  const auto& ev = GetProbe().events;
  auto it = std::find(ev.begin(), ev.end(), event);
  return it == ev.end() ? -1 : static_cast<int>(it - ev.begin());
}

constexpr char kChain[] = R"(graph: chain
nodes:
  - name: src
    type: test/Count
    outputs: {OUT: raw}
    params: {count: 200}
  - name: work
    type: test/Work
    inputs: {IN: raw}
    outputs: {OUT: worked}
    params: {factor: 2, work: 20}
  - name: serial
    type: test/Serial
    inputs: {IN: worked}
    outputs: {OUT: final}
  - name: sum
    type: test/Sum
    inputs: {IN: final}
)";

class OrderTest : public ::testing::TestWithParam<int> {};

TEST_P(OrderTest, SerialAndCollectorSeeTicksInOrder) {
  Harness h;
  RunOptions options;
  options.threads = GetParam();
  ASSERT_TRUE(h.Run(kChain, options).ok()) << h.report.status;
  Probe& p = GetProbe();
  EXPECT_EQ(p.ticks["serial"], Range(200));
  EXPECT_EQ(p.ticks["sum"], Range(200));
  EXPECT_EQ(p.serial_violations.load(), 0);
  // The parallel node saw every tick exactly once, in whatever order.
  std::vector<int64_t> work = p.ticks["work"];
  std::sort(work.begin(), work.end());
  EXPECT_EQ(work, Range(200));
  EXPECT_NE(IndexOf("sum:39800"), -1);  // 2 * (0 + ... + 199)
  EXPECT_EQ(h.report.ticks, 200);
  EXPECT_EQ(h.report.threads, GetParam());
  EXPECT_EQ(h.report.status, "ok");
  ASSERT_NE(h.Stats("work"), nullptr);
  EXPECT_EQ(h.Stats("work")->calls, 200);
  EXPECT_EQ(h.Stats("work")->packets_in, 200);
  EXPECT_EQ(h.Stats("work")->packets_out, 200);
  EXPECT_EQ(h.Stats("work")->counters.at("values"), 200);
  // The source is called once more, to say Stop.
  EXPECT_EQ(h.Stats("src")->calls, 201);
  EXPECT_EQ(h.Stats("sum")->calls, 1);
  EXPECT_EQ(h.Stats("sum")->packets_in, 200);
}

INSTANTIATE_TEST_SUITE_P(Threads, OrderTest, ::testing::Values(1, 2, 4));

TEST(SchedulerTest, ParallelNodeRunsTicksConcurrently) {
  Harness h;
  RunOptions options;
  options.threads = 2;
  std::string yaml = R"(nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 8}}
  - {name: work, type: test/Work, inputs: {IN: raw}, outputs: {OUT: w},
     params: {overlap: true}}
  - {name: serial, type: test/Serial, inputs: {IN: w}}
)";
  ASSERT_TRUE(h.Run(yaml, options).ok()) << h.report.status;
  EXPECT_GE(GetProbe().max_active.load(), 2);
  EXPECT_EQ(GetProbe().ticks["serial"], Range(8));
}

TEST(SchedulerTest, SerialNodeNeverRunsConcurrently) {
  Harness h;
  RunOptions options;
  options.threads = 4;
  std::string yaml = R"(nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 300}}
  - {name: a, type: test/Serial, inputs: {IN: raw}, outputs: {OUT: x}}
  - {name: w, type: test/Work, inputs: {IN: x}, outputs: {OUT: y},
     params: {work: 10}}
  - {name: b, type: test/Serial, inputs: {IN: y}}
)";
  ASSERT_TRUE(h.Run(yaml, options).ok()) << h.report.status;
  EXPECT_EQ(GetProbe().serial_violations.load(), 0);
  EXPECT_EQ(GetProbe().ticks["a"], Range(300));
  EXPECT_EQ(GetProbe().ticks["b"], Range(300));
}

TEST(SchedulerTest, TicksInFlightNeverExceedTheBound) {
  std::string yaml = R"(nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw},
     params: {count: 400, track_in_flight: true}}
  - {name: w, type: test/Work, inputs: {IN: raw}, outputs: {OUT: y},
     params: {work: 5}}
  - {name: end, type: test/Serial, inputs: {IN: y},
     params: {end_of_pipe: true}}
)";
  for (int bound : {1, 3}) {
    Harness h;
    RunOptions options;
    options.threads = 4;
    options.max_ticks_in_flight = bound;
    ASSERT_TRUE(h.Run(yaml, options).ok()) << h.report.status;
    EXPECT_LE(GetProbe().max_in_flight.load(), bound);
    EXPECT_GE(GetProbe().max_in_flight.load(), 1);
    EXPECT_EQ(GetProbe().in_flight.load(), 0);
    EXPECT_EQ(GetProbe().ticks["end"], Range(400));
  }
  // Default bound: 2 * threads + 2.
  Harness h;
  RunOptions options;
  options.threads = 2;
  ASSERT_TRUE(h.Run(yaml, options).ok()) << h.report.status;
  EXPECT_LE(GetProbe().max_in_flight.load(), 6);
}

TEST(SchedulerTest, SourceStopEndsTheStream) {
  Harness h;
  std::string yaml = R"(nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 0}}
  - {name: sum, type: test/Sum, inputs: {IN: raw}}
)";
  ASSERT_TRUE(h.Run(yaml).ok()) << h.report.status;
  EXPECT_EQ(h.report.ticks, 0);
  EXPECT_NE(IndexOf("sum:0"), -1);
  EXPECT_EQ(h.Stats("src")->calls, 1);
  // Two sources of different lengths: the stream lasts as long as the
  // longer one; the serial node runs only while both have packets, the
  // optional AUX goes empty once its source stopped.
  std::string two = R"(nodes:
  - {name: a, type: test/Count, outputs: {OUT: a}, params: {count: 3}}
  - {name: b, type: test/Count, outputs: {OUT: b}, params: {count: 6}}
  - {name: both, type: test/Serial, inputs: {IN: a, AUX: b}}
  - {name: long, type: test/Serial, inputs: {IN: b, AUX: a}, outputs: {OUT: l}}
  - {name: sum, type: test/Sum, inputs: {IN: l}}
)";
  ASSERT_TRUE(h.Run(two).ok()) << h.report.status;
  EXPECT_EQ(h.report.ticks, 6);
  EXPECT_EQ(GetProbe().ticks["both"], Range(3));
  EXPECT_EQ(GetProbe().ticks["long"], Range(6));
  // (0+1+2+3+4+5) + (0+1+2) from AUX
  EXPECT_NE(IndexOf("sum:18"), -1);
}

TEST(SchedulerTest, OptionalPortsAndEmptyTicks) {
  Harness h;
  RunOptions options;
  options.threads = 2;
  std::string yaml = R"(nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 10}}
  - {name: evens, type: test/Work, inputs: {IN: raw}, outputs: {OUT: e},
     params: {skip_odd: 1}}
  - {name: all, type: test/Serial, inputs: {IN: raw, AUX: e},
     outputs: {OUT: merged}}
  - {name: only_evens, type: test/Serial, inputs: {IN: e}}
  - {name: sum, type: test/Sum, inputs: {IN: merged}}
)";
  ASSERT_TRUE(h.Run(yaml, options).ok()) << h.report.status;
  // `all` runs every tick (AUX optional); `only_evens` only where `evens`
  // emitted.
  EXPECT_EQ(GetProbe().ticks["all"], Range(10));
  EXPECT_EQ(GetProbe().ticks["only_evens"],
            (std::vector<int64_t>{0, 2, 4, 6, 8}));
  EXPECT_NE(IndexOf("sum:65"), -1);  // 45 + (0 + 2 + 4 + 6 + 8)
  EXPECT_EQ(h.Stats("evens")->packets_out, 5);
  EXPECT_EQ(h.Stats("all")->packets_in, 15);
}

// Trivial nodes (which run where they are made ready) and a parallel node
// over many ticks: order, empty ticks and the two sources' ends hold at any
// thread count and window, including a bound wider than the slots kept.
TEST(SchedulerTest, QuickNodesKeepOrderAtAnyThreadCountAndWindow) {
  std::string yaml = R"(nodes:
  - {name: a, type: test/Count, outputs: {OUT: ra}, params: {count: 2000}}
  - {name: b, type: test/Count, outputs: {OUT: rb}, params: {count: 1500}}
  - {name: s1, type: test/Serial, inputs: {IN: ra, AUX: rb}, outputs: {OUT: x1}}
  - {name: w, type: test/Work, inputs: {IN: x1}, outputs: {OUT: x2},
     params: {factor: 3, skip_odd: 1}}
  - {name: s2, type: test/Serial, inputs: {IN: x2}, outputs: {OUT: x3}}
  - {name: s3, type: test/Serial, inputs: {IN: x1, AUX: x3}, outputs: {OUT: x4}}
  - {name: sum, type: test/Sum, inputs: {IN: x4}}
)";
  int64_t expected_sum = 0;
  std::vector<int64_t> evens;
  for (int64_t t = 0; t < 2000; ++t) {
    const int64_t x1 = t + (t < 1500 ? t : 0);
    expected_sum += x1 + (t % 2 == 0 ? 3 * x1 : 0);
    if (t % 2 == 0) evens.push_back(t);
  }
  for (int threads : {1, 2, 4}) {
    for (int bound : {1, 2, 100000}) {
      SCOPED_TRACE("threads " + std::to_string(threads) + ", bound " +
                   std::to_string(bound));
      Harness h;
      RunOptions options;
      options.threads = threads;
      options.max_ticks_in_flight = bound;
      ASSERT_TRUE(h.Run(yaml, options).ok()) << h.report.status;
      Probe& p = GetProbe();
      EXPECT_EQ(p.serial_violations.load(), 0);
      EXPECT_EQ(p.ticks["s1"], Range(2000));
      EXPECT_EQ(p.ticks["s2"], evens);
      EXPECT_EQ(p.ticks["s3"], Range(2000));
      EXPECT_EQ(p.ticks["sum"], Range(2000));
      EXPECT_NE(IndexOf("sum:" + std::to_string(expected_sum)), -1);
      EXPECT_EQ(h.report.ticks, 2000);
      EXPECT_EQ(h.Stats("w")->calls, 2000);
      EXPECT_EQ(h.Stats("b")->calls, 1501);  // the last call says Stop
    }
  }
}

TEST(SchedulerTest, SideNodesRunFirstInDependencyOrder) {
  Harness h;
  RunOptions options;
  options.threads = 2;
  std::string yaml = R"(nodes:
  - {name: c, type: test/Side, inputs: {A: a_out, B: b_out},
     outputs: {OUT: offset}}
  - {name: a, type: test/Side, outputs: {OUT: a_out}, params: {value: 1}}
  - {name: b, type: test/Side, outputs: {OUT: b_out}, params: {value: 2}}
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 4}}
  - {name: shift, type: test/Serial, inputs: {IN: raw, OFFSET: offset},
     outputs: {OUT: shifted}}
  - {name: sum, type: test/Sum, inputs: {IN: shifted}, outputs: {SUM: total}}
  - {name: after, type: test/Side, inputs: {A: total}, outputs: {OUT: done}}
)";
  ASSERT_TRUE(h.Run(yaml, options).ok()) << h.report.status;
  int a = IndexOf("process:a"), b = IndexOf("process:b"),
      c = IndexOf("process:c"), open_src = IndexOf("open:src"),
      sum = IndexOf("sum:18"), after = IndexOf("process:after");
  ASSERT_NE(a, -1);
  ASSERT_NE(b, -1);
  ASSERT_NE(sum, -1) << "0+1+2+3 + 4 * (1 + 2)";
  EXPECT_LT(a, c);
  EXPECT_LT(b, c);
  EXPECT_LT(c, open_src);
  EXPECT_LT(sum, after);
  EXPECT_EQ(h.Stats("after")->calls, 1);
}

TEST(SchedulerTest, IndependentSideNodesRunConcurrently) {
  Harness h;
  RunOptions options;
  options.threads = 2;
  std::string yaml = R"(nodes:
  - {name: a, type: test/Side, outputs: {OUT: x}, params: {overlap: true}}
  - {name: b, type: test/Side, outputs: {OUT: y}, params: {overlap: true}}
)";
  ASSERT_TRUE(h.Run(yaml, options).ok()) << h.report.status;
  EXPECT_GE(GetProbe().max_active.load(), 2);
}

}  // namespace
}  // namespace rir::sched_test
