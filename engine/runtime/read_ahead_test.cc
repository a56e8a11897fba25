#include "engine/runtime/read_ahead.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

namespace rir {
namespace {

TEST(ReadAheadTest, HandsOverEveryItemInOrder) {
  ReadAhead<std::string> r(100, 3,
                           [](int64_t i) { return std::to_string(i * i); });
  for (int64_t i = 0; i < 100; ++i) EXPECT_EQ(r.Next(), std::to_string(i * i));
}

TEST(ReadAheadTest, StaysAtMostAheadItemsAhead) {
  std::atomic<int64_t> produced{0};
  ReadAhead<int64_t> r(50, 2, [&](int64_t i) {
    produced.fetch_add(1);
    return i;
  });
  for (int64_t i = 0; i < 50; ++i) {
    // Give the worker time to run ahead as far as it may.
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    // Consumed i, two queued, one possibly being made and not yet queued.
    EXPECT_LE(produced.load(), i + 3);
    EXPECT_EQ(r.Next(), i);
  }
  EXPECT_EQ(produced.load(), 50);
}

TEST(ReadAheadTest, RunsOnOneLongLivedThread) {
  std::thread::id first;
  bool same = true;
  ReadAhead<int> r(20, 4, [&](int64_t i) {
    if (i == 0) first = std::this_thread::get_id();
    same = same && std::this_thread::get_id() == first;
    return 0;
  });
  for (int i = 0; i < 20; ++i) r.Next();
  EXPECT_TRUE(same);
  EXPECT_NE(first, std::this_thread::get_id());
}

TEST(ReadAheadTest, StopsEarlyWhenTheConsumerLeaves) {
  std::atomic<int64_t> produced{0};
  {
    ReadAhead<std::unique_ptr<int>> r(1000000, 2, [&](int64_t i) {
      produced.fetch_add(1);
      return std::make_unique<int>(static_cast<int>(i));
    });
    EXPECT_EQ(*r.Next(), 0);
    EXPECT_EQ(*r.Next(), 1);
  }  // the destructor stops and joins the worker
  EXPECT_LE(produced.load(), 5);
}

TEST(ReadAheadTest, NoItemsStartsNoWorker) {
  bool called = false;
  ReadAhead<int> r(0, 2, [&](int64_t) {
    called = true;
    return 0;
  });
  EXPECT_FALSE(called);
}

}  // namespace
}  // namespace rir
