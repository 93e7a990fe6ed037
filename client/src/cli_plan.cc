// `fluentgrasp plan`: plans the scenario's reach-and-grasp motion — through a running
// fluentgrasp-service (default) or in this process (--local) — and reports status, cost
// terms, iterations, clearance and timing: a readable summary or one JSON object, the same
// JSON either way.

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "fg/client/planning_client.h"
#include "fg/models/error.h"
#include "fg/models/scenario.h"
#include "fg/planning/planner.h"

namespace fg::cli {
namespace {

// A one-line progress bar on stderr, redrawn in place.
void DrawProgress(int iteration, int max_iterations, double total) {
  const int width = 30;
  const int filled = max_iterations > 0 ? std::min(width, width * iteration / max_iterations) : 0;
  std::cerr << "\r  [" << std::string(filled, '#') << std::string(width - filled, ' ') << "] iteration "
            << iteration << "/" << max_iterations << ", cost " << total << "      " << std::flush;
}

// The in-process planner's result in the client's reply form, so both paths print alike.
client::ClientPlanReply FromLocal(const planning::PlanResult& r, const models::Scenario* scenario) {
  client::ClientPlanReply out;
  const std::string status = planning::ToString(r.status);
  out.status_name = status;
  for (int s = 0; s <= static_cast<int>(client::ReplyStatus::kProtocolError); ++s) {
    if (status == client::ToString(static_cast<client::ReplyStatus>(s))) {
      out.status = static_cast<client::ReplyStatus>(s);
    }
  }
  out.message = r.message;
  out.service_id = "local";
  out.iterations = r.iterations;
  out.plan_time_ms = r.plan_time_ms;
  out.cost = r.cost;
  out.term_names = r.term_names;
  out.term_values = r.term_values;
  for (const auto& h : r.history) out.history.push_back({h.iteration, h.total, h.terms, h.time_ms});
  out.task_layout = r.task_layout;
  out.attractors = r.attractors;
  out.dt_s = r.dt_s;
  out.q_trajectory = r.q_trajectory;
  out.duration_s = r.q_trajectory.cols() > 0 ? r.dt_s * (r.q_trajectory.cols() - 1) : 0.0;
  if (scenario != nullptr) {
    for (const auto& d : scenario->model.dofs()) out.dof_names.push_back(d.name);
  }
  out.min_clearance_m = r.min_clearance_m;
  out.min_clearance_pair = r.min_clearance_pair;
  out.target_error = r.target_error;
  out.target_residual = r.target_residual;
  out.timings_ms = {{"forward_mean", r.forward_ms}, {"backward_mean", r.backward_ms}};
  out.forward_passes = r.forward_passes;
  out.backward_passes = r.backward_passes;
  return out;
}

nlohmann::json ToJson(const client::ClientPlanReply& r, const PlanCommand& o) {
  nlohmann::json out;
  out["status"] = r.status_name.empty() ? client::ToString(r.status) : r.status_name;
  out["message"] = r.message;
  out["scenario"] = o.scenario;
  out["placement"] = o.placement;
  out["service_id"] = r.service_id;
  out["iterations"] = r.iterations;
  out["plan_time_ms"] = r.plan_time_ms;
  out["min_clearance_m"] = r.min_clearance_m;
  out["min_clearance_pair"] = r.min_clearance_pair;
  out["target_error"] = r.target_error;
  out["target_residual"] = std::vector<double>(r.target_residual.data(),
                                               r.target_residual.data() + r.target_residual.size());
  out["cost"] = r.cost;
  nlohmann::json costs = nlohmann::json::object();
  for (size_t i = 0; i < r.term_names.size() && i < r.term_values.size(); ++i) {
    costs[r.term_names[i]] = r.term_values[i];
  }
  out["costs"] = costs;
  out["optimizer"] = o.optimizer;
  out["gradient"] = o.gradient;
  nlohmann::json timing = {{"forward_passes", r.forward_passes}, {"backward_passes", r.backward_passes}};
  for (const auto& t : r.timings_ms) timing[t.stage] = t.ms;
  out["timing_ms"] = timing;
  if (r.attractors.size() > 0) {
    out["task_layout"] = r.task_layout;
    nlohmann::json attractors = nlohmann::json::array();
    for (int k = 0; k < r.attractors.cols(); ++k) {
      attractors.push_back(std::vector<double>(r.attractors.col(k).data(),
                                               r.attractors.col(k).data() + r.attractors.rows()));
    }
    out["attractors"] = attractors;
  }
  if (r.q_trajectory.cols() > 0 && static_cast<int>(r.dof_names.size()) == r.q_trajectory.rows()) {
    nlohmann::json final_q = nlohmann::json::object();
    for (int i = 0; i < r.q_trajectory.rows(); ++i) {
      final_q[r.dof_names[i]] = r.q_trajectory(i, r.q_trajectory.cols() - 1);
    }
    out["final_configuration"] = final_q;
  }
  if (o.history) {
    nlohmann::json history = nlohmann::json::array();
    for (const auto& rec : r.history) {
      nlohmann::json terms = nlohmann::json::object();
      for (size_t i = 0; i < r.term_names.size() && i < rec.terms.size(); ++i) terms[r.term_names[i]] = rec.terms[i];
      history.push_back({{"iteration", rec.iteration}, {"total", rec.total}, {"time_ms", rec.time_ms}, {"costs", terms}});
    }
    out["history"] = history;
  }
  return out;
}

client::ClientPlanReply PlanLocal(const PlanCommand& o) {
  try {
    auto scenario = std::make_shared<const models::Scenario>(models::MakeScenario(o.scenario, o.placement));
    const planning::PlanningProblem problem = planning::MakeHandleTargetProblem(scenario);
    planning::PlannerOptions options;
    options.optimizer = o.optimizer == "lbfgs" ? planning::OptimizerType::kLbfgs : planning::OptimizerType::kRprop;
    options.gradient = o.gradient == "first_order" ? planning::GradientMode::kFirstOrder
                                                   : planning::GradientMode::kExact;
    options.max_iterations = o.max_iterations;
    options.time_budget_s = o.time_budget_s;
    const bool bar = o.progress && !o.json;
    const planning::PlanResult result = planning::Plan(
        problem, options, nullptr, [&](const planning::IterationRecord& rec) {
          if (bar) DrawProgress(rec.iteration, o.max_iterations, rec.total);
        });
    if (bar) std::cerr << "\n";
    return FromLocal(result, scenario.get());
  } catch (const InputError& e) {
    planning::PlanResult failed;
    failed.status = planning::PlanStatus::kInvalidInput;
    failed.message = e.what();
    return FromLocal(failed, nullptr);
  }
}

client::ClientPlanReply PlanRemote(const PlanCommand& o) {
  client::ClientOptions options;
  options.domain_id = o.domain;
  options.profile_file = o.profile;
  options.name = "fluentgrasp-cli";
  client::PlanningClient planning_client(options);
  client::ClientPlanReply reply;
  if (!planning_client.WaitForService(std::chrono::milliseconds(static_cast<int>(o.wait_s * 1000)))) {
    reply.status = client::ReplyStatus::kNoService;
    reply.status_name = client::ToString(reply.status);
    reply.message = "no fluentgrasp-service answered on DDS domain " + std::to_string(o.domain) +
                    " within " + std::to_string(o.wait_s) +
                    " s (start one, or plan in this process with --local)";
    return reply;
  }
  client::ClientPlanRequest request;
  request.scenario = o.scenario;
  request.placement = o.placement;
  request.options.optimizer = o.optimizer;
  request.options.gradient = o.gradient;
  request.options.max_iterations = o.max_iterations;
  request.options.time_budget_s = o.time_budget_s;
  const bool bar = o.progress && !o.json;
  const auto timeout = std::chrono::milliseconds(static_cast<int>((o.time_budget_s + 30.0) * 1000));
  reply = planning_client
              .Plan(request, timeout,
                    [&](const client::PlanProgress& p) {
                      if (bar) DrawProgress(p.iteration, p.max_iterations, p.total);
                    })
              .get();
  if (bar) std::cerr << "\n";
  return reply;
}

}  // namespace

void AddPlanCommand(CLI::App* app, PlanCommand* o) {
  CLI::App* cmd = app->add_subcommand(
      "plan", "Plan a reach-and-grasp motion through a running fluentgrasp-service (or --local)");
  cmd->add_option("--scenario", o->scenario, "Scenario name (paper-basket)");
  cmd->add_option("--placement", o->placement, "Object placement: near, far or left");
  cmd->add_option("--optimizer", o->optimizer, "rprop or lbfgs")->check(CLI::IsMember({"rprop", "lbfgs"}));
  cmd->add_option("--gradient", o->gradient, "exact or first_order")
      ->check(CLI::IsMember({"exact", "first_order"}));
  cmd->add_option("--max-iterations", o->max_iterations, "Iteration limit")->check(CLI::Range(1, 100000));
  cmd->add_option("--time-budget", o->time_budget_s, "Wall-clock budget [s]; best so far at the end")
      ->check(CLI::Range(0.001, 600.0));
  cmd->add_flag("--local", o->local, "Run the planner in this process instead of asking the service");
  const char* domain = std::getenv("FG_DOMAIN_ID");
  if (domain != nullptr) o->domain = std::atoi(domain);
  cmd->add_option("--domain", o->domain, "DDS domain id (default $FG_DOMAIN_ID or 0)")->check(CLI::Range(0, 232));
  cmd->add_option("--profile", o->profile, "Fast DDS XML profile file (e.g. deploy/profiles/localhost.xml)");
  cmd->add_option("--wait", o->wait_s, "Seconds to wait for the service to be matched");
  cmd->add_flag("--history", o->history, "Include the per-iteration cost history");
  cmd->add_flag("!--no-progress", o->progress, "No progress bar");
  cmd->add_option("--trajectory-csv", o->trajectory_csv, "Write the joint trajectory (one row per step)");
  cmd->add_flag("--json", o->json, "Print one JSON object instead of a summary");
}

int RunPlan(const PlanCommand& o) {
  const client::ClientPlanReply reply = o.local ? PlanLocal(o) : PlanRemote(o);
  const nlohmann::json out = ToJson(reply, o);
  if (!o.trajectory_csv.empty() && reply.q_trajectory.size() > 0) {
    std::ofstream csv(o.trajectory_csv);
    for (int t = 0; t < reply.q_trajectory.cols(); ++t) {
      csv << t * reply.dt_s;
      for (int i = 0; i < reply.q_trajectory.rows(); ++i) csv << "," << reply.q_trajectory(i, t);
      csv << "\n";
    }
  }
  if (o.json) {
    std::cout << out.dump() << "\n";
  } else {
    std::cout << "plan " << o.scenario << " (" << o.placement << ") by " << reply.service_id << ": "
              << out["status"].get<std::string>() << "\n  " << reply.message << "\n";
    if (!reply.term_names.empty()) {
      std::cout << "  costs:";
      for (size_t i = 0; i < reply.term_names.size() && i < reply.term_values.size(); ++i) {
        std::cout << " " << reply.term_names[i] << "=" << reply.term_values[i];
      }
      std::cout << "\n  " << reply.iterations << " iterations, plan time " << reply.plan_time_ms
                << " ms, minimum clearance " << reply.min_clearance_m * 1000.0 << " mm\n";
    }
  }
  return reply.ok() ? 0 : 1;
}

}  // namespace fg::cli
