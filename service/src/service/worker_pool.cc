#include "worker_pool.h"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iterator>

#include "fg/models/error.h"

namespace fg::service {
namespace {

// How long a worker watches for the next task before it sleeps [µs]. With the service's
// process on one CPU only, watching would take the CPU from the thread that delivers the
// request (measured: 346 → 390 µs a trivial plan's round trip), so then none.
int WatchMicroseconds() {
  cpu_set_t cpus;
  CPU_ZERO(&cpus);
  const bool known = sched_getaffinity(0, sizeof cpus, &cpus) == 0;
  return known && CPU_COUNT(&cpus) > 1 ? 300 : 0;
}

}  // namespace

WorkerPool::WorkerPool(int workers, int capacity) : capacity_(capacity), watch_us_(WatchMicroseconds()) {
  FG_DEMAND(workers >= 1 && capacity >= 1);
  threads_.reserve(static_cast<size_t>(workers));
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { Work(); });
}

WorkerPool::~WorkerPool() { Stop(); }

bool WorkerPool::TrySubmit(Task&& task) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_.load() || static_cast<int>(queue_.size()) >= capacity_) return false;
    queue_.push_back(std::move(task));
    ++queued_;
  }
  wake_.notify_one();
  return true;
}

void WorkerPool::Purge() {
  std::deque<Task> dropped;  // destroyed outside the lock
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto kept = std::stable_partition(queue_.begin(), queue_.end(),
                                            [](const Task& t) { return !(t.dropped && t.dropped()); });
    std::move(kept, queue_.end(), std::back_inserter(dropped));
    queue_.erase(kept, queue_.end());
    queued_ = static_cast<int>(queue_.size());
  }
}

void WorkerPool::Stop() {
  std::deque<Task> abandoned;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_.exchange(true)) return;
    abandoned.swap(queue_);
    queued_ = 0;
  }
  wake_.notify_all();
  for (Task& task : abandoned) {
    if (task.abandon) task.abandon();
  }
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

int WorkerPool::queue_length() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(queue_.size());
}

void WorkerPool::Work() {
  for (;;) {
    Task task;
    // After a task, a moment's watch for the next before sleeping (on more than one CPU): a
    // request that follows at once (a client's next, another client's) is taken without a
    // wake-up through the kernel, which on a virtual machine's idle core costs tens of µs (a
    // trivial plan's round trip on two cores: 364–391 → 282–284 µs). Yielding meanwhile.
    for (const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(watch_us_);
         queued_.load() == 0 && !stopping_.load() && std::chrono::steady_clock::now() < until;) {
      std::this_thread::yield();
    }
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_.load() || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left
      task = std::move(queue_.front());
      queue_.pop_front();
      --queued_;
      ++busy_;
    }
    try {
      task.run();  // the service's tasks catch their own exceptions; this is the backstop
    } catch (...) {
      std::fprintf(stderr, "fluentgrasp-service: a worker task threw; the worker goes on\n");
    }
    --busy_;
  }
}

}  // namespace fg::service
