// Scheduler errors: failing statuses and exceptions name node, tick and
// call; drop_tick drops a tick downstream and counts it; a failed run ends
// (watchdog), closes what it opened, joins its threads and fills the report.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <future>

#include "engine/runtime/scheduler.h"
#include "engine/runtime/scheduler_test_nodes.h"

namespace rir::sched_test {
namespace {

// Runs `fn` on another thread; a run that does not end within the limit is
// a hang: report it and abort rather than block the test binary forever.
template <typename Fn>
auto WithWatchdog(Fn fn) {
  auto future = std::async(std::launch::async, std::move(fn));
  if (future.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
    ADD_FAILURE() << "the run did not finish within 60 s (hang)";
    std::fprintf(stderr, "scheduler hang: aborting\n");
    std::abort();
  }
  return future.get();
}

int ThreadsOfProcess() {
  int n = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator("/proc/self/task")) {
    (void)entry;
    ++n;
  }
  return n;
}

bool HasEvent(const std::string& event) {
  const auto& ev = GetProbe().events;
  return std::find(ev.begin(), ev.end(), event) != ev.end();
}

std::string Chain(const std::string& work_params, const std::string& on_error) {
  return R"(graph: failing
nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 40}}
  - name: work
    type: test/Work
    inputs: {IN: raw}
    outputs: {OUT: w}
    on_error: )" +
         on_error + R"(
    params: )" +
         work_params +
         R"(
  - {name: serial, type: test/Serial, inputs: {IN: w}, outputs: {OUT: s}}
  - {name: sum, type: test/Sum, inputs: {IN: s}}
)";
}

class FailTest : public ::testing::TestWithParam<int> {};

TEST_P(FailTest, FailingStatusStopsTheRunCleanly) {
  const int threads_before = ThreadsOfProcess();
  Harness h;
  RunOptions options;
  options.threads = GetParam();
  Status status = WithWatchdog(
      [&] { return h.Run(Chain("{fail_at: 12, work: 5}", "fail"), options); });
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.ToString(),
            "node 'work' (type test/Work): tick 12: Process: bad value 12");
  EXPECT_EQ(h.report.status, status.ToString());
  // Ticks before the failure drained; none at or after it went downstream.
  std::vector<int64_t> serial = GetProbe().ticks["serial"];
  EXPECT_EQ(serial.size(), 12u);
  for (size_t i = 0; i < serial.size(); ++i) EXPECT_EQ(serial[i], int64_t(i));
  EXPECT_TRUE(HasEvent("close:src"));
  EXPECT_FALSE(HasEvent("sum:0")) << "collectors do not run after a failure";
  ASSERT_EQ(h.report.nodes.size(), 4u);
  EXPECT_GE(h.Stats("work")->calls, 13);
  EXPECT_GT(h.report.wall_s, 0);
  EXPECT_GT(h.report.peak_rss_bytes, 0);
  // A joined thread leaves /proc a moment after join returns: poll briefly.
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (ThreadsOfProcess() != threads_before &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::yield();
  }
  EXPECT_EQ(ThreadsOfProcess(), threads_before) << "worker threads leaked";
}

TEST_P(FailTest, ExceptionBecomesInternalStatus) {
  Harness h;
  RunOptions options;
  options.threads = GetParam();
  Status status = WithWatchdog([&] {
    return h.Run(Chain("{fail_at: 12, fail_how: throw}", "fail"), options);
  });
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_EQ(status.ToString(),
            "node 'work' (type test/Work): tick 12: Process threw: boom at 12");
  EXPECT_TRUE(HasEvent("close:src"));
}

TEST_P(FailTest, DropTickDropsDownstreamAndCounts) {
  for (const char* how : {"status", "throw"}) {
    Harness h;
    RunOptions options;
    options.threads = GetParam();
    Status status = WithWatchdog([&] {
      return h.Run(Chain(std::string("{fail_at: 5, fail_how: ") + how + "}",
                         "drop_tick"),
                   options);
    });
    ASSERT_TRUE(status.ok()) << status;
    std::vector<int64_t> expected;
    for (int64_t t = 0; t < 40; ++t) {
      if (t != 5) expected.push_back(t);
    }
    EXPECT_EQ(GetProbe().ticks["serial"], expected) << how;
    EXPECT_EQ(GetProbe().ticks["sum"], expected) << how;
    EXPECT_EQ(h.Stats("work")->dropped_ticks, 1) << how;
    EXPECT_EQ(h.Stats("serial")->dropped_ticks, 0) << how;
    EXPECT_EQ(h.report.ticks, 40);
    EXPECT_NE(h.report.ToJson().find("\"dropped_ticks\": 1"),
              std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Threads, FailTest, ::testing::Values(1, 2, 4));

TEST(SchedulerErrorsTest, FailingSourceNamesItsTick) {
  Harness h;
  RunOptions options;
  options.threads = 2;
  std::string yaml = R"(nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw},
     params: {count: 10, fail_at: 3}}
  - {name: serial, type: test/Serial, inputs: {IN: raw}}
)";
  Status status = WithWatchdog([&] { return h.Run(yaml, options); });
  EXPECT_EQ(status.code(), StatusCode::kDataLoss);
  EXPECT_EQ(status.ToString(),
            "node 'src' (type test/Count): tick 3: Process: source broke");
  EXPECT_EQ(GetProbe().ticks["serial"], (std::vector<int64_t>{0, 1, 2}));
  EXPECT_TRUE(HasEvent("close:src"));
}

TEST(SchedulerErrorsTest, FailingSideNodeStopsBeforeStreams) {
  Harness h;
  std::string yaml = R"(nodes:
  - {name: side, type: test/Side, outputs: {OUT: off}, params: {fail: 1}}
  - {name: src, type: test/Count, outputs: {OUT: raw}}
  - {name: serial, type: test/Serial, inputs: {IN: raw, OFFSET: off}}
)";
  Status status = WithWatchdog([&] { return h.Run(yaml); });
  EXPECT_EQ(status.ToString(),
            "node 'side' (type test/Side): Process: side failed");
  EXPECT_FALSE(HasEvent("open:src"));
  EXPECT_EQ(h.report.status, status.ToString());
  EXPECT_EQ(h.Stats("side")->calls, 1);
}

TEST(SchedulerErrorsTest, EveryFailureIsReportedTheSameAtAnyThreadCount) {
  std::string reference;
  for (int threads : {1, 2, 4}) {
    Harness h;
    RunOptions options;
    options.threads = threads;
    // Two failing ticks: the earlier one is the run's error.
    std::string yaml = R"(nodes:
  - {name: src, type: test/Count, outputs: {OUT: raw}, params: {count: 50}}
  - {name: a, type: test/Work, inputs: {IN: raw}, outputs: {OUT: x},
     params: {fail_at: 30}}
  - {name: b, type: test/Work, inputs: {IN: raw}, outputs: {OUT: y},
     params: {fail_at: 7, work: 30}}
)";
    Status status = WithWatchdog([&] { return h.Run(yaml, options); });
    if (reference.empty()) reference = status.ToString();
    EXPECT_EQ(status.ToString(), reference) << threads << " threads";
  }
  EXPECT_EQ(reference,
            "node 'b' (type test/Work): tick 7: Process: bad value 7");
}

}  // namespace
}  // namespace rir::sched_test
