// fluentgrasp-service — the planning service over DDS. Thin main: parse the options, build the
// service, stop it on SIGINT or SIGTERM, return an exit code (0 after a clean stop).

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>

#include "fg/idl/wire.h"
#include "fg/models/error.h"
#include "fg/service/planning_service.h"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void OnSignal(int) { g_stop.store(true); }

// Whether argv gives option `name` ("--profile x" or "--profile=x").
bool OnCommandLine(int argc, char** argv, const std::string& name) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == name || a.compare(0, name.size() + 1, name + "=") == 0) return true;
  }
  return false;
}

// The --config file argv names, or empty.
std::string ConfigFile(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) return argv[i + 1];
    if (a.compare(0, 9, "--config=") == 0) return a.substr(9);
  }
  return {};
}

// The directory of the --config file argv names, or empty.
std::filesystem::path ConfigDirectory(int argc, char** argv) {
  const std::string file = ConfigFile(argc, argv);
  return file.empty() ? std::filesystem::path() : std::filesystem::absolute(file).parent_path();
}

// A relative path the configuration file gives is taken from the file's own directory (so
// /etc/fluentgrasp/service.toml's "profiles/localhost.xml" is /etc/fluentgrasp/profiles/…
// wherever the service starts); one the command line gives, from the working directory.
CLI::Validator FromConfigDirectory(int argc, char** argv, const std::string& name) {
  const std::filesystem::path dir = ConfigDirectory(argc, argv);
  const bool given = OnCommandLine(argc, argv, name);
  return CLI::Validator(
      [dir, given](std::string& value) {
        if (!given && !dir.empty() && !value.empty() && std::filesystem::path(value).is_relative()) {
          value = (dir / value).lexically_normal().string();
        }
        return std::string();
      },
      "");
}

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
                 "Fast DDS XML profiles file (e.g. deploy/profiles/localhost.xml; in --config: relative to its directory)")
      ->transform(FromConfigDirectory(argc, argv, "--profile"))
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
      ->transform(FromConfigDirectory(argc, argv, "--robot"))
      ->check(CLI::ExistingFile);
  app.add_option("--taskmap-dir", options.taskmap_directory,
                 "task-map store (default: $FLUENTGRASP_TASKMAP_DIR, else $XDG_CACHE_HOME/fluentgrasp/taskmaps, else ~/.cache/fluentgrasp/taskmaps)")
      ->transform(FromConfigDirectory(argc, argv, "--taskmap-dir"));
  app.add_flag("--verbose", options.verbose, "one line per request on stderr");
  // The parser reads the configuration file as it meets --config: a FIFO would block it.
  if (const std::string config = ConfigFile(argc, argv); !config.empty()) {
    if (const std::string why = fg::UnreadableFileReason(config); !why.empty()) {
      std::fprintf(stderr, "fluentgrasp-service: --config %s cannot be read: %s\n", config.c_str(), why.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // (--help: 0) a usage error: 2, as the other refusals, not CLI11's own codes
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
    {
      // A store it cannot write keeps no map it builds: said now, not in a request's note.
      const std::filesystem::path& store = service.taskmap_directory();
      std::error_code ec;
      std::filesystem::create_directories(store, ec);
      if (ec || access(store.c_str(), W_OK) != 0) {
        std::fprintf(stderr,
                     "fluentgrasp-service: warning: the task-map store %s cannot be written (%s): maps built "
                     "are kept in memory only (give --taskmap-dir)\n",
                     store.c_str(), ec ? ec.message().c_str() : std::strerror(errno));
      }
    }
    service.Run(g_stop);
    std::fprintf(stderr, "fluentgrasp-service %s: stopped\n", service.instance_id().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluentgrasp-service: %s\n", e.what());
    return 1;
  }
  return 0;
}
