#include "worker_pool.h"

#include <cstdio>

#include "fg/models/error.h"

namespace fg::service {

WorkerPool::WorkerPool(int workers, int capacity) : capacity_(capacity) {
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
  }
  wake_.notify_one();
  return true;
}

void WorkerPool::Stop() {
  std::deque<Task> abandoned;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_.exchange(true)) return;
    abandoned.swap(queue_);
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
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stopping_.load() || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left
      task = std::move(queue_.front());
      queue_.pop_front();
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
