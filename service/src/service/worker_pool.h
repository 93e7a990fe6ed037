#pragma once
// A fixed pool of worker threads fed by a bounded queue. Submitting to a full queue fails at
// once (the service answers "busy"); stopping abandons what is still queued (the service
// answers "shutting_down") and lets running tasks see the stop through their cancel check.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace fg::service {

class WorkerPool {
 public:
  struct Task {
    std::function<void()> run;      ///< on a worker thread
    std::function<void()> abandon;  ///< instead of run, if the pool stops first
    /// If set and true, the task is no longer wanted (e.g. its request was cancelled and
    /// answered): Purge() drops it from the queue without running or abandoning it.
    std::function<bool()> dropped;
  };

  /// `workers` ≥ 1 threads, at most `capacity` ≥ 1 tasks waiting.
  WorkerPool(int workers, int capacity);
  /// Stop().
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Queues the task; false (and the task untouched) if the queue is full or the pool stopped.
  bool TrySubmit(Task&& task);
  /// Abandons the queued tasks, waits for the running ones, joins the threads. Idempotent.
  void Stop();
  /// Removes the queued tasks that are dropped(): they no longer take a place in the queue.
  void Purge();

  /// True once Stop() began: running tasks should end early.
  bool stopping() const { return stopping_.load(); }
  int workers() const { return static_cast<int>(threads_.size()); }
  int capacity() const { return capacity_; }
  int queue_length() const;
  int busy() const { return busy_.load(); }

 private:
  void Work();

  const int capacity_;
  const int watch_us_;  // how long a worker watches for the next task before sleeping
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> queue_;
  std::atomic<int> queued_{0};  // queue_.size(), readable without the mutex
  std::atomic<bool> stopping_{false};
  std::atomic<int> busy_{0};
  std::vector<std::thread> threads_;
};

}  // namespace fg::service
