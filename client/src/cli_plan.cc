// `fluentgrasp plan`: plans the scenario's reach-and-grasp motion and reports status, cost
// terms, iterations, clearance and timing (readable summary or one JSON object).

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "fg/models/error.h"
#include "fg/models/scenario.h"
#include "fg/planning/planner.h"

namespace fg::cli {

void AddPlanCommand(CLI::App* app, PlanCommand* o) {
  CLI::App* cmd = app->add_subcommand("plan", "Plan a reach-and-grasp motion (in-process)");
  cmd->add_option("--scenario", o->scenario, "Scenario name (paper-basket)");
  cmd->add_option("--placement", o->placement, "Object placement: near, far or left");
  cmd->add_option("--optimizer", o->optimizer, "rprop or lbfgs")->check(CLI::IsMember({"rprop", "lbfgs"}));
  cmd->add_option("--gradient", o->gradient, "exact or first_order")
      ->check(CLI::IsMember({"exact", "first_order"}));
  cmd->add_option("--max-iterations", o->max_iterations, "Iteration limit");
  cmd->add_option("--time-budget", o->time_budget_s, "Wall-clock budget [s]; best so far at the end");
  cmd->add_flag("--history", o->history, "Include the per-iteration cost history");
  cmd->add_option("--trajectory-csv", o->trajectory_csv, "Write the joint trajectory (one row per step)");
  cmd->add_flag("--json", o->json, "Print one JSON object instead of a summary");
}

int RunPlan(const PlanCommand& o) {
  nlohmann::json out;
  planning::PlanResult result;
  std::shared_ptr<const models::Scenario> scenario_holder;
  const models::KinematicModel* scenario_model = nullptr;
  try {
    auto scenario = std::make_shared<const models::Scenario>(models::MakeScenario(o.scenario, o.placement));
    const planning::PlanningProblem problem = planning::MakeHandleTargetProblem(scenario);
    planning::PlannerOptions options;
    options.optimizer = o.optimizer == "lbfgs" ? planning::OptimizerType::kLbfgs : planning::OptimizerType::kRprop;
    options.gradient = o.gradient == "first_order" ? planning::GradientMode::kFirstOrder
                                                   : planning::GradientMode::kExact;
    options.max_iterations = o.max_iterations;
    options.time_budget_s = o.time_budget_s;
    result = planning::Plan(problem, options);
    scenario_holder = scenario;
    scenario_model = &scenario->model;
    out["scenario"] = scenario->name;
    out["placement"] = scenario->placement;
  } catch (const InputError& e) {
    result.status = planning::PlanStatus::kInvalidInput;
    result.message = e.what();
  }
  out["status"] = planning::ToString(result.status);
  out["message"] = result.message;
  out["iterations"] = result.iterations;
  out["plan_time_ms"] = result.plan_time_ms;
  out["min_clearance_m"] = result.min_clearance_m;
  out["min_clearance_pair"] = result.min_clearance_pair;
  out["target_error"] = result.target_error;
  out["target_residual"] = std::vector<double>(result.target_residual.data(),
                                               result.target_residual.data() + result.target_residual.size());
  out["cost"] = result.cost;
  nlohmann::json costs = nlohmann::json::object();
  for (size_t i = 0; i < result.term_names.size(); ++i) costs[result.term_names[i]] = result.term_values[i];
  out["costs"] = costs;
  out["optimizer"] = o.optimizer;
  out["gradient"] = o.gradient;
  out["timing_ms"] = {{"forward_mean", result.forward_ms},
                      {"backward_mean", result.backward_ms},
                      {"forward_passes", result.forward_passes},
                      {"backward_passes", result.backward_passes}};
  if (result.attractors.size() > 0) {
    out["task_layout"] = result.task_layout;
    nlohmann::json attractors = nlohmann::json::array();
    for (int k = 0; k < result.attractors.cols(); ++k) {
      attractors.push_back(std::vector<double>(result.attractors.col(k).data(),
                                               result.attractors.col(k).data() + result.attractors.rows()));
    }
    out["attractors"] = attractors;
  }
  if (result.q_trajectory.cols() > 0 && scenario_model != nullptr) {
    nlohmann::json final_q = nlohmann::json::object();
    for (int i = 0; i < result.q_trajectory.rows(); ++i) {
      final_q[scenario_model->dof(i).name] = result.q_trajectory(i, result.q_trajectory.cols() - 1);
    }
    out["final_configuration"] = final_q;
  }
  if (o.history) {
    nlohmann::json history = nlohmann::json::array();
    for (const auto& rec : result.history) {
      nlohmann::json terms = nlohmann::json::object();
      for (size_t i = 0; i < result.term_names.size(); ++i) terms[result.term_names[i]] = rec.terms[i];
      history.push_back({{"iteration", rec.iteration}, {"total", rec.total}, {"time_ms", rec.time_ms}, {"costs", terms}});
    }
    out["history"] = history;
  }
  if (!o.trajectory_csv.empty() && result.q_trajectory.size() > 0) {
    std::ofstream csv(o.trajectory_csv);
    for (int t = 0; t < result.q_trajectory.cols(); ++t) {
      csv << t * result.dt_s;
      for (int i = 0; i < result.q_trajectory.rows(); ++i) csv << "," << result.q_trajectory(i, t);
      csv << "\n";
    }
  }
  const bool ok = result.status == planning::PlanStatus::kSuccess;
  if (o.json) {
    std::cout << out.dump() << "\n";
  } else {
    std::cout << "plan " << o.scenario << " (" << o.placement << "): " << out["status"].get<std::string>()
              << "\n  " << result.message << "\n";
    if (!result.term_names.empty()) {
      std::cout << "  costs:";
      for (size_t i = 0; i < result.term_names.size(); ++i) {
        std::cout << " " << result.term_names[i] << "=" << result.term_values[i];
      }
      std::cout << "\n  plan time " << result.plan_time_ms << " ms (forward pass " << result.forward_ms
                << " ms, backward pass " << result.backward_ms << " ms)\n";
    }
  }
  return ok ? 0 : 1;
}

}  // namespace fg::cli
