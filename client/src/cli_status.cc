// `fluentgrasp status`: which fluentgrasp-service instances are alive on a DDS domain (their
// heartbeats: load, queue, cached scenes and task maps) and which robots publish their state.

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli.h"
#include "fg/client/planning_client.h"
#include "fg/client/robot_client.h"
#include "fg/idl/wire.h"
#include "json_out.h"

namespace fg::cli {

void AddStatusCommand(CLI::App* app, StatusCommand* o) {
  CLI::App* cmd = app->add_subcommand("status", "Show the live planning services and robots on a DDS domain");
  o->domain = idl::DomainFromEnvironment(0, nullptr);  // a broken value is refused in main
  cmd->add_option("--domain", o->domain, "DDS domain id (default $FG_DOMAIN_ID or 0)")->check(CLI::Range(0, 232));
  cmd->add_option("--profile", o->profile, "Fast DDS XML profile file (e.g. deploy/profiles/localhost.xml)");
  cmd->add_option("--wait", o->wait_s, "Seconds to listen for heartbeats and robot states")
      ->capture_default_str()
      ->check(FiniteRange(0.1, 600.0));
  cmd->add_flag("--json", o->json, "Print one JSON object instead of a summary");
}

int RunStatus(const StatusCommand& o) {
  client::ClientOptions plan_options;
  plan_options.domain_id = o.domain;
  plan_options.profile_file = o.profile;
  plan_options.name = "fluentgrasp-status";
  plan_options.shm_segment_bytes = SegmentFor(0);
  client::PlanningClient planner(plan_options);
  client::RobotClientOptions robot_options;
  robot_options.domain_id = o.domain;
  robot_options.profile_file = o.profile;
  robot_options.name = "fluentgrasp-status";
  robot_options.shm_segment_bytes = SegmentFor(0);
  robot_options.subscribe_camera = false;
  client::RobotClient robot(robot_options);
  // Heartbeats come every 0.25 s by default; a robot's state is TRANSIENT_LOCAL.
  const auto wait = std::chrono::milliseconds(static_cast<int>(o.wait_s * 1000));
  const auto start = std::chrono::steady_clock::now();
  // Listens on while more are still being heard, once one is: until their number stays the
  // same for `quiet`, before `deadline`.
  auto settle = [&](const std::function<size_t()>& count, std::chrono::milliseconds quiet,
                    std::chrono::steady_clock::time_point deadline) {
    size_t heard = count();
    auto steady_since = std::chrono::steady_clock::now();
    while (heard > 0 && std::chrono::steady_clock::now() < deadline &&
           std::chrono::steady_clock::now() - steady_since < quiet) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const size_t now_heard = count();
      if (now_heard != heard) {
        heard = now_heard;
        steady_since = std::chrono::steady_clock::now();
      }
    }
  };
  planner.WaitForService(wait);
  settle([&] { return planner.Services().size(); }, std::chrono::milliseconds(600), start + wait);  // two heartbeats
  robot.WaitForRobot(std::chrono::milliseconds(std::min<long>(wait.count(), 1000)));
  // Robots publish at their control rate, but discovering another participant may take a
  // moment: two seconds more for the others once one is heard (even when the wait for services
  // used it up), a second without a new one ends it.
  settle([&] { return robot.Robots().size(); }, std::chrono::milliseconds(1000),
         std::max(start + wait, std::chrono::steady_clock::now() + std::chrono::seconds(2)));
  const std::vector<client::ServiceInfo> services = planner.Services();
  const std::optional<client::RobotStateInfo> state = robot.LatestState();
  const std::vector<client::RobotStateInfo> robots = robot.Robots();  // (several may share the domain)

  nlohmann::json out = {{"domain", o.domain}};
  nlohmann::json list = nlohmann::json::array();
  for (const client::ServiceInfo& s : services) {
    list.push_back({{"instance_id", s.instance_id},
                    {"hostname", s.hostname},
                    {"pid", s.pid},
                    {"workers", s.workers},
                    {"busy_workers", s.busy_workers},
                    {"load", s.load},
                    {"queue_length", s.queue_length},
                    {"queue_capacity", s.queue_capacity},
                    {"scenarios", s.scenarios},
                    {"cached_maps", s.cached_maps},
                    {"last_heard_s", s.last_heard_s}});
  }
  out["services"] = list;
  if (state) {
    out["robot"] = {{"name", state->robot},
                    {"dofs", state->dof_names.size()},
                    {"executing", state->executing},
                    {"request_id", state->request_id}};
  } else {
    out["robot"] = nullptr;
  }
  nlohmann::json all = nlohmann::json::array();
  for (const client::RobotStateInfo& r : robots) {
    all.push_back({{"name", r.robot},
                   {"address", r.address},
                   {"dofs", r.dof_names.size()},
                   {"executing", r.executing},
                   {"request_id", r.request_id},
                   {"last_heard_s", r.age_s}});
  }
  out["robots"] = all;
  out["status"] = services.empty() ? "no_service" : "success";
  out["message"] = services.empty() ? "no fluentgrasp-service heartbeat on domain " + std::to_string(o.domain) + " within " +
                                          [&] {
                                            std::ostringstream w;
                                            w << o.wait_s;
                                            return w.str();
                                          }() + " s" +
                                          (planner.stats().incompatible_why.empty()
                                               ? std::string()
                                               : " (" + planner.stats().incompatible_why + ")")
                                    : std::to_string(services.size()) + " planning service(s) on domain " +
                                          std::to_string(o.domain);
  if (o.json) {
    std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
  } else {
    std::cout << "DDS domain " << o.domain << ": " << services.size() << " planning service(s)\n";
    for (const client::ServiceInfo& s : services) {
      std::cout << "  " << s.instance_id << " on " << s.hostname << " (pid " << s.pid << "): " << s.busy_workers << "/"
                << s.workers << " workers busy, queue " << s.queue_length << "/" << s.queue_capacity << ", heard "
                << s.last_heard_s << " s ago\n";
      std::cout << "    cached:";
      for (const std::string& m : s.cached_maps) std::cout << " " << m;
      std::cout << (s.cached_maps.empty() ? " nothing yet" : "") << "\n";
    }
    for (const client::RobotStateInfo& r : robots) {
      std::cout << "robot " << r.robot << " (" << r.address << "): " << r.dof_names.size() << " DoF, "
                << (r.executing ? "executing " + r.request_id : std::string("idle")) << "\n";
    }
    if (robots.empty()) std::cout << "no robot state on this domain\n";
  }
  return services.empty() ? 1 : 0;
}

}  // namespace fg::cli
