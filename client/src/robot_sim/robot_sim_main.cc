// fluentgrasp-robot-sim — a simulated robot in a scene over DDS. Thin main: parse the options,
// build the robot, stop on SIGINT or SIGTERM, return an exit code.

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "../dds_log.h"
#include "../finite_range.h"
#include "../json_out.h"
#include "fg/idl/wire.h"
#include "fg/models/scenario.h"
#include "robot_sim.h"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void OnSignal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  fg::cli::LogDdsToStderr();
  CLI::App app{
      "fluentgrasp-robot-sim — a simulated robot: publishes its state and camera clouds, executes "
      "plans (attractor sequences) with the planner's controller, grasps, lifts and reports"};
  fg::robot_sim::RobotSimOptions o;
  std::string scenarios, placements;
  for (const std::string& name : fg::models::ScenarioNames()) {
    scenarios += (scenarios.empty() ? "" : ", ") + name;
    std::string list;
    for (const std::string& p : fg::models::ScenarioPlacements(name)) list += (list.empty() ? "" : ", ") + p;
    placements += "\n  " + name + ": " + list;
  }
  app.add_option("--scenario", o.scenario, "Scenario: " + scenarios)->capture_default_str();
  app.add_option("--placement", o.placement, "Object placement:" + placements)->capture_default_str();
  std::string domain_error;
  o.domain_id = fg::idl::DomainFromEnvironment(0, &domain_error);
  CLI::Option* domain = app.add_option("--domain", o.domain_id, "DDS domain id [0, 232] (default $FG_DOMAIN_ID or 0)")
                            ->check(CLI::Range(0, 232));
  app.add_option("--profile", o.profile_file, "Fast DDS XML profiles file (e.g. deploy/profiles/localhost.xml)")
      ->check(CLI::ExistingFile);
  app.add_option("--participant-profile", o.participant_profile,
                 "Participant profile in the XML (default with --profile: fluentgrasp)");
  app.add_option("--rate-hz", o.rate_hz, "Control rate: RobotState per second while idle")
      ->capture_default_str()->check(fg::cli::FiniteRange(0.001, 1000.0));
  app.add_option("--camera-hz", o.camera_hz, "Camera clouds per second (0 = no camera)")
      ->capture_default_str()->check(fg::cli::FiniteRange(0.0, 30.0));
  app.add_option("--speed", o.speed, "Execution speed: 1 = real time, k = k× faster, 0 = as fast as it computes")
      ->capture_default_str()->check(fg::cli::FiniteRange(0.0, 1e6));
  app.add_option("--exit-after", o.exit_after, "Exit after this many executions (0 = never)")
      ->capture_default_str()->check(CLI::Range(0, 1000000000));
  app.add_flag("!--no-reset", o.reset, "Stay where an execution ended (default: back to the start posture)");
  app.add_option("--proximity", o.executor.proximity_m, "Palm proximity sensor range [m]")
      ->capture_default_str()->check(fg::cli::FiniteRange(1e-4, 0.5));
  app.add_option("--max-approach", o.executor.max_approach_m,
                 "Final approach along the palm axis after the plan, at most [m]")
      ->capture_default_str()->check(fg::cli::FiniteRange(0.0, 0.5));
  bool centring = false;
  app.add_flag("--centring", centring, "After palm contact, slide the hand to centre the object on the palm before closing");
  app.add_option("--lift", o.executor.lift_m, "Lift after grasping [m]; 0: none (success is then the force closure alone)")
      ->capture_default_str()->check(fg::cli::FiniteRange(0.0, 1.0));
  app.add_option("--lease", o.liveliness_lease_s,
                 "Liveliness lease [s]: clients notice a dead robot after about this long")
      ->capture_default_str()->check(fg::cli::FiniteRange(0.01, 60.0));
  app.add_flag("--json", o.json, "One JSON object per execution report on stdout");
  std::string save_cloud;
  app.add_option("--save-cloud", save_cloud,
                 "Write one camera cloud from the start posture to this file (.pcd or .ply) and "
                 "exit: the scene file for `fluentgrasp plan --cloud`");
  // With --json a failure to start is one JSON object on stdout too (the reports are JSON lines).
  auto json_wanted = [&] {
    for (int i = 1; i < argc; ++i) {
      if (std::string(argv[i]) == "--json") return true;
    }
    return false;
  };
  auto refuse = [&](const char* status, const std::string& message) {
    if (json_wanted()) {
      std::cout << nlohmann::json{{"status", status}, {"message", message}}.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8)
                << std::endl;
    }
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() != 0) refuse("invalid_options", e.what());
    return app.exit(e) == 0 ? 0 : 2;  // (--help: 0) a usage error: 2, as the other refusals, not CLI11's own codes
  }
  if (centring) o.executor.centre_on_palm = true;
  if (!save_cloud.empty()) {
    try {
      const fg::robot_sim::CameraView view = fg::robot_sim::SaveCameraView(o.scenario, o.placement, save_cloud);
      std::string start;
      for (size_t i = 0; i < view.dof_names.size(); ++i) {
        start += (start.empty() ? "" : ",") + view.dof_names[i] + "=" + std::to_string(view.q[i]);
      }
      const std::string command = "fluentgrasp plan --scenario " + o.scenario + " --placement " + o.placement +
                                  " --cloud " + save_cloud + (start.empty() ? "" : " --start " + start);
      if (o.json) {
        std::cout << nlohmann::json{{"status", "success"}, {"path", save_cloud}, {"points", view.points},
                                    {"start", start}, {"plan_command", command}}
                         .dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8)
                  << std::endl;
      } else {
        std::printf("wrote %s: %d points from the camera; plan from it with\n  %s\n", save_cloud.c_str(), view.points,
                    command.c_str());
      }
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fluentgrasp-robot-sim: %s\n", e.what());
      refuse("invalid_input", e.what());
      return 1;
    }
  }

  if (!domain_error.empty() && domain->count() == 0) {  // (a saved cloud needs no domain)
    std::fprintf(stderr, "fluentgrasp-robot-sim: %s\n", domain_error.c_str());
    refuse("invalid_options", domain_error);
    return 2;
  }
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  try {
    fg::robot_sim::RobotSim robot(o);
    std::fprintf(stderr, "fluentgrasp-robot-sim %s: %s (%s), domain %d, %g Hz, camera %g Hz, speed %g\n",
                 robot.robot().c_str(), o.scenario.c_str(), o.placement.c_str(), o.domain_id,
                 o.rate_hz, o.camera_hz, o.speed);
    const int code = robot.Run(g_stop);
    std::fprintf(stderr, "fluentgrasp-robot-sim: stopped\n");
    return code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluentgrasp-robot-sim: %s\n", e.what());
    refuse("error", e.what());
    return 1;
  }
}
