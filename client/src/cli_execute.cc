// `fluentgrasp execute`: takes the robot's latest state (and with --use-cloud its latest camera
// cloud), asks fluentgrasp-service for a plan from there, sends the plan's attractors to the
// robot and prints its execution report: a readable summary or one JSON object. Exit 0 only
// when the robot reports success.

#include "cli_execute.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fg/client/planning_client.h"
#include "fg/client/robot_client.h"
#include "fg/models/scenario.h"
#include "fg/planning/planner.h"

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
  return {{"status", r.status_name.empty() ? client::ToString(r.status) : r.status_name},
          {"message", r.message},
          {"service_id", r.service_id},
          {"iterations", r.iterations},
          {"plan_time_ms", r.plan_time_ms},
          {"round_trip_ms", r.round_trip_ms},
          {"min_clearance_m", r.min_clearance_m},
          {"min_clearance_pair", r.min_clearance_pair},
          {"target_error", r.target_error}};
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
          {"force_closure", r.force_closure},
          {"execution_time_s", r.execution_time_s},
          {"round_trip_ms", r.round_trip_ms}};
}

// The scenario's reference grasp of the top bar's centre (planning::MakeHandleTargetProblem:
// the palm 3.5 cm in front of the bar's axis, its grasp axis y along the bar) as an explicit
// target, approached as `approach` says. The reference fixes the grasp axis and leaves the
// palm's facing free: from the hanging start posture the planner reaches it with the palm
// turned away from the bar (the back of the hand against it), where no grasp is possible. With
// the grasp axis reversed the hanging hand arrives with its palm toward the bar:
//  - "below": the palm 3.5 cm below the bar's axis, facing up (5° toward the robot's front),
//    inside the handle's arch: the inner side of the handle, as the paper grasps it near the
//    robot; the fingers close over the bar;
//  - "front": the palm 3.5 cm in front of the bar's axis.
void ApproachTarget(const ExecuteCommand& o, client::ClientPlanRequest* request) {
  auto scenario = std::make_shared<const models::Scenario>(models::MakeScenario(o.scenario, o.placement));
  const planning::PlanningProblem p = planning::MakeHandleTargetProblem(scenario);
  models::KinematicState state(scenario->model);
  state.Update(scenario->q_start);
  const Eigen::Matrix3d R_OW = state.X_WB(scenario->object).linear().transpose();
  const std::vector<std::string> layout = scenario->task.ComponentNames();
  const int position = scenario->task.offset(scenario->task.FindElement("hand_position"));
  const int axis = scenario->task.offset(scenario->task.FindElement("hand_axis"));
  // The palm's approach direction (its +z, toward the bar) in the world.
  const double elevation = o.approach == "below" ? 85.0 * M_PI / 180.0 : 0.0;
  const Eigen::Vector3d approach_W(std::cos(elevation), 0.0, std::sin(elevation));
  const Eigen::Vector3d shift_O = 0.035 * R_OW * (Eigen::Vector3d::UnitX() - approach_W);
  request->target_values = p.target;
  request->target_weights = p.target_row_weights;
  for (size_t i = 0; i < p.target_rows.size(); ++i) {
    const int row = p.target_rows[i];
    request->target_components.push_back(layout[row]);
    double& value = request->target_values[i];
    if (row >= position && row < position + 3) value += shift_O[row - position];
    // The reversed axis in polar angles: azimuth φ + π, polar angle π − θ.
    if (row == axis) value = std::atan2(-std::sin(value), -std::cos(value));
    if (row == axis + 1) value = M_PI - value;
  }
  // The gaze toward the top bar's centre (its zero), as the reference's goal has it.
  const int gaze = scenario->task.FindElement("gaze");
  if (gaze >= 0) {
    const int n = static_cast<int>(request->target_components.size());
    request->target_values.conservativeResize(n + 2);
    request->target_weights.conservativeResize(n + 2);
    for (int i = 0; i < 2; ++i) {
      request->target_components.push_back(layout[scenario->task.offset(gaze) + i]);
      request->target_values[n + i] = 0.0;
      request->target_weights[n + i] = 0.01;  // as the hand's angles: 0.1 rad weighs as 1 cm
    }
  }
}

}  // namespace

void AddExecuteCommand(CLI::App* app, ExecuteCommand* o) {
  CLI::App* cmd = app->add_subcommand(
      "execute", "Plan from a running fluentgrasp-robot-sim's state and have the robot execute it");
  cmd->add_option("--scenario", o->scenario, "Scenario name (paper-basket)");
  cmd->add_option("--placement", o->placement, "Object placement: near, far or left (the robot-sim's)");
  const char* domain = std::getenv("FG_DOMAIN_ID");
  if (domain != nullptr) o->domain = std::atoi(domain);
  cmd->add_option("--domain", o->domain, "DDS domain id (default $FG_DOMAIN_ID or 0)")->check(CLI::Range(0, 232));
  cmd->add_option("--profile", o->profile, "Fast DDS XML profile file (e.g. deploy/profiles/localhost.xml)");
  cmd->add_option("--wait", o->wait_s, "Seconds to wait for the robot, the service and a cloud")
      ->check(CLI::Range(0.0, 600.0));
  cmd->add_option("--time-budget", o->time_budget_s, "Planning budget [s]")->check(CLI::Range(0.001, 600.0));
  cmd->add_option("--max-iterations", o->max_iterations, "Planner iteration limit")->check(CLI::Range(1, 100000));
  cmd->add_option("--timeout", o->timeout_s, "Seconds to wait for the execution report")
      ->check(CLI::Range(0.001, 3600.0));
  cmd->add_option("--approach", o->approach,
                  "Grasp target at the top bar: below (inside the handle, palm up), front (palm "
                  "facing it from the robot's side), service (the service's reference target, "
                  "which leaves the palm's facing free)")
      ->check(CLI::IsMember({"below", "front", "service"}))
      ->capture_default_str();
  cmd->add_flag("--use-cloud", o->use_cloud, "Send the robot's latest camera cloud with the plan request");
  cmd->add_flag("--json", o->json, "Print one JSON object instead of a summary");
}

int RunExecute(const ExecuteCommand& o) {
  nlohmann::json out = {{"scenario", o.scenario}, {"placement", o.placement}};
  auto fail = [&](const std::string& stage, const std::string& message) {
    out["error"] = {{"stage", stage}, {"message", message}};
    if (o.json) {
      std::cout << out.dump() << "\n";
    } else {
      std::cerr << "fluentgrasp execute: " << stage << ": " << message << "\n";
    }
    return 1;
  };
  client::RobotClientOptions robot_options;
  robot_options.domain_id = o.domain;
  robot_options.profile_file = o.profile;
  // Names (and so request ids) unique per run: several CLIs may share a robot and a service.
  const std::string name = "fluentgrasp-cli-" + std::to_string(getpid());
  robot_options.name = name;
  robot_options.subscribe_camera = o.use_cloud;
  client::RobotClient robot(robot_options);
  client::ClientOptions plan_options;
  plan_options.domain_id = o.domain;
  plan_options.profile_file = o.profile;
  plan_options.name = name;
  client::PlanningClient planner(plan_options);

  if (!robot.WaitForRobot(Ms(o.wait_s))) {
    return fail("robot", "no fluentgrasp-robot-sim answered on DDS domain " + std::to_string(o.domain) +
                             " within " + Seconds(o.wait_s));
  }
  if (!planner.WaitForService(Ms(o.wait_s))) {
    return fail("service", "no fluentgrasp-service answered on DDS domain " + std::to_string(o.domain) +
                               " within " + Seconds(o.wait_s));
  }
  const std::optional<client::RobotStateInfo> state = robot.LatestState();
  if (!state) return fail("robot", "the robot's state is gone");
  client::ClientPlanRequest request;
  request.scenario = o.scenario;
  request.placement = o.placement;
  request.robot = state->robot;
  request.start_dof_names = state->dof_names;
  request.q_start = state->q;
  request.options.time_budget_s = o.time_budget_s;
  request.options.max_iterations = o.max_iterations;
  if (o.approach != "service") ApproachTarget(o, &request);
  if (o.use_cloud) {
    if (!robot.LatestCloud() && !robot.WaitForCloud(Ms(o.wait_s))) {
      return fail("camera", "no camera cloud from the robot within " + Seconds(o.wait_s) +
                                " (is its --camera-hz 0?)");
    }
    request.cloud = robot.LatestCloud();
    out["cloud"] = {{"width", request.cloud->width},
                    {"height", request.cloud->height},
                    {"bytes", request.cloud->data.size()},
                    {"finite_points", CountFinite(*request.cloud)},
                    {"frame_id", request.cloud->frame_id}};
  }

  const client::ClientPlanReply plan =
      planner.Plan(request, Ms(o.time_budget_s + 30.0)).get();
  out["plan"] = PlanJson(plan);
  if (!o.json) {
    std::cout << "plan " << o.scenario << " (" << o.placement << ") from the robot's state"
              << (o.use_cloud ? " and camera cloud" : "") << ": " << out["plan"]["status"].get<std::string>()
              << ", " << plan.iterations << " iterations, " << plan.plan_time_ms << " ms, min clearance "
              << plan.min_clearance_m * 1000.0 << " mm\n  " << plan.message << "\n";
  }
  if (plan.attractors.size() == 0) return fail("plan", "no plan to execute: " + plan.message);

  const client::ExecutionResult result = robot.Execute(plan, Ms(o.timeout_s)).get();
  out["execution"] = ExecutionJson(result);
  if (o.json) {
    std::cout << out.dump() << "\n";
  } else {
    std::cout << "execute on " << result.robot << ": " << client::ToString(result.status) << "\n  "
              << result.message << "\n  grasped " << (result.grasped ? "yes" : "no")
              << ", force closure " << result.force_closure << ", " << result.collisions
              << " collisions, min clearance " << result.min_clearance_m * 1000.0 << " mm ("
              << result.min_clearance_pair << "), " << result.execution_time_s << " s executed\n";
  }
  return result.ok() ? 0 : 1;
}

}  // namespace fg::cli
