#pragma once
// `fluentgrasp plan --local`: a request planned in this process by fluentgrasp-service's own
// pipeline (fg::service::InProcessPlanner): the client's wire adapter in, the service's checks,
// scenes, perception, task maps and planner, its reply adapter out. No DDS.

#include <functional>
#include <string>
#include <vector>

#include "fg/client/planning_client.h"

namespace fg::cli {

/// The reply the service would give to `request`; `taskmap_directory` the store ("" = the
/// default); `progress(iteration, total cost)` per iteration if set; `cancel()` true stops it
/// (the best motion so far, status cancelled).
/// `robot_files`: robot descriptions for the scenario "perceived".
/// @throws InputError for a robot description that does not load.
client::ClientPlanReply PlanInProcess(const client::ClientPlanRequest& request, const std::string& taskmap_directory,
                                      const std::vector<std::string>& robot_files,
                                      const std::function<void(int, double)>& progress,
                                      const std::function<bool()>& cancel = nullptr);

/// Ends the in-process planner of the last PlanInProcess(): a task-map build its request gave
/// up waiting for is finished and stored first. The CLI calls it after printing the reply (it
/// leaves through _Exit, which would drop the build).
void FinishInProcessPlanning();

}  // namespace fg::cli
