#pragma once
// A plan through the service that Ctrl-C cancels: `fluentgrasp plan` and `fluentgrasp execute`.

#include <chrono>
#include <functional>

#include "fg/client/planning_client.h"

namespace fg::cli {

/// Sends the request (with a request id of this process's if it has none) and waits for its
/// reply. A Ctrl-C meanwhile cancels it (PlanningClient::Cancel) and the reply, the best motion
/// so far, comes back as any other; a second Ctrl-C exits at once (status 130). `command`
/// names the command in the message on stderr.
client::ClientPlanReply PlanCancellable(client::PlanningClient* planner, client::ClientPlanRequest request,
                                        std::chrono::milliseconds timeout, const char* command,
                                        client::ProgressCallback progress = nullptr);

/// Waits up to `timeout` for `ready()` (polled every 50 ms); a Ctrl-C meanwhile ends the wait
/// (*interrupted set) instead of the process, so the command still answers (with --json, one
/// object). @returns ready() at the end.
bool WaitInterruptibly(const std::function<bool(std::chrono::milliseconds)>& ready_within,
                       std::chrono::milliseconds timeout, bool* interrupted);

}  // namespace fg::cli
