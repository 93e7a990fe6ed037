#include "cli_demo.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "cli.h"
#include "cli_cancel.h"
#include "cli_execute.h"
#include "json_out.h"

namespace fg::cli {
namespace {

// A process started from a sibling executable, stopped (SIGTERM, then SIGKILL) when it goes,
// and sent SIGTERM by the kernel if the demo itself ends first (killed, or a second Ctrl-C).
class Child {
 public:
  Child(const std::filesystem::path& binary, std::vector<std::string> args, bool quiet) {
    args.insert(args.begin(), binary.string());
    const pid_t demo = getpid();
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != demo) _exit(1);  // the demo ended before the line above
      // A group of its own: a terminal's Ctrl-C goes to the demo alone, which finishes the
      // placement under way and stops this process itself (else it stopped in mid-execution).
      setpgid(0, 0);
      if (quiet) {
        if (FILE* null = std::fopen("/dev/null", "w")) dup2(fileno(null), STDOUT_FILENO);
      }
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      std::perror(("fluentgrasp demo: cannot start " + args[0]).c_str());
      _exit(127);
    }
  }
  ~Child() { Stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool started() const { return pid_ > 0; }
  void Stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 100; ++i) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ::kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

std::filesystem::path OwnDirectory() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::current_path() : self.parent_path();
}

}  // namespace

void AddDemoCommand(CLI::App* app, DemoCommand* o) {
  CLI::App* cmd = app->add_subcommand(
      "demo", "Run the whole system here: service, simulated robot per placement, plan from its camera, execute");
  cmd->add_option("--placements", o->placements, "Basket placements, in order")
      ->delimiter(',')
      ->check(CLI::IsMember({"near", "far", "left"}))
      ->capture_default_str();
  cmd->add_option("--domain", o->domain, "DDS domain id (default 100 + pid % 100)")->check(CLI::Range(-1, 232));
  cmd->add_option("--profile", o->profile, "Fast DDS XML profile (default: the repository's localhost-only one)");
  cmd->add_option("--speed", o->speed, "Robot speed-up over real time (0 = as fast as it can)")
      ->capture_default_str()
      ->check(FiniteRange(0.0, 1e6));
  cmd->add_flag("--json", o->json, "Print one JSON object (every placement's plan and execution)");
}

int RunDemo(const DemoCommand& o) {
  const std::filesystem::path bin = OwnDirectory();
  const std::string profile = !o.profile.empty() ? o.profile : std::string(FG_LOCALHOST_PROFILE);
  const int domain = o.domain >= 0 ? o.domain : 100 + static_cast<int>(getpid() % 100);
  std::ostream& log = o.json ? std::cerr : std::cout;
  // A demo that cannot start says why: on stderr, and with --json as its one object.
  auto refuse = [&](const std::string& message) {
    std::cerr << "fluentgrasp demo: " << message << "\n";
    if (o.json) {
      std::cout << nlohmann::json{{"status", "invalid_options"}, {"message", message}}.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8)
                << "\n";
    }
    return 1;
  };
  for (const char* name : {"fluentgrasp-service", "fluentgrasp-robot-sim"}) {
    if (!std::filesystem::exists(bin / name)) {
      return refuse((bin / name).string() + " is missing (build it beside fluentgrasp)");
    }
  }
  if (!std::filesystem::exists(profile)) return refuse("the DDS profile " + profile + " does not exist (give --profile)");
  // Ctrl-C ends the placement under way (its execute answers) and the demo after it.
  const InterruptScope interrupts(o.json ? QuitLine() : nullptr);
  log << "== fluentgrasp demo on DDS domain " << domain << " (" << profile << ")\n" << std::flush;
  Child service(bin / "fluentgrasp-service", {"--domain", std::to_string(domain), "--profile", profile}, o.json);
  if (!service.started()) return 1;
  nlohmann::json runs = nlohmann::json::array();
  int grasped = 0;
  for (const std::string& placement : o.placements) {
    log << "== basket " << placement << ": robot-sim, plan from its camera cloud, execute\n" << std::flush;
    Child robot(bin / "fluentgrasp-robot-sim",
                {"--domain", std::to_string(domain), "--profile", profile, "--placement", placement, "--speed",
                 std::to_string(o.speed)},
                true);
    ExecuteCommand execute;
    execute.placement = placement;
    execute.domain = domain;
    execute.profile = profile;
    execute.use_cloud = true;
    execute.wait_s = 30.0;
    execute.json = o.json;
    int status = 0;
    if (o.json) {
      // execute prints one JSON object: capture it into this demo's one object.
      std::ostringstream captured;
      std::string error;
      {
        // std::cout back on its own buffer however RunExecute leaves (an exception included).
        struct Restore {
          std::streambuf* previous;
          ~Restore() { std::cout.rdbuf(previous); }
        } restore{std::cout.rdbuf(captured.rdbuf())};
        try {
          status = RunExecute(execute);
        } catch (const std::exception& e) {
          status = 1;
          error = e.what();
        }
      }
      nlohmann::json run = nlohmann::json::parse(captured.str(), nullptr, false);
      if (run.is_discarded()) run = {{"output", captured.str()}};
      if (!error.empty()) run = {{"status", "error"}, {"message", error}};
      run["placement"] = placement;
      run["exit_code"] = status;
      runs.push_back(run);
    } else {
      status = RunExecute(execute);
    }
    robot.Stop();
    grasped += status == 0 ? 1 : 0;
    if (Interrupted()) break;
  }
  service.Stop();
  const int rc = std::system("fastdds shm clean >/dev/null 2>&1");  // fastdds-tools may be absent
  (void)rc;
  const int total = static_cast<int>(o.placements.size());
  Answer([&] {
    if (o.json) {
      std::cout << nlohmann::json{{"status", Interrupted()      ? "cancelled"
                                             : grasped == total ? "success"
                                             : grasped > 0      ? "partly_grasped"
                                                                : "nothing_grasped"},
                                  {"domain", domain},
                                  {"grasped", grasped},
                                  {"placements", total},
                                  {"runs", runs}}
                       .dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8)
                << "\n";
    } else {
      std::cout << "== grasped and lifted at " << grasped << " of " << total << " placements"
                << (Interrupted() ? " (interrupted: Ctrl-C)" : "") << "\n";
    }
  });
  return grasped == total && !Interrupted() ? 0 : 1;  // every placement, or a failure
}

}  // namespace fg::cli
