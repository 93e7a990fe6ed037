#pragma once
// fn(0), ..., fn(n − 1), each once, on up to `threads` threads (0: every core), the calling
// thread one of them. Returns when all are done; the first exception thrown by fn is rethrown
// then (the indices not yet started are skipped). Internal to fg::planning.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace fg::planning::internal {

template <class Fn>
void ParallelFor(std::size_t n, int threads, const Fn& fn) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int count = static_cast<int>(std::min<std::size_t>(n, static_cast<std::size_t>(threads > 0 ? threads : cores)));
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex mutex;
  auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        next = n;  // no new index starts
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < count; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace fg::planning::internal
