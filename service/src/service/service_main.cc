// fluentgrasp-service — the planning service over DDS. Thin main: parse the options, build the
// service, stop it on SIGINT or SIGTERM, return an exit code (0 after a clean stop).

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>

#include "fg/idl/wire.h"
#include "fg/service/planning_service.h"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void OnSignal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fluentgrasp-service — plans grasp-and-reach motions for clients over DDS"};
  // Every option can also come from a TOML file (deploy/fluentgrasp-service.toml): key = option
  // name without the dashes; the command line wins over the file.
  app.set_config("--config", "", "TOML configuration file (options by name, e.g. taskmap-dir = \"...\")");
  // A key the service does not know (a typo, another program's file) is an error, not ignored.
  app.allow_config_extras(CLI::config_extras_mode::error);
  fg::service::ServiceOptions options;
  std::string domain_error;
  options.domain_id = fg::idl::DomainFromEnvironment(0, &domain_error);
  CLI::Option* domain = app.add_option("--domain", options.domain_id, "DDS domain id [0, 232] (default $FG_DOMAIN_ID or 0)")
                            ->check(CLI::Range(0, 232));
  app.add_option("--profile", options.profile_file,
                 "Fast DDS XML profiles file (e.g. deploy/profiles/localhost.xml)")
      ->check(CLI::ExistingFile);
  app.add_option("--participant-profile", options.participant_profile,
                 "participant profile in the XML (default with --profile: fluentgrasp)");
  app.add_option("--workers", options.workers, "planning threads (0 = the number of cores)")
      ->capture_default_str();
  app.add_option("--queue", options.queue_capacity,
                 "requests that may wait for a worker; beyond them the answer is \"busy\"")
      ->capture_default_str();
  app.add_option("--heartbeat", options.heartbeat_period_s, "ServiceStatus period [s]")
      ->capture_default_str();
  app.add_option("--lease", options.liveliness_lease_s,
                 "liveliness lease [s]: clients notice a dead service after about this long")
      ->capture_default_str();
  app.add_option("--instance-id", options.instance_id, "instance id (default: host-pid-random)");
  app.add_option("--preload", options.preload,
                 "scenes to load before serving, scenario/placement (e.g. paper-basket/near), with their task maps");
  app.add_option("--robot", options.robot_files,
                 "robot description file (JSON, e.g. deploy/robots/arm7.json) for scenario \"perceived\"; repeatable")
      ->check(CLI::ExistingFile);
  app.add_option("--taskmap-dir", options.taskmap_directory,
                 "task-map store (default: $FLUENTGRASP_TASKMAP_DIR or ~/.cache/fluentgrasp/taskmaps)");
  app.add_flag("--verbose", options.verbose, "one line per request on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!domain_error.empty() && domain->count() == 0) {
    std::fprintf(stderr, "fluentgrasp-service: %s\n", domain_error.c_str());
    return 2;
  }

  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  try {
    fg::service::PlanningService service(options, &g_stop);  // a signal ends its preload too
    std::fprintf(stderr, "fluentgrasp-service %s: domain %d, %d workers, queue %d\n",
                 service.instance_id().c_str(), options.domain_id, service.workers(),
                 options.queue_capacity);
    service.Run(g_stop);
    std::fprintf(stderr, "fluentgrasp-service %s: stopped\n", service.instance_id().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluentgrasp-service: %s\n", e.what());
    return 1;
  }
  return 0;
}
