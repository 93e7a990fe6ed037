#include "cli_cancel.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstring>
#include <future>
#include <iostream>
#include <string>
#include <utility>

namespace fg::cli {
namespace {

std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

// What the handler writes before it quits on a second Ctrl-C: set before it is installed,
// unchanged while it is.
char g_quit_line[256] = {0};
std::atomic<size_t> g_quit_length{0};
static_assert(std::atomic<size_t>::is_always_lock_free, "read in a signal handler");
// Where the command's answer is: a second Ctrl-C writes the quit line and exits (kArmed),
// waits for the answer to be out (kAnswering: recorded, acted on by Answer), or just exits.
enum Phase : int { kArmed, kAnswering, kAnswered };
std::atomic<int> g_phase{kArmed};
std::atomic<bool> g_quit_asked{false};
static_assert(std::atomic<int>::is_always_lock_free, "read in a signal handler");

int g_depth = 0;  // InterruptScopes alive
struct sigaction g_previous_int = {}, g_previous_term = {};

extern "C" void OnInterrupt(int) {
  if (!g_interrupted.exchange(true)) return;
  // (write(2) and _exit(2) are async-signal-safe; the line is one write.)
  const int phase = g_phase.load();
  if (phase == kAnswering) {
    g_quit_asked.store(true);  // the answer is being printed: it goes out first
    return;
  }
  const size_t length = phase == kArmed ? g_quit_length.exchange(0) : 0;
  if (length > 0) {
    const ssize_t written = write(STDOUT_FILENO, g_quit_line, length);
    (void)written;
  }
  _exit(130);
}

}  // namespace

InterruptScope::InterruptScope(const char* second_interrupt_line) {
  if (g_depth++ > 0) return;
  g_interrupted.store(false);
  g_quit_asked.store(false);
  g_phase.store(kArmed);
  g_quit_length.store(0);
  if (second_interrupt_line != nullptr) {
    const size_t length = std::min(std::strlen(second_interrupt_line), sizeof(g_quit_line) - 1);
    std::memcpy(g_quit_line, second_interrupt_line, length);
    g_quit_length.store(length);
  }
  struct sigaction interrupt = {};
  interrupt.sa_handler = OnInterrupt;
  interrupt.sa_flags = SA_RESTART;  // (it may land on any of Fast DDS's threads)
  sigemptyset(&interrupt.sa_mask);
  sigaction(SIGINT, &interrupt, &g_previous_int);
  sigaction(SIGTERM, &interrupt, &g_previous_term);  // (kill, a service manager): the same
}

InterruptScope::~InterruptScope() {
  if (--g_depth > 0) return;
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

bool Interrupted() { return g_interrupted.load(); }

void Answer(const std::function<void()>& print) {
  const bool guarded = g_depth == 1;
  if (guarded) g_phase.store(kAnswering);
  print();
  std::cout << std::flush;
  if (!guarded) return;
  g_phase.store(kAnswered);
  if (g_quit_asked.load()) _exit(130);  // a second Ctrl-C came while it was printed: now it is out
}

const char* QuitLine() {
  return "{\"status\": \"cancelled\", \"message\": \"interrupted twice (Ctrl-C): quit at once\"}\n";
}

client::ClientPlanReply PlanCancellable(client::PlanningClient* planner, client::ClientPlanRequest request,
                                        std::chrono::milliseconds timeout, const char* command,
                                        client::ProgressCallback progress) {
  if (request.request_id.empty()) request.request_id = std::string("fluentgrasp-") + command + "-" + std::to_string(getpid());
  const InterruptScope scope;
  if (Interrupted()) {  // a Ctrl-C in the command before its request: nothing is sent
    client::ClientPlanReply reply;
    reply.request_id = request.request_id;
    reply.status = client::ReplyStatus::kCancelled;
    reply.status_name = client::ToString(reply.status);
    reply.message = "interrupted (Ctrl-C) before the request was sent; nothing was sent";
    return reply;
  }
  std::future<client::ClientPlanReply> pending = planner->Plan(request, timeout, std::move(progress));
  bool cancel_sent = false;
  while (pending.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
    if (Interrupted() && !cancel_sent) {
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
  const InterruptScope scope;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool ready = false;
  while (!Interrupted() && !(ready = ready_within(std::chrono::milliseconds(50))) &&
         std::chrono::steady_clock::now() < deadline) {
  }
  *interrupted = Interrupted();
  return ready;
}

}  // namespace fg::cli
