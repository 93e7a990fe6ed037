// `fluentgrasp taskmap build|list|show`: builds an object's task map (sampled grasps scored by
// force closure, clustered) into the store, lists the store, shows one map.

#include <cmath>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli.h"
#include "cli_cancel.h"
#include "fg/models/error.h"
#include "fg/planning/task_map_builder.h"
#include "json_out.h"

namespace fg::cli {
namespace {

std::filesystem::path StoreDirectory(const TaskMapCommand& o) {
  return o.directory.empty() ? planning::DefaultTaskMapDirectory() : std::filesystem::path(o.directory);
}

int ClosureCount(const planning::TaskMap& map, int cluster) {
  int n = 0;
  for (const auto& s : map.samples()) n += (s.quality < 0.0 && (cluster < 0 || s.cluster == cluster)) ? 1 : 0;
  return n;
}

nlohmann::json Describe(const planning::TaskMap& map, bool samples) {
  nlohmann::json out;
  out["signature"] = map.object_signature();
  out["hand"] = map.hand_name();
  out["format_version"] = map.format_version();
  out["num_samples"] = map.num_samples();
  out["num_force_closure"] = ClosureCount(map, -1);
  out["seed"] = map.parameters().seed;
  out["num_attempts"] = map.parameters().num_attempts;
  nlohmann::json counters = nlohmann::json::object();
  for (const auto& [name, value] : map.parameters().counters) counters[name] = value;
  out["counters"] = counters;
  out["clustering"] = {{"linkage", planning::ToString(map.parameters().clustering.linkage)},
                       {"cut_at_largest_gap", map.parameters().clustering.cut_at_largest_gap},
                       {"cut_distance", map.parameters().clustering.cut_distance},
                       {"min_cluster_size", map.parameters().clustering.min_cluster_size}};
  nlohmann::json clusters = nlohmann::json::array();
  for (int c = 0; c < map.num_clusters(); ++c) {
    const planning::TaskMapCluster& k = map.clusters()[static_cast<size_t>(c)];
    // (A map may leave a cluster's best sample unnamed: −1.)
    const nlohmann::json best_quality =
        k.best_sample >= 0 ? nlohmann::json(map.samples()[static_cast<size_t>(k.best_sample)].quality) : nlohmann::json();
    clusters.push_back({{"index", c},
                        {"size", k.size},
                        {"mean_position_m", {k.p_mean_OH.x(), k.p_mean_OH.y(), k.p_mean_OH.z()}},
                        {"best_sample", k.best_sample},
                        {"best_quality", best_quality},
                        {"num_force_closure", ClosureCount(map, c)},
                        {"medoid_sample", k.medoid_sample}});
  }
  out["clusters"] = clusters;
  int outliers = 0;
  for (const auto& s : map.samples()) outliers += s.cluster < 0 ? 1 : 0;
  out["num_outliers"] = outliers;
  if (samples) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& s : map.samples()) {
      list.push_back({{"p_OH_m", {s.p_OH.x(), s.p_OH.y(), s.p_OH.z()}},
                      {"q_OH_xyzw", {s.q_OH.x(), s.q_OH.y(), s.q_OH.z(), s.q_OH.w()}},
                      {"quality", s.quality},
                      {"cluster", s.cluster},
                      {"contacts", s.contacts.size()}});
    }
    out["samples"] = list;
  }
  return out;
}

void PrintSummary(const nlohmann::json& d) {
  std::cout << "task map " << d["signature"].get<std::string>() << " (hand " << d["hand"].get<std::string>()
            << "): " << d["num_samples"] << " grasps from " << d["num_attempts"] << " attempts, "
            << d["num_force_closure"] << " force closure, " << d["clusters"].size() << " clusters, "
            << d["num_outliers"] << " outliers\n";
  for (const auto& c : d["clusters"]) {
    const auto& p = c["mean_position_m"];
    std::printf("  cluster %d: %4d grasps, mean (%.3f, %.3f, %.3f) m, %d force closure, best quality %.4g\n",
                c["index"].get<int>(), c["size"].get<int>(), p[0].get<double>(), p[1].get<double>(),
                p[2].get<double>(), c["num_force_closure"].get<int>(),
                c["best_quality"].is_number() ? c["best_quality"].get<double>() : std::nan(""));
  }
}

int Build(const TaskMapCommand& o) {
  const planning::TaskMapStore store(StoreDirectory(o));
  const planning::ObjectTaskMapSpec spec = planning::ModelObjectTaskMapSpec(o.object);
  const planning::HandSpec hand = o.hand == "arm7" ? planning::Arm7Hand() : planning::HumanoidRightHand();
  planning::TaskMapBuildOptions options = planning::TaskMapBuildOptionsFor(hand);
  options.sampler.num_samples = o.samples;
  options.sampler.max_attempts = std::max(100000, 100 * o.samples);
  options.sampler.seed = o.seed;
  options.sampler.threads = o.threads;
  options.sampler.quality.torsional_friction_m = o.soft_finger_m;
  options.sampler.contact_tolerance_m = o.contact_tolerance_m;
  options.clustering.linkage = o.linkage == "single"     ? planning::Linkage::kSingle
                               : o.linkage == "complete" ? planning::Linkage::kComplete
                               : o.linkage == "average"  ? planning::Linkage::kAverage
                                                         : planning::Linkage::kWard;
  options.clustering.cut_at_largest_gap = o.cut_m == 0.0;
  if (o.cut_m > 0.0) options.clustering.cut_distance = o.cut_m;
  options.clustering.min_cluster_size = o.min_cluster_size;
  options.cluster_feature = o.feature == "hand-pose" ? planning::GraspClusterFeature::kHandPose
                                                     : planning::GraspClusterFeature::kContacts;
  const int num_line = o.feature == "hand-pose" ? 3 : 6;  // hand axis, or the line's projector
  options.clustering.weights.setConstant(3 + num_line, o.axis_weight);
  options.clustering.weights.head<3>().setOnes();
  std::string replaced;  // why a stored file that cannot be used is replaced
  if (!o.force) {
    const planning::TaskMapLoadResult loaded = store.Load(spec.signature, hand.name);
    const std::optional<planning::TaskMap>& found = loaded.map;
    if (!found && loaded.status.code != planning::TaskMapStoreCode::kNotFound) {
      replaced = loaded.status.message;
      if (!o.json) std::cerr << "  the stored file is replaced: " << replaced << "\n";
    }
    std::string stale;
    if (found && planning::TaskMapFits(*found, options, &stale)) {
      const nlohmann::json d = Describe(*found, false);
      if (o.json) {
        nlohmann::json out = {{"status", "success"}, {"cache_hit", true}, {"path", store.PathFor(spec.signature, hand.name).string()},
                              {"build_time_ms", 0.0}, {"map", d}};
        std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
      } else {
        std::cout << "in the store already (use --force to rebuild): " << store.PathFor(spec.signature, hand.name).string() << "\n";
        PrintSummary(d);
      }
      return 0;
    }
    if (found && !o.json) std::cerr << "  " << stale << "\n";
  }
  const bool bar = o.progress && !o.json;
  const auto start = std::chrono::steady_clock::now();
  // Ctrl-C stops the sampling (nothing is stored) and the command answers (cli_cancel.h).
  const InterruptScope interrupts(o.json ? QuitLine() : nullptr);
  std::optional<planning::TaskMap> built;
  try {
    built = planning::BuildTaskMap(
        hand, spec, options,
        [&](int valid, int wanted) {
          if (!bar) return;
          const int width = 30, filled = wanted > 0 ? std::min(width, width * valid / wanted) : 0;
          std::cerr << "\r  sampling [" << std::string(filled, '#') << std::string(width - filled, ' ') << "] "
                    << valid << "/" << wanted << " grasps" << std::flush;
        },
        [] { return Interrupted(); });
  } catch (const InputError&) {
    if (!Interrupted()) throw;
  }
  if (bar) std::cerr << "\n";
  if (Interrupted()) {
    const std::string message = "interrupted (Ctrl-C) while building the task map of " + spec.signature +
                                "; nothing was stored";
    Answer([&] { PrintFailure(o.json, "cancelled", message, "fluentgrasp taskmap build"); });
    return 1;
  }
  const planning::TaskMap& map = *built;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const planning::TaskMapStoreStatus saved = store.Save(map);
  const nlohmann::json d = Describe(map, false);
  // A map of other build options than the service's own is not one the service plans with:
  // it builds its own on first use, in place of this one.
  std::string unfit;
  const bool service_uses = planning::TaskMapFits(map, planning::TaskMapBuildOptionsFor(hand), &unfit);
  if (unfit.size() >= 9 && unfit.compare(unfit.size() - 9, 9, "; rebuilt") == 0) unfit.resize(unfit.size() - 9);
  if (o.json) {
    nlohmann::json out = {{"status", saved.ok() ? "success" : planning::ToString(saved.code)},
                          {"message", saved.message},
                          {"cache_hit", false},
                          {"path", saved.path.string()},
                          {"build_time_ms", ms},
                          {"map", d}};
    if (!replaced.empty()) out["replaced"] = replaced;
    out["service_uses"] = service_uses;
    if (!service_uses) out["service_note"] = "the service does not plan with this map: " + unfit;
    std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
  } else {
    PrintSummary(d);
    std::printf("built in %.0f ms; %s\n", ms,
                saved.ok() ? ("saved to " + saved.path.string()).c_str() : saved.message.c_str());
    if (!service_uses) {
      std::printf("note: the service does not plan with this map (%s); it builds its own on first use, in its "
                  "place\n", unfit.c_str());
    }
  }
  return saved.ok() ? 0 : 1;
}

int List(const TaskMapCommand& o) {
  const planning::TaskMapStore store(StoreDirectory(o));
  std::error_code error;
  if (std::filesystem::exists(store.directory(), error) && !std::filesystem::is_directory(store.directory(), error)) {
    const std::string message = "the task-map store '" + store.directory().string() + "' is not a directory";
    PrintFailure(o.json, "invalid_options", message, "fluentgrasp taskmap list");
    return 1;
  }
  // (A store no map was built into yet has no directory: said, a mistyped --dir shows.)
  const bool exists = std::filesystem::exists(store.directory(), error);
  if (error && error != std::errc::no_such_file_or_directory) {
    PrintFailure(o.json, "io_error", "cannot read the task-map store '" + store.directory().string() + "': " + error.message(),
                 "fluentgrasp taskmap list");
    return 1;
  }
  planning::TaskMapStoreStatus listed;
  const auto entries = store.List(&listed);
  if (!listed.ok()) {
    PrintFailure(o.json, planning::ToString(listed.code), listed.message, "fluentgrasp taskmap list");
    return 1;
  }
  nlohmann::json list = nlohmann::json::array();
  for (const auto& e : entries) {
    list.push_back({{"path", e.status.path.string()},
                    {"status", planning::ToString(e.status.code)},
                    {"message", e.status.message},
                    {"signature", e.object_signature},
                    {"hand", e.hand_name},
                    {"num_samples", e.num_samples},
                    {"num_clusters", e.num_clusters}});
  }
  if (o.json) {
    std::cout << nlohmann::json{{"status", "success"}, {"directory", store.directory().string()},
                                {"directory_exists", exists}, {"maps", list}}
                     .dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8)
              << "\n";
    return 0;
  }
  std::cout << store.directory().string() << ": " << entries.size() << " task map file(s)"
            << (exists ? "" : " (the directory does not exist yet: no map was stored there)") << "\n";
  for (const auto& e : entries) {
    if (e.status.ok()) {
      std::cout << "  " << e.object_signature << "  hand " << e.hand_name << ", " << e.num_samples << " grasps, "
                << e.num_clusters << " clusters  (" << e.status.path.filename().string() << ")\n";
    } else {
      std::cout << "  " << e.status.path.filename().string() << ": " << planning::ToString(e.status.code) << " — "
                << e.status.message << "\n";
    }
  }
  return 0;
}

int Show(const TaskMapCommand& o) {
  const planning::TaskMapStore store(StoreDirectory(o));
  const std::string signature =
      o.signature.empty() ? planning::ModelObjectTaskMapSpec(o.object).signature : o.signature;
  const planning::HandSpec hand = o.hand == "arm7" ? planning::Arm7Hand() : planning::HumanoidRightHand();
  const planning::TaskMapLoadResult loaded = store.Load(signature, hand.name);
  if (!loaded.status.ok()) {
    std::string message = loaded.status.message;
    // A model object's map that was never built (the service builds one on first use): how to.
    if (loaded.status.code == planning::TaskMapStoreCode::kNotFound && o.signature.empty()) {
      message += " (build it with `fluentgrasp taskmap build --object " + o.object + " --hand " + o.hand +
                 (o.directory.empty() ? std::string() : " --dir " + o.directory) + "`)";
    }
    if (o.json) {
      std::cout << nlohmann::json{{"status", planning::ToString(loaded.status.code)},
                                  {"message", message}}.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8)
                << "\n";
    } else {
      std::cerr << "fluentgrasp taskmap show: " << message << "\n";
    }
    return 1;
  }
  const nlohmann::json d = Describe(*loaded.map, o.list_samples);
  if (o.json) {
    nlohmann::json out = d;
    out["status"] = "success";
    out["path"] = loaded.status.path.string();
    std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
  } else {
    PrintSummary(d);
  }
  return 0;
}

}  // namespace

void AddTaskMapCommand(CLI::App* app, TaskMapCommand* o) {
  CLI::App* cmd = app->add_subcommand("taskmap", "Build, list or show task maps (sampled, clustered grasps)");
  cmd->add_option("action", o->action, "build | list | show")->required()->check(CLI::IsMember({"build", "list", "show"}));
  cmd->add_option("--object", o->object, "model object: basket, mug, box, cylinder")->capture_default_str();
  cmd->add_option("--hand", o->hand, "the hand that grasps: humanoid (right hand) or arm7 (maps of one object are kept per hand)")
      ->capture_default_str()
      ->check(CLI::IsMember({"humanoid", "arm7"}));
  cmd->add_option("--signature", o->signature, "show: the map of this object signature");
  cmd->add_option("--dir", o->directory, "task-map store directory (default: $FLUENTGRASP_TASKMAP_DIR, else $XDG_CACHE_HOME/fluentgrasp/taskmaps, else ~/.cache/fluentgrasp/taskmaps)");
  cmd->add_option("--samples", o->samples, "build: valid grasps to sample")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", o->seed, "build: sampler seed")->capture_default_str();
  cmd->add_option("--threads", o->threads, "build: threads (0 = every core)")->capture_default_str()->check(CLI::Range(0, 256));
  cmd->add_option("--linkage", o->linkage, "build: single, average, complete or ward")
      ->capture_default_str()->check(CLI::IsMember({"single", "average", "complete", "ward"}));
  cmd->add_option("--feature", o->feature, "build: cluster on the contacts (centroid and line) or the hand pose")
      ->capture_default_str()->check(CLI::IsMember({"contacts", "hand-pose"}));
  cmd->add_option("--cut", o->cut_m, "build: clustering cut distance (0 = at the dendrogram's largest gap)")
      ->capture_default_str()->check(FiniteRange(0.0, 100.0));
  cmd->add_option("--axis-weight", o->axis_weight, "build: clustering weight of the contacts' line or the hand axis [m²]")
      ->capture_default_str()->check(FiniteRange(0.0, 1e6));
  cmd->add_option("--min-cluster-size", o->min_cluster_size, "build: smaller clusters are outliers")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--soft-finger", o->soft_finger_m, "build: torsional friction of each contact [m] (0 = hard finger)")
      ->capture_default_str()->check(FiniteRange(0.0, 1.0));
  cmd->add_option("--contact-tolerance", o->contact_tolerance_m, "build: a finger segment this close touches [m]")
      ->capture_default_str()->check(FiniteRange(1e-6, 0.1));
  cmd->add_flag("--force", o->force, "build: rebuild even if the store has the map");
  cmd->add_flag("--json", o->json, "one JSON object on stdout");
  cmd->add_flag("!--no-progress", o->progress, "no progress bar");
  cmd->add_flag("--list-samples", o->list_samples, "show: every sample too");
}

int RunTaskMap(const TaskMapCommand& o) {
  try {
    if (o.action == "build") return Build(o);
    if (o.action == "list") return List(o);
    return Show(o);
  } catch (const InputError& e) {
    if (o.json) {
      std::cout << nlohmann::json{{"status", "invalid_input"}, {"message", e.what()}}.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    } else {
      std::cerr << "fluentgrasp taskmap: " << e.what() << "\n";
    }
    return 1;
  }
}

}  // namespace fg::cli
