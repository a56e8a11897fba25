// The workers' deques, their sleep and their wake-ups (see
// scheduler_pool.h for the policy).

#include "engine/runtime/scheduler_pool.h"

#include <algorithm>

namespace rir::internal {

namespace {

// How often a sleeper looks for a stuck worker, and how long a call must
// have been running to count as stuck.
constexpr std::chrono::milliseconds kStuckCheck{1};
constexpr int64_t kStuckNs = 1000000;

int64_t SinceEpochNs(WorkerPool::Clock::time_point t) {
  // +1 keeps 0 free for "between calls".
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             t.time_since_epoch())
             .count() +
         1;
}

}  // namespace

WorkerPool::WorkerPool(int workers) {
  for (int w = 0; w < std::max(1, workers); ++w) {
    queues_.push_back(std::make_unique<Queue>());
  }
}

void WorkerPool::Push(int w, Task task) {
  Queue& q = *queues_[w];
  std::lock_guard<std::mutex> lock(q.mu);
  q.tasks.push_back(task);
  q.size.store(static_cast<int>(q.tasks.size()), std::memory_order_relaxed);
  if (task.slow) q.slow.fetch_add(1, std::memory_order_relaxed);
}

bool WorkerPool::PopOwn(int w, Task* task) {
  Queue& q = *queues_[w];
  if (q.size.load(std::memory_order_relaxed) == 0) return false;
  std::lock_guard<std::mutex> lock(q.mu);
  if (q.tasks.empty()) return false;
  *task = q.tasks.front();
  q.tasks.pop_front();
  q.size.store(static_cast<int>(q.tasks.size()), std::memory_order_relaxed);
  if (task->slow) q.slow.fetch_sub(1, std::memory_order_relaxed);
  return true;
}

bool WorkerPool::HasQueued(int w) const {
  return queues_[w]->size.load(std::memory_order_relaxed) > 0;
}

bool WorkerPool::Steal(int w, Task* task, bool slow_only) {
  const int n = workers();
  for (int k = 1; k < n; ++k) {
    Queue& q = *queues_[(w + k) % n];
    if (q.size.load(std::memory_order_relaxed) == 0 ||
        (slow_only && q.slow.load(std::memory_order_relaxed) == 0)) {
      continue;
    }
    std::lock_guard<std::mutex> lock(q.mu);
    if (q.tasks.empty()) continue;
    auto it = std::find_if(q.tasks.begin(), q.tasks.end(),
                           [](const Task& t) { return t.slow; });
    if (it == q.tasks.end()) {
      if (slow_only) continue;
      it = q.tasks.begin();
    }
    *task = *it;
    q.tasks.erase(it);
    q.size.store(static_cast<int>(q.tasks.size()), std::memory_order_relaxed);
    if (task->slow) q.slow.fetch_sub(1, std::memory_order_relaxed);
    return true;
  }
  return false;
}

void WorkerPool::Wake() {
  if (workers() == 1) return;  // nobody else to wake
  {
    std::lock_guard<std::mutex> lock(sleep_mu_);
    // More pending wakes than workers would only send workers stealing
    // from empty deques.
    if (wakes_ < workers()) ++wakes_;
  }
  wake_cv_.notify_one();
}

bool WorkerPool::Sleep(int w) {
  std::unique_lock<std::mutex> lock(sleep_mu_);
  for (;;) {
    if (stopped_) return false;
    if (wakes_ > 0) {
      --wakes_;
      return true;
    }
    if (wake_cv_.wait_for(lock, kStuckCheck) == std::cv_status::timeout &&
        !stopped_ && wakes_ == 0 && AnyStuck(w)) {
      return true;
    }
  }
}

void WorkerPool::Stop() {
  {
    std::lock_guard<std::mutex> lock(sleep_mu_);
    stopped_ = true;
  }
  wake_cv_.notify_all();
}

void WorkerPool::BeginCall(int w, Clock::time_point begin) {
  queues_[w]->busy_since_ns.store(SinceEpochNs(begin),
                                  std::memory_order_relaxed);
}

void WorkerPool::EndCall(int w) {
  queues_[w]->busy_since_ns.store(0, std::memory_order_relaxed);
}

bool WorkerPool::AnyStuck(int w) const {
  const int64_t now = SinceEpochNs(Clock::now());
  for (int k = 0; k < workers(); ++k) {
    if (k == w) continue;
    const Queue& q = *queues_[k];
    const int64_t since = q.busy_since_ns.load(std::memory_order_relaxed);
    if (since != 0 && now - since > kStuckNs &&
        q.size.load(std::memory_order_relaxed) > 0) {
      return true;
    }
  }
  return false;
}

}  // namespace rir::internal
