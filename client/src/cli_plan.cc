// `fluentgrasp plan`: plans the scenario's reach-and-grasp motion — through a running
// fluentgrasp-service (default) or in this process (--local) — and reports status, cost
// terms, iterations, clearance and timing: a readable summary or one JSON object, the same
// JSON either way.

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "cli_cancel.h"
#include "cli_json.h"
#include "cli_local.h"
#include "fg/client/planning_client.h"
#include "fg/models/error.h"
#include "fg/models/robot_description.h"
#include "fg/perception/point_cloud.h"
#include "fg/idl/wire.h"
#include "json_out.h"

namespace fg::cli {
namespace {

// A one-line progress bar on stderr, redrawn in place.
void DrawProgress(int iteration, int max_iterations, double total) {
  const int width = 30;
  const int filled = max_iterations > 0 ? std::min(width, width * iteration / max_iterations) : 0;
  std::cerr << "\r  [" << std::string(filled, '#') << std::string(width - filled, ' ') << "] iteration "
            << iteration << "/" << max_iterations << ", cost " << total << "      " << std::flush;
}

nlohmann::json ToJson(const client::ClientPlanReply& r, const PlanCommand& o) {
  nlohmann::json out;
  out["status"] = r.status_name.empty() ? client::ToString(r.status) : r.status_name;
  out["message"] = r.message;
  out["scenario"] = o.robot_file.empty() ? o.scenario : std::string("perceived");
  out["placement"] = o.robot_file.empty() ? o.placement : std::string("");
  if (!r.robot.empty()) out["robot"] = r.robot;
  out["service_id"] = r.service_id;
  out["iterations"] = r.iterations;
  out["plan_time_ms"] = r.plan_time_ms;
  out["min_clearance_m"] = r.min_clearance_m;
  out["min_clearance_pair"] = r.min_clearance_pair;
  if (r.perception.present) out["perception"] = PerceptionJson(r.perception);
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
  nlohmann::json timing = {{"forward_passes", r.forward_passes},
                           {"backward_passes", r.backward_passes},
                           {"coarse_forward_passes", r.coarse_forward_passes},
                           {"coarse_backward_passes", r.coarse_backward_passes},
                           {"cost_helper_passes", r.cost_helper_passes}};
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
    out["duration_s"] = r.duration_s;  // the movement the attractors span, sampled every dt_s
    out["dt_s"] = r.dt_s;
  }
  if (r.q_trajectory.cols() > 0 && static_cast<int>(r.dof_names.size()) == r.q_trajectory.rows()) {
    nlohmann::json final_q = nlohmann::json::object();
    for (int i = 0; i < r.q_trajectory.rows(); ++i) {
      final_q[r.dof_names[i]] = r.q_trajectory(i, r.q_trajectory.cols() - 1);
    }
    out["final_configuration"] = final_q;
  }
  if (r.grasp.used_task_map) {
    const client::GraspReport& g = r.grasp;
    out["cluster"] = g.cluster;
    out["grasp_quality"] = g.grasp_quality;
    out["force_closure"] = g.force_closure;
    nlohmann::json clusters = nlohmann::json::array();
    for (const auto& c : g.clusters) {
      nlohmann::json j = {{"index", c.index}, {"reachable", c.reachable}, {"comfort", c.comfort}, {"planned", c.planned},
                         {"representative", c.representative}, {"goal_clearance_m", c.goal_clearance_m}};
      if (!c.why.empty()) j["why"] = c.why;
      if (c.planned) {
        j["status"] = c.status;
        j["cost"] = c.cost;
        j["iterations"] = c.iterations;
        j["map_distance_m"] = c.map_distance_m;
      }
      clusters.push_back(j);
    }
    out["grasp"] = {{"cluster", g.cluster},
                    {"comfort_cluster", g.comfort_cluster},
                    {"sample", g.grasp_sample},
                    {"quality", g.grasp_quality},
                    {"force_closure", g.force_closure},
                    {"smoothed_quality", g.smoothed_quality},
                    {"map_distance_m", g.map_distance_m},
                    {"palm_offset_m", g.palm_offset_m},
                    {"palm_rotation_rad", g.palm_rotation_rad},
                    {"final_grasp", {{"checked", g.final_grasp_checked},
                                     {"force_closure", g.final_force_closure},
                                     {"quality", g.final_quality},
                                     {"contacts", g.final_contacts},
                                     {"message", g.final_grasp_message}}},
                    {"all_clusters", g.all_clusters},
                    {"beat_comfort_choice", g.beat_comfort_choice},
                    {"comfort_ms", g.comfort_ms},
                    {"roll_check_ms", g.roll_check_ms},
                    {"optimize_ms", g.optimize_ms},
                    {"grasp_check_ms", g.grasp_check_ms},
                    {"goal_checks", g.goal_checks},
                    {"motions_planned", g.motions_planned},
                    {"roll_repairs", g.roll_repairs},
                    {"roll_repaired", g.roll_repaired},
                    {"roll_repair_rad", g.roll_repair_rad},
                    {"roll_repair_miss_m", g.roll_repair_miss_m},
                    {"roll_repair_miss_rad", g.roll_repair_miss_rad},
                    {"total_ms", g.total_ms},
                    {"clusters", clusters}};
    out["taskmap"] = {{"signature", g.taskmap_signature},
                      {"cache_hit", g.taskmap_cache_hit},
                      {"build_time_ms", g.taskmap_build_ms}};
  } else {  // no map was used (--goal fixed, or the request ended before one was): the keys stay
    out["cluster"] = nullptr;
    out["grasp_quality"] = nullptr;
  }
  out["goal"] = o.goal;
  if (o.history) {
    nlohmann::json history = nlohmann::json::array();
    for (const auto& rec : r.history) {
      nlohmann::json terms = nlohmann::json::object();
      for (size_t i = 0; i < r.term_names.size() && i < rec.terms.size(); ++i) terms[r.term_names[i]] = rec.terms[i];
      history.push_back({{"iteration", rec.iteration},
                         {"total", rec.total},
                         {"time_ms", rec.time_ms},
                         {"costs", terms},
                         {"coarse", rec.coarse},
                         {"min_clearance_m", rec.min_clearance_m},
                         {"target_error", rec.target_error},
                         {"limit_excess", rec.limit_excess},
                         {"feasible", rec.feasible}});
    }
    out["history"] = history;
  }
  return out;
}

// NAME=VALUE items of `option` (--start, --weight): the names and their values.
void ParseNamedValues(const char* option, const std::vector<std::string>& start, std::vector<std::string>* names,
                      Eigen::VectorXd* values) {
  names->clear();
  std::vector<double> v;
  for (const std::string& item : start) {
    const size_t eq = item.find('=');
    FG_THROW_UNLESS(eq != std::string::npos && eq > 0 && eq + 1 < item.size(), option, " takes NAME=VALUE, got \"",
                    item, "\"");
    const std::string value = item.substr(eq + 1);
    size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    FG_THROW_UNLESS(used == value.size() && std::isfinite(x), option, " ", item.substr(0, eq), ": \"", value,
                    "\" is not a finite number");
    names->push_back(item.substr(0, eq));
    v.push_back(x);
  }
  *values = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// The request the options describe, the same for the service and --local; an error reply
// naming the option if one cannot be used.
std::optional<client::ClientPlanReply> MakeRequest(const PlanCommand& o, client::ClientPlanRequest* request) {
  request->scenario = o.scenario;
  request->placement = o.placement;
  try {
    if (!o.robot_file.empty()) {
      // A described robot in the scene its camera saw: the object nearest the hint.
      FG_THROW_UNLESS(!o.cloud.empty(), "--robot needs --cloud: the scene is perceived from the cloud");
      FG_THROW_UNLESS(!o.hint.empty(), "--robot needs --hint X,Y,Z: a point near the object to grasp");
      const models::RobotDescription description = models::LoadRobotDescription(o.robot_file);
      request->robot = description.name;
      request->robot_digest = description.digest;
      request->scenario = "perceived";
      request->placement.clear();
    }
    ParseNamedValues("--start", o.start, &request->start_dof_names, &request->q_start);
    std::vector<std::string> weight_names;
    Eigen::VectorXd weight_values;
    ParseNamedValues("--weight", o.weights, &weight_names, &weight_values);
    for (size_t i = 0; i < weight_names.size(); ++i) {
      request->options.weights.emplace_back(weight_names[i], weight_values[static_cast<Eigen::Index>(i)]);
    }
    FG_THROW_UNLESS(o.hint.empty() || o.hint.size() == 3, "--hint needs X,Y,Z, got ", o.hint.size(), " values");
    if (!o.hint.empty()) request->target_hint_W = Eigen::Vector3d(o.hint[0], o.hint[1], o.hint[2]);
    if (!o.cloud.empty()) {
      // The file's points as the sensor_msgs/PointCloud2 a camera driver would send (its
      // invalid points left out), in the frame of the scenario body --cloud-frame names.
      const perception::PointCloud cloud = perception::LoadPointCloud(o.cloud);
      std::vector<int> finite;
      for (int i = 0; i < cloud.size(); ++i) {
        if (cloud.points[static_cast<size_t>(i)].allFinite()) finite.push_back(i);
      }
      FG_THROW_UNLESS(!finite.empty(), "the cloud ", o.cloud, " has no finite point (", cloud.size(), " points)");
      Eigen::Matrix3Xf p_C(3, static_cast<Eigen::Index>(finite.size()));
      for (size_t k = 0; k < finite.size(); ++k) {
        p_C.col(static_cast<Eigen::Index>(k)) = cloud.points[static_cast<size_t>(finite[k])];
      }
      request->cloud = client::MakeXyzCloud(p_C, o.cloud_frame);
    }
  } catch (const InputError& e) {
    client::ClientPlanReply failed;
    failed.status = client::ReplyStatus::kInvalidInput;
    failed.status_name = client::ToString(failed.status);
    failed.message = e.what();
    return failed;
  }
  request->options.optimizer = o.optimizer;
  request->options.gradient = o.gradient;
  request->options.max_iterations = o.max_iterations;
  request->options.num_attractors = o.num_attractors;
  request->options.duration_s = o.duration_s;
  request->options.time_budget_s = o.time_budget_s;
  request->options.goal = o.goal;
  request->options.all_clusters = o.all_clusters;
  request->options.tolerance = std::max(0.0, o.tolerance);
  request->options.absolute_tolerance = std::max(0.0, o.absolute_tolerance);
  request->options.coarse_factor = std::max(0, o.coarse_factor);
  return std::nullopt;
}

// In this process: the service's own pipeline (cli_local.h), so the JSON is the service's.
client::ClientPlanReply PlanLocal(const PlanCommand& o) {
  client::ClientPlanRequest request;
  if (std::optional<client::ClientPlanReply> failed = MakeRequest(o, &request)) return *failed;
  const bool bar = o.progress && !o.json;
  const std::vector<std::string> robots = o.robot_file.empty() ? std::vector<std::string>{}
                                                                : std::vector<std::string>{o.robot_file};
  // A Ctrl-C stops the plan at its next check (the best motion so far), as a cancel does.
  bool told = false;
  const auto cancel = [&] {
    if (!Interrupted()) return false;
    if (!told) {
      told = true;
      std::cerr << "\nfluentgrasp plan: interrupted, stopping the plan (Ctrl-C again to quit at once)\n";
    }
    return true;
  };
  client::ClientPlanReply reply = PlanInProcess(
      request, o.taskmap_dir, robots, [&](int iteration, double total) {
        if (bar) DrawProgress(iteration, o.max_iterations, total);
      },
      cancel);
  if (bar) std::cerr << "\n";
  return reply;
}

client::ClientPlanReply PlanRemote(const PlanCommand& o) {
  // The request first: a bad option or cloud file is reported before DDS starts, and the
  // client's shared-memory segment is sized to it.
  client::ClientPlanRequest request;
  if (std::optional<client::ClientPlanReply> failed = MakeRequest(o, &request)) return *failed;
  client::ClientOptions options;
  options.domain_id = o.domain;
  options.profile_file = o.profile;
  options.name = "fluentgrasp-cli";
  options.shm_segment_bytes = SegmentFor(request.cloud ? request.cloud->data.size() : 0);
  client::PlanningClient planning_client(options);
  client::ClientPlanReply reply;
  bool interrupted = false;
  const bool found = WaitInterruptibly([&](std::chrono::milliseconds slice) { return planning_client.WaitForService(slice); },
                                       std::chrono::milliseconds(static_cast<int>(o.wait_s * 1000)), &interrupted);
  if (interrupted) {  // (also when the service was found in the same slice: the user asked to stop)
    reply.status = client::ReplyStatus::kCancelled;
    reply.status_name = client::ToString(reply.status);
    reply.message = "interrupted (Ctrl-C) while waiting for a fluentgrasp-service; nothing was sent";
    return reply;
  }
  if (!found) {
    reply.status = client::ReplyStatus::kNoService;
    reply.status_name = client::ToString(reply.status);
    reply.message = "no fluentgrasp-service answered on DDS domain " + std::to_string(o.domain) +
                    " within " + [&] {
                      std::ostringstream w;
                      w << o.wait_s;
                      return w.str();
                    }() +
                    " s (" +
                    (planning_client.stats().incompatible_why.empty() ? std::string("start one, or plan in this process with --local")
                                                             : planning_client.stats().incompatible_why) +
                    ")";
    return reply;
  }
  const bool bar = o.progress && !o.json;
  const auto timeout = std::chrono::milliseconds(static_cast<int>((o.time_budget_s + 30.0) * 1000));
  reply = PlanCancellable(&planning_client, request, timeout, "plan", [&](const client::PlanProgress& p) {
    if (bar) DrawProgress(p.iteration, p.max_iterations, p.total);
  });
  if (bar) std::cerr << "\n";
  return reply;
}

}  // namespace

void AddPlanCommand(CLI::App* app, PlanCommand* o) {
  CLI::App* cmd = app->add_subcommand(
      "plan", "Plan a reach-and-grasp motion through a running fluentgrasp-service (or --local)");
  cmd->add_option("--scenario", o->scenario, ScenarioHelp());
  cmd->add_option("--placement", o->placement, PlacementHelp());
  cmd->add_option("--optimizer", o->optimizer, "lbfgs (default) or rprop")->check(CLI::IsMember({"rprop", "lbfgs"}));
  cmd->add_option("--gradient", o->gradient, "exact or first_order")
      ->check(CLI::IsMember({"exact", "first_order"}));
  cmd->add_option("--max-iterations", o->max_iterations, "Iteration limit")->check(CLI::Range(1, 100000));
  cmd->add_option("--attractors", o->num_attractors,
                  "Attractors along the movement, the optimized variables (the paper: 12 over 3 s)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--duration", o->duration_s, "The movement's time [s]; a longer one takes longer to optimize")
      ->capture_default_str()
      ->check(FiniteRange(0.1, 60.0));
  cmd->add_option("--tolerance", o->tolerance,
                  "Stop when the best cost fell by less than this fraction over 10 iterations (default 0.01)")
      ->check(PositiveUpTo(1.0, "the service's default, 0.01"));
  cmd->add_option("--absolute-tolerance", o->absolute_tolerance,
                  "... or when it fell by less than this (in cost units) over those iterations (default 0.1)")
      ->check(PositiveUpTo(1e9, "the service's default, 0.1"));
  cmd->add_option("--coarse-factor", o->coarse_factor,
                  "First optimize on a rollout at this many times the control step (default 5; 1: off)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--time-budget", o->time_budget_s, "Wall-clock budget [s]; best so far at the end")
      ->check(FiniteRange(0.001, 600.0));
  cmd->add_flag("--local", o->local, "Plan in this process (the service's own pipeline, no DDS) instead of asking the service");
  o->domain = idl::DomainFromEnvironment(0, nullptr);  // a broken value is refused in main
  cmd->add_option("--domain", o->domain, "DDS domain id (default $FG_DOMAIN_ID or 0)")->check(CLI::Range(0, 232));
  cmd->add_option("--profile", o->profile, "Fast DDS XML profile file (e.g. deploy/profiles/localhost.xml)");
  cmd->add_option("--wait", o->wait_s, "Seconds to wait for the service to be matched")
      ->capture_default_str()
      ->check(FiniteRange(0.1, 600.0));
  cmd->add_flag("--history", o->history, "Include the per-iteration cost history");
  cmd->add_flag("!--no-progress", o->progress, "No progress bar");
  cmd->add_option("--trajectory-csv", o->trajectory_csv, "Write the joint trajectory as CSV: a header row (time_s and the DoF names), then one row per step");
  cmd->add_option("--goal", o->goal,
                  "taskmap: choose the grasp from the object's task map with the motion; fixed: the reference grasp")
      ->check(CLI::IsMember({"taskmap", "fixed"}))
      ->capture_default_str();
  cmd->add_flag("--all-clusters", o->all_clusters, "Optimize from every reachable cluster and keep the best");
  cmd->add_option("--taskmap-dir", o->taskmap_dir, "--local: task-map store (default $FLUENTGRASP_TASKMAP_DIR, else $XDG_CACHE_HOME/fluentgrasp/taskmaps, else ~/.cache/fluentgrasp/taskmaps; the service has its own)");
  cmd->add_option("--cloud", o->cloud,
                  "PCD or PLY file of the scene (points in the frame of --cloud-frame): sent with the request, the "
                  "service perceives the object and the obstacles around it in it");
  cmd->add_option("--cloud-frame", o->cloud_frame, "The scenario body the cloud's points are in")->capture_default_str();
  cmd->add_option("--weight", o->weights,
                  "NAME=VALUE[,...]: cost-term weights instead of the planner's (target, collision, joint_limits, "
                  "length, final_velocity, detour), e.g. detour=0 for the attractors' own way (default 10: the path "
                  "beyond the straight line in joint space), length=1 for motions that move less")
      ->delimiter(',');
  cmd->add_option("--robot", o->robot_file,
                  "Robot description file (JSON, e.g. deploy/robots/arm7.json) instead of a scenario: plans for that "
                  "robot in the scene --cloud shows, grasping the object nearest --hint (the service must have been "
                  "started with the same --robot unless --local)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--hint", o->hint, "X,Y,Z [m] in the world: a point near the object to grasp")
      ->delimiter(',')
      ->expected(3);
  cmd->add_option("--start", o->start, "NAME=VALUE[,...]: start coordinates [rad or m] (e.g. head_tilt=0.7 for "
                                        "the camera to see the table); the rest as the scenario has them")
      ->delimiter(',');
  cmd->add_flag("--json", o->json, "Print one JSON object instead of a summary");
}

int RunPlan(const PlanCommand& o) {
  // Ctrl-C from here on stops the plan and the command answers (cli_cancel.h).
  const InterruptScope interrupts(o.json ? QuitLine() : nullptr);
  // --trajectory-csv checked before planning (opened to append: nothing of a file already
  // there is lost): a path that cannot be written is refused at once. It is written only if
  // the plan has a trajectory; a file this command created is removed otherwise.
  bool csv_existed = false;
  if (!o.trajectory_csv.empty()) {
    std::error_code ec;
    csv_existed = std::filesystem::exists(o.trajectory_csv, ec);
    std::ofstream probe(o.trajectory_csv, std::ios::app);
    if (!probe) {
      const std::string message = "cannot write --trajectory-csv '" + o.trajectory_csv + "': " + std::strerror(errno);
      Answer([&] { PrintFailure(o.json, "invalid_options", message, "fluentgrasp plan"); });
      return 1;
    }
  }
  const client::ClientPlanReply reply = o.local ? PlanLocal(o) : PlanRemote(o);
  nlohmann::json out = ToJson(reply, o);
  bool csv_failed = false;
  if (!o.trajectory_csv.empty() && reply.q_trajectory.cols() == 0) {
    if (!csv_existed) std::remove(o.trajectory_csv.c_str());  // no trajectory: no file of ours
  } else if (!o.trajectory_csv.empty()) {
    std::ofstream csv(o.trajectory_csv, std::ios::trunc);
    // A header row: the time column and the DoF each column holds (the model's order).
    csv << "time_s";
    for (int i = 0; i < reply.q_trajectory.rows(); ++i) {
      std::string name = i < static_cast<int>(reply.dof_names.size())
                             ? reply.dof_names[static_cast<size_t>(i)]
                             : "dof" + std::to_string(i);
      if (name.find_first_of(",\"\r\n") != std::string::npos) {  // quoted as RFC 4180 says
        std::string quoted = "\"";
        for (const char c : name) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
        name = quoted + "\"";
      }
      csv << "," << name;
    }
    csv << "\n";
    for (int t = 0; t < reply.q_trajectory.cols(); ++t) {
      csv << t * reply.dt_s;
      for (int i = 0; i < reply.q_trajectory.rows(); ++i) csv << "," << reply.q_trajectory(i, t);
      csv << "\n";
    }
    csv.close();
    if (!csv) {
      csv_failed = true;
      out["trajectory_csv_error"] = "could not write '" + o.trajectory_csv + "'";
      std::cerr << "fluentgrasp plan: could not write the trajectory to '" << o.trajectory_csv
                << "'\n";
    } else {
      out["trajectory_csv"] = o.trajectory_csv;
    }
  }
  Answer([&] {
    if (o.json) {
      std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    } else {
      const std::string what = o.robot_file.empty() ? o.scenario + " (" + o.placement + ")"
                                                    : "for " + (reply.robot.empty() ? "the robot" : reply.robot) +
                                                          " (" + o.robot_file + ") in the perceived scene";
      std::cout << "plan " << what << " by " << reply.service_id << ": "
                << out["status"].get<std::string>() << "\n  " << reply.message << "\n";
      if (!reply.term_names.empty()) {
        std::cout << "  costs:";
        for (size_t i = 0; i < reply.term_names.size() && i < reply.term_values.size(); ++i) {
          std::cout << " " << reply.term_names[i] << "=" << reply.term_values[i];
        }
        std::cout << "\n  " << reply.iterations << " iterations, plan time " << reply.plan_time_ms
                  << " ms, minimum clearance " << reply.min_clearance_m * 1000.0 << " mm\n";
      }
      if (reply.perception.present) {
        const client::PerceptionReport& p = reply.perception;
        std::cout << "  perception: " << p.status << " — " << p.message << "; " << p.obstacle_voxels
                  << " obstacle cells (" << p.unmodelled_voxels << " the scene model lacks)\n";
      }
      if (reply.grasp.used_task_map) {
        const client::GraspReport& g = reply.grasp;
        std::cout << "  task map " << g.taskmap_signature
                  << (g.taskmap_cache_hit ? " (from the store)" : " (built)") << ": grasp "
                  << g.grasp_sample << " of cluster " << g.cluster << ", quality "
                  << g.grasp_quality
                  << (g.force_closure ? " (force closure)" : " (no force closure)") << ", "
                  << g.map_distance_m * 1000.0 << " mm from the map\n";
        for (const auto& c : g.clusters) {
          std::cout << "    cluster " << c.index << ": "
                    << (c.reachable ? "reachable" : "unreachable") << ", comfort " << c.comfort
                    << (c.index == g.comfort_cluster ? " (comfort choice)" : "");
          if (c.planned) std::cout << ", planned: " << c.status << ", cost " << c.cost;
          if (!c.why.empty()) std::cout << " — " << c.why;
          std::cout << "\n";
        }
      }
    }
  });
  // Out now, then an in-process planner finishes a task map it was building.
  if (o.local) FinishInProcessPlanning();
  return reply.ok() && !csv_failed ? 0 : 1;
}

}  // namespace fg::cli
