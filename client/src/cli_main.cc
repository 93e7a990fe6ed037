// fluentgrasp — the command-line client. Thin main: parse, dispatch, exit code.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fastdds/dds/log/Log.hpp>
#include <algorithm>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli.h"
#include "cli_demo.h"
#include "cli_execute.h"
#include "dds_log.h"
#include "fg/idl/wire.h"
#include "fg/models/error.h"
#include "json_out.h"

namespace {

// Every command has deleted its DDS participants (and stopped its child processes) when it
// returns. What normal exit would add is Fast DDS's static teardown, which sleeps 100 ms
// unconditionally (RTPSDomain::stopAll) — a tenth of a CLI round trip. Its log and our streams
// flushed, the process ends without it.
[[noreturn]] void Finish(int code) {
  eprosima::fastdds::dds::Log::Flush();
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}

int Run(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) { Finish(Run(argc, argv)); }

namespace {

// Whether the command line asks for JSON output (also when it fails to parse).
bool WantsJson(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--json") return true;
  }
  return false;
}

int Run(int argc, char** argv) {
  fg::cli::LogDdsToStderr();
  CLI::App app{"fluentgrasp — grasp-and-reach motion planning (Gienger et al., Humanoids 2008)"};
  app.require_subcommand(1);
  fg::cli::ExecuteCommand execute;
  fg::cli::AddExecuteCommand(&app, &execute);
  fg::cli::ModelsCommand models;
  fg::cli::AddModelsCommand(&app, &models);
  fg::cli::PlanCommand plan;
  fg::cli::AddPlanCommand(&app, &plan);
  fg::cli::PerceiveCommand perceive;
  fg::cli::AddPerceiveCommand(&app, &perceive);
  fg::cli::TaskMapCommand taskmap;
  fg::cli::AddTaskMapCommand(&app, &taskmap);
  fg::cli::StatusCommand status;
  fg::cli::AddStatusCommand(&app, &status);
  fg::cli::DemoCommand demo;
  fg::cli::AddDemoCommand(&app, &demo);
  // A first word that is no subcommand is named (CLI11 says only "A subcommand is required").
  const std::function<bool(const CLI::App*)> every = [](const CLI::App*) { return true; };
  const std::vector<const CLI::App*> commands = static_cast<const CLI::App&>(app).get_subcommands(every);
  const bool named = argc > 1 && std::any_of(commands.begin(), commands.end(),
                                             [&](const CLI::App* sub) { return sub->check_name(argv[1]); });
  // So is an option before any subcommand that is none of the program's own (--help).
  const std::string first = argc > 1 ? std::string(argv[1]).substr(0, std::string(argv[1]).find('=')) : "";
  const bool stray_option = argc > 1 && argv[1][0] == '-' && app.get_option_no_throw(first) == nullptr;
  if (argc > 1 && ((argv[1][0] != '-' && !named) || stray_option)) {
    std::string known;
    for (const CLI::App* sub : commands) known += (known.empty() ? "" : ", ") + sub->get_name();
    const std::string message =
        stray_option ? "unknown option '" + first + "' before the subcommand: options follow it (fluentgrasp plan " +
                           first + " ...; subcommands: " + known + ")"
                     : std::string("unknown subcommand '") + argv[1] + "' (known: " + known + ")";
    if (WantsJson(argc, argv)) {
      std::cout << nlohmann::json{{"status", "invalid_options"}, {"message", message}}.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8)
                << "\n";
    }
    std::cerr << "fluentgrasp: " << message << "\nRun with --help for more information.\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // A refused option is an answer too: with --json, one object on stdout naming it.
    if (e.get_exit_code() != 0 && WantsJson(argc, argv)) {
      std::cout << nlohmann::json{{"status", "invalid_options"}, {"message", e.what()}}.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    }
    return app.exit(e) == 0 ? 0 : 2;  // (--help: 0) a usage error: 2, as the other refusals, not CLI11's own codes
  }
  // $FG_DOMAIN_ID is the --domain default of every command that has the option: a value that
  // is not a domain id is refused, naming it, unless --domain overrides it.
  std::string domain_error;
  fg::idl::DomainFromEnvironment(0, &domain_error);
  for (const CLI::App* sub : app.get_subcommands()) {
    const CLI::Option* domain = sub->get_option_no_throw("--domain");
    if (domain_error.empty() || domain == nullptr || domain->count() > 0) continue;
    const CLI::Option* local = sub->get_option_no_throw("--local");
    // (the demo picks a domain of its own; a --local plan uses none)
    if (sub->get_name() == "demo" || (local != nullptr && local->count() > 0)) continue;
    if (WantsJson(argc, argv)) {
      std::cout << nlohmann::json{{"status", "invalid_options"}, {"message", domain_error}}.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    }
    std::cerr << "fluentgrasp: " << domain_error << "\n";
    return 2;
  }
  try {
    if (app.got_subcommand("execute")) return fg::cli::RunExecute(execute);
    if (app.got_subcommand("models")) return fg::cli::RunModels(models);
    if (app.got_subcommand("plan")) return fg::cli::RunPlan(plan);
    if (app.got_subcommand("perceive")) return fg::cli::RunPerceive(perceive);
    if (app.got_subcommand("taskmap")) return fg::cli::RunTaskMap(taskmap);
    if (app.got_subcommand("status")) return fg::cli::RunStatus(status);
    if (app.got_subcommand("demo")) return fg::cli::RunDemo(demo);
  } catch (const fg::InputError& e) {  // a file or value given (a profile, a cloud, a URDF)
    if (WantsJson(argc, argv)) {
      std::cout << nlohmann::json{{"status", "invalid_input"}, {"message", e.what()}}.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8)
                << "\n";
    }
    std::cerr << "fluentgrasp: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    if (WantsJson(argc, argv)) std::cout << nlohmann::json{{"status", "error"}, {"message", e.what()}}.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    std::cerr << "fluentgrasp: " << e.what() << "\n";
    return 1;
  }
  return 2;
}

}  // namespace
