#include "cli_cancel.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <future>
#include <iostream>
#include <string>
#include <utility>

namespace fg::cli {
namespace {

std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void OnInterrupt(int) {
  if (g_interrupted.exchange(true)) _exit(130);
}

// Ctrl-C sets g_interrupted (a second one exits) while this lives; the previous handler after.
class InterruptWatch {
 public:
  InterruptWatch() {
    g_interrupted.store(false);
    struct sigaction interrupt = {};
    interrupt.sa_handler = OnInterrupt;
    interrupt.sa_flags = SA_RESTART;  // (it may land on any of Fast DDS's threads)
    sigemptyset(&interrupt.sa_mask);
    sigaction(SIGINT, &interrupt, &previous_);
  }
  ~InterruptWatch() { sigaction(SIGINT, &previous_, nullptr); }
  InterruptWatch(const InterruptWatch&) = delete;
  InterruptWatch& operator=(const InterruptWatch&) = delete;

 private:
  struct sigaction previous_ = {};
};

}  // namespace

client::ClientPlanReply PlanCancellable(client::PlanningClient* planner, client::ClientPlanRequest request,
                                        std::chrono::milliseconds timeout, const char* command,
                                        client::ProgressCallback progress) {
  if (request.request_id.empty()) request.request_id = std::string("fluentgrasp-") + command + "-" + std::to_string(getpid());
  const InterruptWatch watch;
  std::future<client::ClientPlanReply> pending = planner->Plan(request, timeout, std::move(progress));
  bool cancel_sent = false;
  while (pending.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
    if (g_interrupted.load() && !cancel_sent) {
      cancel_sent = true;
      std::cerr << "\nfluentgrasp " << command << ": interrupted, cancelling the request (Ctrl-C again to quit at once)\n";
      if (!planner->Cancel(request.request_id)) {
        std::cerr << "fluentgrasp " << command << ": the cancel could not be sent (the service's cancel reader is not "
                     "matched, or the request is answered already); waiting for the reply (Ctrl-C again to quit)\n";
      }
    }
  }
  return pending.get();
}

bool WaitInterruptibly(const std::function<bool(std::chrono::milliseconds)>& ready_within,
                       std::chrono::milliseconds timeout, bool* interrupted) {
  const InterruptWatch watch;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool ready = false;
  while (!(ready = ready_within(std::chrono::milliseconds(50))) && !g_interrupted.load() &&
         std::chrono::steady_clock::now() < deadline) {
  }
  *interrupted = g_interrupted.load();
  return ready;
}

}  // namespace fg::cli
