#include "cost_helper.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

namespace fg::planning::internal {
namespace {

using Clock = std::chrono::steady_clock;

// How long a wait within a job spins before it sleeps: a few steps of a rollout's chain
// (~7 µs each), so that on free cores neither side sleeps, and on busy ones the waiting side
// soon yields.
constexpr std::chrono::microseconds kStepSpin{30};
// How long the helper spins for the next job before it sleeps: an optimizer's passes follow
// each other within a backward pass (~0.4 ms), and a sleeping thread takes tens of µs to wake.
constexpr std::chrono::microseconds kIdleSpin{1500};
// A sleeping job is woken once the chain is this far past what it waits for (Rollout: half
// steps; one wake-up per few steps, not per step, when the chain's core is shared).
constexpr int kWakeBatch = 8;

// Spins until done() or `spin` has passed; @returns done().
template <class Done>
bool Spin(std::chrono::microseconds spin, const Done& done) {
  const auto until = Clock::now() + spin;
  for (int i = 0;; ++i) {
    if (done()) return true;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();  // (leaves a hyperthread sibling its share of the core)
#endif
    if ((i & 31) == 31 && Clock::now() >= until) return done();
  }
}

// The cores this process may run on: its CPU affinity, within a cgroup's CPU quota.
int UsableCores() {
  int cores = static_cast<int>(std::thread::hardware_concurrency());
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) cores = CPU_COUNT(&set);
  if (std::FILE* f = std::fopen("/sys/fs/cgroup/cpu.max", "r")) {  // "max 100000" or "200000 100000"
    long long quota = 0, period = 0;
    if (std::fscanf(f, "%lld %lld", &quota, &period) == 2 && quota > 0 && period > 0) {
      cores = std::min(cores, static_cast<int>((quota + period - 1) / period));
    }
    std::fclose(f);
  }
  return std::max(cores, 1);
}

// The chains running in the process (CostHelper::Chain).
std::atomic<int> g_chains{0};

// The threads running or ready to run on the machine now, the caller among them
// (/proc/loadavg's fourth field); 0 if unknown.
int RunnableThreads() {
  static const int fd = ::open("/proc/loadavg", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  char text[128];
  const ssize_t n = ::pread(fd, text, sizeof(text) - 1, 0);
  if (n <= 0) return 0;
  text[n] = '\0';
  int runnable = 0;
  return std::sscanf(text, "%*s %*s %*s %d/", &runnable) == 1 ? runnable : 0;
}

}  // namespace

CostHelper::Chain::Chain() { g_chains.fetch_add(1, std::memory_order_relaxed); }
CostHelper::Chain::~Chain() { g_chains.fetch_sub(1, std::memory_order_relaxed); }

struct CostHelper::State {
  std::mutex mutex;
  std::condition_variable job_posted, step_ready, job_done;
  void (*run)(void*) = nullptr;
  void* job = nullptr;
  std::atomic<bool> pending{false};  // a job posted, not yet taken
  std::atomic<bool> idle_spinning{false};
  std::atomic<bool> claimed{false};
  // The job under way: the chain's progress, its end, the progress a sleeping job waits for
  // (−1: none sleeps), the job's end and what it threw.
  std::atomic<int> ready{-1};
  std::atomic<bool> chain_stopped{false};
  std::atomic<int> sleeping_for{-1};
  std::atomic<bool> done{true};
  std::exception_ptr failure;
  std::thread thread;
};

CostHelper::CostHelper() : state_(new State) {
  try {
    state_->thread = std::thread([this] { Loop(); });
  } catch (...) {
    delete state_;
    throw;
  }
}

CostHelper* CostHelper::TryClaim(bool when_core_free) {
  static const int cores = UsableCores();
  if (cores < 2 || (when_core_free && g_chains.load(std::memory_order_relaxed) + 1 > cores)) return nullptr;
  // Never destroyed: a plan still running while the process exits keeps a valid helper (its
  // thread ends with the process). A thread that cannot be started (a limit on threads)
  // leaves the rollouts alone.
  static CostHelper* const helper = []() -> CostHelper* {
    try {
      return new CostHelper;
    } catch (const std::exception&) {
      return nullptr;
    }
  }();
  if (helper == nullptr) return nullptr;
  State& s = *helper->state_;
  // Nor while the machine's cores are busy with other threads (the helper waiting for a job
  // is one of them, but its core is the one it would use).
  if (when_core_free && RunnableThreads() - (s.idle_spinning.load() ? 1 : 0) + 1 > cores) return nullptr;
  bool expected = false;
  if (!s.claimed.compare_exchange_strong(expected, true, std::memory_order_acquire)) return nullptr;
  return helper;
}

void CostHelper::Start(void (*run)(void*), void* job) {
  State& s = *state_;
  s.ready.store(-1);
  s.chain_stopped.store(false);
  s.sleeping_for.store(-1);
  s.done.store(false);
  s.failure = nullptr;
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.run = run;
    s.job = job;
    s.pending.store(true);
  }
  s.job_posted.notify_one();
}

void CostHelper::Publish(int progress) {
  State& s = *state_;
  // (Sequentially consistent with WaitFor's: either the job sees this progress before it
  // sleeps, or this sees it sleeping and wakes it.)
  s.ready.store(progress);
  const int waiting = s.sleeping_for.load();
  if (waiting >= 0 && progress >= waiting + kWakeBatch - 1) {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.step_ready.notify_one();
  }
}

bool CostHelper::StoppedEarly() const { return state_->done.load(std::memory_order_acquire); }

void CostHelper::Join() {
  State& s = *state_;
  s.chain_stopped.store(true);
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.step_ready.notify_one();
  }
  if (!Spin(kStepSpin, [&] { return s.done.load(std::memory_order_acquire); })) {
    std::unique_lock<std::mutex> lock(s.mutex);
    s.job_done.wait(lock, [&] { return s.done.load(); });
  }
  std::exception_ptr failure = s.failure;
  s.claimed.store(false, std::memory_order_release);
  if (failure) std::rethrow_exception(failure);
}

bool CostHelper::WaitFor(int progress) {
  State& s = *state_;
  auto arrived = [&] { return s.ready.load() >= progress || s.chain_stopped.load(); };
  if (!Spin(kStepSpin, arrived)) {
    std::unique_lock<std::mutex> lock(s.mutex);
    s.sleeping_for.store(progress);
    s.step_ready.wait(lock, arrived);
    s.sleeping_for.store(-1);
  }
  return s.ready.load() >= progress;
}

void CostHelper::Loop() {
  State& s = *state_;
  for (;;) {
    s.idle_spinning.store(true);
    const bool posted = Spin(kIdleSpin, [&] { return s.pending.load(std::memory_order_acquire); });
    s.idle_spinning.store(false);
    void (*run)(void*) = nullptr;
    void* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(s.mutex);
      if (!posted) s.job_posted.wait(lock, [&] { return s.pending.load(); });
      run = s.run;
      job = s.job;
      s.pending.store(false);
    }
    try {
      run(job);
    } catch (...) {
      s.failure = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      s.done.store(true);
    }
    s.job_done.notify_one();
  }
}

}  // namespace fg::planning::internal
