// `fluentgrasp models`: loads a scenario's (or a user's) models and reports what it found:
// links, DoF, mimic couplings, shapes, the task vector's layout and the collision pairs.

#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "fg/models/collision.h"
#include "fg/models/error.h"
#include "fg/models/scenario.h"
#include "fg/models/urdf_loader.h"
#include "json_out.h"

namespace fg::cli {

std::string ScenarioHelp() {
  std::string list;
  for (const std::string& name : models::ScenarioNames()) list += (list.empty() ? "" : ", ") + name;
  return "Scenario name: " + list + " (default paper-basket)";
}

std::string PlacementHelp() {
  std::string help = "Object placement (default near):";
  for (const std::string& name : models::ScenarioNames()) {
    std::string list;
    for (const std::string& p : models::ScenarioPlacements(name)) list += (list.empty() ? "" : ", ") + p;
    help += "\n  " + name + ": " + list;
  }
  return help;
}

void AddModelsCommand(CLI::App* app, ModelsCommand* o) {
  CLI::App* cmd = app->add_subcommand("models", "Load a scenario's models and describe them");
  cmd->add_option("--scenario", o->scenario, ScenarioHelp());
  cmd->add_option("--placement", o->placement, PlacementHelp());
  cmd->add_option("--urdf", o->urdf, "Describe this URDF instead of a scenario");
  cmd->add_flag("--floating-base", o->floating_base, "With --urdf: add a 6-DoF floating base");
  cmd->add_flag("--json", o->json, "Print one JSON object instead of a summary");
}

int RunModels(const ModelsCommand& o) {
  nlohmann::json out;
  models::KinematicModel model;
  models::Scenario scenario;
  const bool from_scenario = o.urdf.empty();
  try {
    if (from_scenario) {
      scenario = models::MakeScenario(o.scenario, o.placement);
      model = scenario.model;
      out["scenario"] = scenario.name;
      out["placement"] = scenario.placement;
      out["placements"] = models::ScenarioPlacements(o.scenario);
    } else {
      models::UrdfOptions options;
      options.floating_base = o.floating_base;
      model = models::LoadUrdf(o.urdf, options);
      out["urdf"] = o.urdf;
    }
  } catch (const InputError& e) {
    out = {{"status", "invalid_input"}, {"message", e.what()}};
    if (o.json) {
      std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    } else {
      std::cerr << "fluentgrasp: " << e.what() << "\n";
    }
    return 1;
  }
  out["status"] = "success";
  out["message"] = "models loaded";
  out["links"] = model.num_bodies() - 1;  // without the world
  out["dofs"] = model.num_dofs();
  out["mimic_joints"] = model.num_mimic_joints();
  out["shapes"] = model.num_shapes();
  out["mass_kg"] = model.total_mass();
  nlohmann::json dofs = nlohmann::json::array();
  for (const models::Dof& d : model.dofs()) {
    nlohmann::json j = {{"name", d.name}, {"limited", d.limited}};
    if (d.limited) j["limits"] = {d.lower, d.upper};
    dofs.push_back(j);
  }
  out["dof_list"] = dofs;
  if (from_scenario) {
    nlohmann::json elements = nlohmann::json::array();
    for (const models::TaskElement& e : scenario.task.elements()) {
      elements.push_back({{"name", e.name}, {"type", models::ToString(e.type)}, {"dim", e.dim()}});
    }
    out["task_dim"] = scenario.task.dim();
    out["task_elements"] = elements;
    nlohmann::json pairs = nlohmann::json::array();
    for (const models::CollisionPair& p : scenario.pairs) {
      pairs.push_back({{"name", p.name}, {"threshold_m", p.threshold_m}});
    }
    out["collision_pairs"] = pairs;
    // Clearance of every pair at the start posture, as a first check that geometry is sane.
    const models::CollisionModel collision(model, scenario.pairs);
    models::KinematicState state(model);
    state.Update(scenario.q_start);
    std::vector<models::PairDistance> distances;
    collision.ComputeDistances(state, &distances);
    double min_clearance = INFINITY;
    for (const auto& d : distances) min_clearance = std::min(min_clearance, d.distance_m);
    out["start_min_clearance_m"] = min_clearance;
  }
  if (o.json) {
    std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    return 0;
  }
  std::cout << (from_scenario ? "scenario " + scenario.name + " (" + scenario.placement + ")"
                              : "URDF " + o.urdf)
            << "\n  links " << out["links"] << ", DoF " << out["dofs"] << " (mimic joints "
            << out["mimic_joints"] << "), shapes " << out["shapes"] << ", mass "
            << model.total_mass() << " kg\n";
  if (from_scenario) {
    std::cout << "  task vector " << scenario.task.dim() << "-D:";
    for (const models::TaskElement& e : scenario.task.elements()) {
      std::cout << " " << e.name << "(" << e.dim() << ")";
    }
    std::cout << "\n  collision pairs " << scenario.pairs.size()
              << ", minimum clearance at the start posture " << out["start_min_clearance_m"]
              << " m\n";
  }
  return 0;
}

}  // namespace fg::cli
