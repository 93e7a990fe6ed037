#pragma once
// `fluentgrasp execute`: the robot's state (and camera cloud) → the service → a plan → the
// robot executes it → its report.

#include <CLI/CLI.hpp>
#include <string>

namespace fg::cli {

struct ExecuteCommand {
  std::string scenario = "paper-basket";
  std::string placement = "near";  // must be the robot-sim's
  int domain = 0;
  std::string profile;
  double wait_s = 10.0;          // for the robot, the service and (with use_cloud) a cloud
  double time_budget_s = 10.0;   // of the plan
  int max_iterations = 150;
  double timeout_s = 120.0;      // for the execution report
  std::string goal = "taskmap";    // "taskmap" or "fixed" (PlanRequestOptions::goal)
  bool all_clusters = false;
  bool use_cloud = false;        // put the robot's latest camera cloud into the request
  bool execute_any = false;      // execute a plan that did not succeed (its best attractors) too
  bool json = false;
};
void AddExecuteCommand(CLI::App* app, ExecuteCommand* options);
int RunExecute(const ExecuteCommand& options);

}  // namespace fg::cli
