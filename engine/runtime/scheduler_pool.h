#pragma once
// Internal to the scheduler (not a public API): the workers of the stream
// pipeline and how they share ready tasks.
//
// Every worker owns a deque of ready tasks. The tasks a worker's completion
// makes ready go onto its own deque (oldest first out, so that old ticks
// finish and free their slots). A worker whose deque is empty takes a slow
// task (of a node whose calls are slow, or not measured yet) from another
// worker's deque; if there is none it sleeps. It is woken (and then steals
// any task, slow ones first) only when another thread is worth it: when a
// slow task is pushed, or when a worker starts a slow call while tasks wait
// in its deque. A wake-up and the cache traffic
// of handing a task to another core cost more than a call of a trivial
// node, so trivial nodes run on the thread that made them ready, and a
// second thread does not slow the pipeline down; slow calls (parallel
// nodes, CPU-bound stages) spread over the workers. A sleeping worker also
// looks every millisecond for a worker that has been inside one call for
// longer while tasks wait behind it (a node that is usually quick but is
// slow this time), and steals from it.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

namespace rir::internal {

struct TickSlot;

struct Task {
  TickSlot* slot = nullptr;
  int node = -1;
  bool slow = false;  // of a node whose calls are slow (or not measured yet)
};

class WorkerPool {
 public:
  using Clock = std::chrono::steady_clock;

  // A call shorter than this runs where it was made ready.
  static constexpr int64_t kQuickCallNs = 20000;

  explicit WorkerPool(int workers);

  int workers() const { return static_cast<int>(queues_.size()); }

  // Worker `w` (0-based) pushes onto and pops from its own deque.
  void Push(int w, Task task);
  bool PopOwn(int w, Task* task);
  bool HasQueued(int w) const;
  // Takes the oldest slow task of another worker's deque, else (unless
  // `slow_only`) its oldest task.
  bool Steal(int w, Task* task, bool slow_only);

  // Lets one sleeping worker (or the next one to sleep) go stealing.
  void Wake();
  // Sleeps until Wake(), until another worker is stuck in a slow call with
  // tasks waiting, or until Stop(). Returns false once stopped.
  bool Sleep(int w);
  void Stop();

  // Marks worker `w` as inside a node call since `begin` (for Sleep's look
  // for stuck workers), or as between calls.
  void BeginCall(int w, Clock::time_point begin);
  void EndCall(int w);

 private:
  struct alignas(64) Queue {
    std::mutex mu;
    std::deque<Task> tasks;
    std::atomic<int> size{0};
    std::atomic<int> slow{0};               // tasks with Task::slow
    std::atomic<int64_t> busy_since_ns{0};  // 0 = between calls
  };

  bool AnyStuck(int w) const;

  std::vector<std::unique_ptr<Queue>> queues_;
  std::mutex sleep_mu_;
  std::condition_variable wake_cv_;
  int wakes_ = 0;  // pending Wake()s not yet taken by a sleeper
  bool stopped_ = false;
};

}  // namespace rir::internal
