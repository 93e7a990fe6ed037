#pragma once
// Ctrl-C for the CLI's long commands (`plan`, `execute`, `demo`): it stops the command's wait or
// request and the command still answers (with --json, one object), instead of killing it.

#include <chrono>
#include <functional>

#include "fg/client/planning_client.h"

namespace fg::cli {

/// While one lives, a Ctrl-C (SIGINT, and SIGTERM alike) sets Interrupted() instead of ending
/// the process — in the gaps
/// between the waits below too, where the next one sees it — and a second Ctrl-C exits at once
/// (status 130), writing `second_interrupt_line` to stdout first if given (a --json command's
/// one object). Scopes nest: the outermost installs the handler, clears the flag and names the
/// line; the handler before it is back when it ends. Not thread-safe: the command's thread.
class InterruptScope {
 public:
  explicit InterruptScope(const char* second_interrupt_line = nullptr);
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};

/// Whether a Ctrl-C came in the current (outermost) InterruptScope.
bool Interrupted();

/// Prints the command's answer with `print` and flushes it: a second Ctrl-C meanwhile waits
/// for it to be out (then quits), one after it quits at once — never a second object, never
/// none. Only the outermost scope's command's answer is guarded so (`demo`'s, not that of the
/// `execute` it runs inside its own answer: that one is printed as it comes).
void Answer(const std::function<void()>& print);

/// The one JSON line a --json command prints when a second Ctrl-C quits it.
const char* QuitLine();

/// Sends the request (with a request id of this process's if it has none) and waits for its
/// reply. A Ctrl-C meanwhile cancels it (PlanningClient::Cancel) and the reply, the best motion
/// so far, comes back as any other; one before the call sends nothing and answers kCancelled.
/// `command` names the command in the message on stderr.
client::ClientPlanReply PlanCancellable(client::PlanningClient* planner, client::ClientPlanRequest request,
                                        std::chrono::milliseconds timeout, const char* command,
                                        client::ProgressCallback progress = nullptr);

/// Waits up to `timeout` for `ready_within(slice)` (50 ms slices); a Ctrl-C, meanwhile or
/// before, ends the wait (*interrupted set) instead of the process. @returns whether it became
/// ready.
bool WaitInterruptibly(const std::function<bool(std::chrono::milliseconds)>& ready_within,
                       std::chrono::milliseconds timeout, bool* interrupted);

}  // namespace fg::cli
