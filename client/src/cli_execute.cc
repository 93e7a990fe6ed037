// `fluentgrasp execute`: takes the robot's latest state (and with --use-cloud its latest camera
// cloud), asks fluentgrasp-service for a plan from there, sends the plan's attractors to the
// robot and prints its execution report: a readable summary or one JSON object. Exit 0 only
// when the robot reports success.

#include "cli_execute.h"

#include "cli.h"
#include "cli_cancel.h"
#include "cli_json.h"

#include <unistd.h>

#include <chrono>
#include <future>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "fg/client/planning_client.h"
#include "fg/client/robot_client.h"
#include "fg/models/error.h"
#include "fg/models/scenario.h"
#include "fg/planning/planner.h"
#include "fg/idl/wire.h"
#include "json_out.h"

namespace fg::cli {
namespace {

using std::chrono::milliseconds;

milliseconds Ms(double s) { return milliseconds(static_cast<long long>(s * 1000.0)); }

std::string Seconds(double s) {
  std::ostringstream out;
  out << s << " s";
  return out.str();
}

int CountFinite(const client::PointCloud& c) {
  int n = 0;
  for (size_t i = 0; i + 12 <= c.data.size(); i += c.point_step == 0 ? c.data.size() : c.point_step) {
    float p[3];
    std::memcpy(p, c.data.data() + i, sizeof(p));
    n += std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  }
  return n;
}

nlohmann::json PlanJson(const client::ClientPlanReply& r) {
  nlohmann::json out = {{"status", r.status_name.empty() ? client::ToString(r.status) : r.status_name},
          {"message", r.message},
          {"service_id", r.service_id},
          {"iterations", r.iterations},
          {"plan_time_ms", r.plan_time_ms},
          {"round_trip_ms", r.round_trip_ms},
          {"min_clearance_m", r.min_clearance_m},
          {"min_clearance_pair", r.min_clearance_pair},
          {"target_error", r.target_error}};
  if (r.perception.present) out["perception"] = PerceptionJson(r.perception);
  if (r.grasp.used_task_map) {
    out["cluster"] = r.grasp.cluster;
    out["grasp_quality"] = r.grasp.grasp_quality;
    out["force_closure"] = r.grasp.force_closure;
    out["taskmap_cache_hit"] = r.grasp.taskmap_cache_hit;
    out["final_grasp"] = {{"checked", r.grasp.final_grasp_checked},
                          {"force_closure", r.grasp.final_force_closure},
                          {"quality", r.grasp.final_quality},
                          {"contacts", r.grasp.final_contacts},
                          {"message", r.grasp.final_grasp_message}};
  }
  return out;
}

nlohmann::json ExecutionJson(const client::ExecutionResult& r) {
  return {{"status", client::ToString(r.status)},
          {"success", r.ok()},
          {"message", r.message},
          {"robot", r.robot},
          {"collisions", r.collisions},
          {"min_clearance_m", r.min_clearance_m},
          {"min_clearance_pair", r.min_clearance_pair},
          {"grasped", r.grasped},
          // As in the plan's JSON and the robot-sim's: whether the grasp closes; its ε apart.
          {"force_closure", r.force_closure > 0.0},
          {"epsilon", r.force_closure},
          {"execution_time_s", r.execution_time_s},
          {"round_trip_ms", r.round_trip_ms}};
}

}  // namespace

void AddExecuteCommand(CLI::App* app, ExecuteCommand* o) {
  CLI::App* cmd = app->add_subcommand(
      "execute", "Plan from a running fluentgrasp-robot-sim's state and have the robot execute it");
  cmd->add_option("--scenario", o->scenario, ScenarioHelp() + " (the robot-sim's)");
  cmd->add_option("--placement", o->placement, PlacementHelp());
  o->domain = idl::DomainFromEnvironment(0, nullptr);  // a broken value is refused in main
  cmd->add_option("--domain", o->domain, "DDS domain id (default $FG_DOMAIN_ID or 0)")->check(CLI::Range(0, 232));
  cmd->add_option("--profile", o->profile, "Fast DDS XML profile file (e.g. deploy/profiles/localhost.xml)");
  cmd->add_option("--wait", o->wait_s, "Seconds to wait for the robot, the service and a cloud")
      ->check(FiniteRange(0.0, 600.0));
  cmd->add_option("--time-budget", o->time_budget_s, "Planning budget [s]")->check(FiniteRange(0.001, 600.0));
  cmd->add_option("--max-iterations", o->max_iterations, "Planner iteration limit")->check(CLI::Range(1, 100000));
  cmd->add_option("--timeout", o->timeout_s, "Seconds to wait for the execution report")
      ->check(FiniteRange(0.001, 3600.0));
  cmd->add_option("--goal", o->goal,
                  "taskmap: the grasp chosen from the object's task map with the motion; fixed: the "
                  "scenario's reference grasp")
      ->check(CLI::IsMember({"taskmap", "fixed"}))
      ->capture_default_str();
  cmd->add_flag("--all-clusters", o->all_clusters, "Optimize from every reachable cluster and keep the best");
  cmd->add_flag("--use-cloud", o->use_cloud, "Send the robot's latest camera cloud with the plan request");
  cmd->add_flag("--execute-any", o->execute_any,
                "Execute the plan's attractors even if the planner did not succeed (e.g. its time budget ran out)");
  cmd->add_flag("--json", o->json, "Print one JSON object instead of a summary");
}

int RunExecute(const ExecuteCommand& o) {
  // Ctrl-C from here on ends the command's wait and it answers (cli_cancel.h).
  const InterruptScope interrupts(o.json ? QuitLine() : nullptr);
  nlohmann::json out = {{"scenario", o.scenario}, {"placement", o.placement}};
  // The error's name for "status": no_robot, no_service, no_cloud, or the plan's own status.
  auto fail = [&](const std::string& stage, const std::string& message, std::string status = "") {
    if (status.empty())
      status = stage == "robot"     ? "no_robot"
               : stage == "service" ? "no_service"
               : stage == "camera"  ? "no_cloud"
                                    : stage + "_failed";
    out["status"] = status;
    out["message"] = message;
    out["error"] = {{"stage", stage}, {"message", message}};
    Answer([&] {
      if (o.json) {
        std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
      } else {
        std::cerr << "fluentgrasp execute: " << stage << ": " << message << "\n";
      }
    });
    return 1;
  };
  client::RobotClientOptions robot_options;
  robot_options.domain_id = o.domain;
  robot_options.profile_file = o.profile;
  // Names (and so request ids) unique per run: several CLIs may share a robot and a service.
  const std::string name = "fluentgrasp-cli-" + std::to_string(getpid());
  robot_options.name = name;
  robot_options.subscribe_camera = o.use_cloud;
  // A robot of the scenario's kind: another robot-sim on the domain (an arm beside a humanoid)
  // is not this command's.
  try {
    robot_options.robot = models::ScenarioRobot(o.scenario);
  } catch (const InputError& e) {
    return fail("options", e.what(), "invalid_options");
  }
  robot_options.shm_segment_bytes = SegmentFor(0);  // execute requests only
  client::RobotClient robot(robot_options);
  client::ClientOptions plan_options;
  plan_options.domain_id = o.domain;
  plan_options.profile_file = o.profile;
  plan_options.name = name;
  // With the robot's camera cloud in the request: the profile's segment (room for clouds).
  plan_options.shm_segment_bytes = o.use_cloud ? 0 : SegmentFor(0);
  client::PlanningClient planner(plan_options);

  // Ctrl-C while waiting ends the wait, and the command still answers.
  bool interrupted = false;
  const bool robot_found =
      WaitInterruptibly([&](std::chrono::milliseconds slice) { return robot.WaitForRobot(slice); },
                        Ms(o.wait_s), &interrupted);
  if (interrupted)
    return fail("robot", "interrupted (Ctrl-C) while waiting for a robot", "cancelled");
  if (!robot_found) {
    const std::string why = robot.IncompatibleRobot();
    return fail("robot", "no fluentgrasp-robot-sim answered on DDS domain " + std::to_string(o.domain) + " within " +
                             Seconds(o.wait_s) + (why.empty() ? "" : " (" + why + ")"));
  }
  const bool service_found = WaitInterruptibly(
      [&](std::chrono::milliseconds slice) { return planner.WaitForService(slice); }, Ms(o.wait_s),
      &interrupted);
  if (interrupted)
    return fail("service", "interrupted (Ctrl-C) while waiting for a service", "cancelled");
  if (!service_found) {
    const std::string why = planner.stats().incompatible_why;
    return fail("service", "no fluentgrasp-service answered on DDS domain " + std::to_string(o.domain) + " within " +
                               Seconds(o.wait_s) + (why.empty() ? "" : " (" + why + ")"));
  }
  // A robot still executing an order (another client's) moves on: planned from where it stops.
  bool idle = WaitInterruptibly(
      [&](std::chrono::milliseconds slice) {
        const std::optional<client::RobotStateInfo> s = robot.LatestState();
        if (s && !s->executing) return true;
        std::this_thread::sleep_for(slice);
        return false;
      },
      Ms(o.wait_s), &interrupted);
  if (interrupted) return fail("robot", "interrupted (Ctrl-C) while waiting for the robot to finish its execution", "cancelled");
  const std::optional<client::RobotStateInfo> state = robot.LatestState();
  if (!state) return fail("robot", "the robot's state is gone");
  if (!idle) {
    return fail("robot", "the robot is still executing " + (state->request_id.empty() ? std::string("an order") : "\"" + state->request_id + "\"") +
                             " after " + Seconds(o.wait_s) + " (--wait)", "robot_busy");
  }
  client::ClientPlanRequest request;
  request.scenario = o.scenario;
  request.placement = o.placement;
  request.robot = state->robot;
  request.start_dof_names = state->dof_names;
  request.q_start = state->q;
  request.options.time_budget_s = o.time_budget_s;
  request.options.max_iterations = o.max_iterations;
  request.options.goal = o.goal;
  request.options.all_clusters = o.all_clusters;
  if (o.use_cloud) {
    if (!robot.LatestCloud()) {
      const bool heard = WaitInterruptibly(
          [&](std::chrono::milliseconds slice) { return robot.WaitForCloud(slice); }, Ms(o.wait_s), &interrupted);
      if (interrupted) return fail("camera", "interrupted (Ctrl-C) while waiting for the robot's camera cloud", "cancelled");
      if (!heard) {
        return fail("camera", "no camera cloud from the robot within " + Seconds(o.wait_s) +
                                  " (is its --camera-hz 0?)");
      }
    }
    request.cloud = robot.LatestCloud();
    if (!request.cloud) return fail("camera", "the robot was lost before its camera cloud was read");
    out["cloud"] = {{"width", request.cloud->width},
                    {"height", request.cloud->height},
                    {"bytes", request.cloud->data.size()},
                    {"finite_points", CountFinite(*request.cloud)},
                    {"frame_id", request.cloud->frame_id}};
  }

  const client::ClientPlanReply plan = PlanCancellable(&planner, request, Ms(o.time_budget_s + 30.0), "execute");
  out["plan"] = PlanJson(plan);
  if (!o.json) {
    std::cout << "plan " << o.scenario << " (" << o.placement << ") from the robot's state"
              << (o.use_cloud ? " and camera cloud" : "") << ": " << out["plan"]["status"].get<std::string>()
              << ", " << plan.iterations << " iterations, " << plan.plan_time_ms << " ms, min clearance "
              << plan.min_clearance_m * 1000.0 << " mm\n  " << plan.message << "\n";
  }
  // Ctrl-C while planning (or since): nothing is sent to the robot, whatever came back.
  if (Interrupted()) {
    return fail("plan", "interrupted (Ctrl-C) while planning; nothing was sent to the robot (" + plan.message + ")",
                "cancelled");
  }
  if (plan.attractors.size() == 0) return fail("plan", "no plan to execute: " + plan.message, plan.status_name);
  // A plan that did not succeed (timeout, in collision, off the map …) is not sent to the robot
  // unless asked for: its best attractors may run the arm into the table.
  if (!plan.ok() && !o.execute_any) {
    return fail("plan", "not executed: the plan ended " + plan.status_name + " (" + plan.message +
                            "); --execute-any executes it anyway",
                plan.status_name);
  }

  // To the robot planned from (the client may have taken another since, if it was lost).
  client::ExecuteOrder order = client::OrderFromPlan(plan);
  order.robot = state->address;
  order.request_id = robot.name() + "-execute";  // known here, for a Ctrl-C to cancel it by
  std::future<client::ExecutionResult> executing = robot.Execute(order, Ms(o.timeout_s));
  // Ctrl-C while the robot executes cancels the order: the robot stops where it is and reports
  // (awaited up to 3 s), and the command answers.
  const bool reported = WaitInterruptibly(
      [&](std::chrono::milliseconds slice) { return executing.wait_for(slice) == std::future_status::ready; },
      Ms(o.timeout_s + 5.0), &interrupted);
  // (A report that came with the Ctrl-C is the execution's answer, whatever it says.)
  std::optional<client::ExecutionResult> finished;
  if (interrupted && !reported) {
    const bool cancelling = robot.Cancel(order.request_id);
    if (executing.wait_for(std::chrono::seconds(3)) != std::future_status::ready) {
      return fail("execution", std::string("interrupted (Ctrl-C) while the robot executes the plan: ") +
                                   (cancelling ? "cancelled at the robot, whose report did not come within 3 s"
                                               : "the order could not be cancelled (the robot takes no cancels)"),
                  "cancelled");
    }
    finished = executing.get();
    if (finished->message.rfind("cancelled by the client", 0) == 0) {
      out["execution"] = ExecutionJson(*finished);
      return fail("execution", "interrupted (Ctrl-C) while the robot executes the plan: " + finished->message,
                  "cancelled");
    }
  }
  const client::ExecutionResult result = finished ? *finished : executing.get();
  out["execution"] = ExecutionJson(result);
  out["status"] = client::ToString(result.status);
  out["message"] = result.message;
  Answer([&] {
    if (o.json) {
      std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    } else {
      std::cout << "execute on " << result.robot << ": " << client::ToString(result.status)
                << "\n  " << result.message << "\n  grasped " << (result.grasped ? "yes" : "no")
                << ", force closure " << result.force_closure << ", " << result.collisions
                << " collisions, min clearance " << result.min_clearance_m * 1000.0 << " mm ("
                << result.min_clearance_pair << "), " << result.execution_time_s << " s executed\n";
    }
  });
  return result.ok() ? 0 : 1;
}

}  // namespace fg::cli
