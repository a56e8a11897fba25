#pragma once
// ReadAhead: produce(0), produce(1), ..., produce(n - 1) run in this order
// on one worker thread, at most `ahead` results ahead of the consumer, who
// takes them in the same order with Next(). For a stage that must consume
// items serially and in order (an octree builder applying images one by
// one) while the reading and per-item preparation of the next items run on
// the second core.
//
// The worker is one long-lived thread (not a thread per item), so
// thread-local scratch in `produce` is allocated once. `produce` must not
// throw; report errors inside T (a StatusOr or a struct with a Status).
// The destructor stops the worker after the item it is producing and joins
// it, so a consumer may return early (on an error) at any point; `produce`
// must not outlive what it captures, i.e. declare the ReadAhead after them.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>

namespace rir {

template <typename T>
class ReadAhead {
 public:
  // `ahead` >= 1: results kept ready beyond the one being consumed.
  ReadAhead(int64_t n, int ahead, std::function<T(int64_t)> produce)
      : n_(n), ahead_(ahead < 1 ? 1 : ahead), produce_(std::move(produce)) {
    if (n_ > 0) worker_ = std::thread([this] { Run(); });
  }
  ~ReadAhead() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    space_.notify_all();
    if (worker_.joinable()) worker_.join();
  }
  ReadAhead(const ReadAhead&) = delete;
  ReadAhead& operator=(const ReadAhead&) = delete;

  // The next result, in order; blocks until it is produced. Precondition:
  // fewer than n calls so far.
  T Next() {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait(lock, [this] { return !queue_.empty(); });
    T item = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    space_.notify_one();
    return item;
  }

 private:
  void Run() {
    for (int64_t i = 0; i < n_; ++i) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        space_.wait(lock, [this] {
          return stop_ || static_cast<int>(queue_.size()) < ahead_;
        });
        if (stop_) return;
      }
      T item = produce_(i);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back(std::move(item));
      }
      ready_.notify_one();
    }
  }

  const int64_t n_;
  const int ahead_;
  std::function<T(int64_t)> produce_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<T> queue_;
  bool stop_ = false;
  std::thread worker_;  // last: started after the members it uses
};

}  // namespace rir
