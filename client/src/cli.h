#pragma once
// The `fluentgrasp` command line: one function per subcommand, each returning an exit code.

#include <CLI/CLI.hpp>
#include <string>

namespace fg::cli {

/// Options of `fluentgrasp models`.
struct ModelsCommand {
  std::string scenario = "paper-basket";
  std::string placement = "near";
  std::string urdf;          // a user's URDF instead of a scenario
  bool floating_base = false;
  bool json = false;
};
void AddModelsCommand(CLI::App* app, ModelsCommand* options);
int RunModels(const ModelsCommand& options);

}  // namespace fg::cli

namespace fg::cli {

/// Options of `fluentgrasp plan` (in-process planner until the service exists).
struct PlanCommand {
  std::string scenario = "paper-basket";
  std::string placement = "near";
  std::string optimizer = "rprop";
  std::string gradient = "exact";
  int max_iterations = 150;
  double time_budget_s = 10.0;
  bool json = false;
  bool history = false;
  std::string trajectory_csv;  // write q_t per step
};
void AddPlanCommand(CLI::App* app, PlanCommand* options);
int RunPlan(const PlanCommand& options);

}  // namespace fg::cli
