#include "cli_local.h"

#include <memory>

#include "client/translation.h"
#include "fg/service/in_process.h"

namespace fg::cli {
namespace {

std::unique_ptr<service::InProcessPlanner> planner;  // the last PlanInProcess's

}  // namespace

void FinishInProcessPlanning() { planner.reset(); }

client::ClientPlanReply PlanInProcess(const client::ClientPlanRequest& request, const std::string& taskmap_directory,
                                      const std::vector<std::string>& robot_files,
                                      const std::function<void(int, double)>& progress,
                                      const std::function<bool()>& cancel) {
  idl::PlanRequest wire;
  const std::string id = request.request_id.empty() ? "local" : request.request_id;
  client::TranslateRequest(request, id, "fluentgrasp-cli", "", static_cast<bool>(progress), &wire);
  // Kept until FinishInProcessPlanning(): a task map the request gave up waiting for (its
  // budget) is finished and stored then, after the reply is printed, not before it.
  planner = std::make_unique<service::InProcessPlanner>(taskmap_directory);
  for (const std::string& file : robot_files) planner->AddRobot(file);
  idl::PlanReply reply;
  planner->Plan(&wire, &reply, "local", progress, cancel);
  return client::TranslateReply(reply);
}

}  // namespace fg::cli
