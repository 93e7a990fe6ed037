#include "fg/planning/task_map_builder.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>

#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "fg/models/urdf_loader.h"
#include "parallel_for.h"

namespace fg::planning {
namespace {

// The grasp model's version, recorded in the map (stored maps of another are rebuilt):
// 1 rigid fingers, 2 adaptive, 3 adaptive with the roll checks' finger stops bisected to the
// touching angle, 4 (and 5 for rigid fingers) with the wrench hulls qhull refuses for precision
// taken of the joggled wrenches, 6 (7) with every wrench hull of the joggled wrenches.
std::int64_t SamplerModel(const TaskMapBuildOptions& options) { return options.sampler.adaptive_fingers ? 6 : 7; }

TaskMapHeader MakeHeader(const HandSpec& hand, const std::string& signature,
                         const GraspSamplingResult& sampling, const TaskMapBuildOptions& options) {
  TaskMapHeader header;
  header.object_signature = signature;
  header.hand_name = hand.name;
  header.parameters.seed = options.sampler.seed;
  header.parameters.num_requested = options.sampler.num_samples;
  header.parameters.num_attempts = sampling.attempts;
  header.parameters.quality = options.sampler.quality;
  header.parameters.clustering = options.clustering;
  for (const auto& [reason, count] : sampling.rejected) {
    header.parameters.counters.emplace_back("rejected_" + reason, count);
  }
  int closures = 0;
  for (const GraspSample& s : sampling.samples) closures += s.quality.force_closure() ? 1 : 0;
  header.parameters.counters.emplace_back("force_closure", closures);
  header.parameters.counters.emplace_back("sampler_model", SamplerModel(options));
  header.parameters.counters.emplace_back("cluster_feature",
                                          static_cast<std::int64_t>(options.cluster_feature));
  // What TaskMapFits compares beyond the parameters: the hand and the sampler's settings.
  header.parameters.counters.emplace_back("hand_digest", static_cast<std::int64_t>(HandDigest(hand)));
  header.parameters.counters.emplace_back("sampler_recipe",
                                          static_cast<std::int64_t>(SamplerRecipeDigest(options)));
  return header;
}

std::int64_t Counter(const TaskMap& map, const std::string& name) {
  for (const auto& [n, v] : map.parameters().counters) {
    if (n == name) return v;
  }
  return -1;
}

}  // namespace

std::uint64_t SamplerRecipeDigest(const TaskMapBuildOptions& options) {
  const GraspSamplerOptions& s = options.sampler;
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  auto bytes = [&](const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  auto real = [&](double v) { bytes(&v, sizeof(v)); };
  auto integer = [&](std::int64_t v) { bytes(&v, sizeof(v)); };
  real(s.contact_tolerance_m);
  real(s.max_penetration_m);
  real(s.retract_step_m);
  real(s.max_retract_m);
  real(s.finger_step_rad);
  integer(s.max_attempts);
  integer(s.adaptive_fingers ? 1 : 0);
  for (int i = 0; i < 3; ++i) real(options.grasp_point_H[i]);
  for (int i = 0; i < 3; ++i) real(options.grasp_axis_H[i]);
  real(options.roll_check_rad);
  integer(options.roll_checks_per_cluster);
  real(options.roll_check_torsional_friction_m);
  return h & 0x7fffffffffffffffull;
}

bool TaskMapFits(const TaskMap& map, const TaskMapBuildOptions& options, std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why) *why = "the stored map of \"" + map.object_signature() + "\" was built " + m + "; rebuilt";
    return false;
  };
  const TaskMapParameters& p = map.parameters();
  if (p.seed != options.sampler.seed) return fail("with seed " + std::to_string(p.seed));
  if (p.num_requested != options.sampler.num_samples) return fail("with " + std::to_string(p.num_requested) + " samples");
  if (!SameOptions(p.quality, options.sampler.quality)) return fail("with other force-closure options");
  if (!SameOptions(p.clustering, options.clustering)) return fail("with other clustering options");
  if (Counter(map, "sampler_model") != SamplerModel(options)) return fail("by another version of the grasp sampler");
  if (Counter(map, "cluster_feature") != static_cast<std::int64_t>(options.cluster_feature)) {
    return fail("clustered on another feature");
  }
  if (p.roll_check.roll_rad != options.roll_check_rad) return fail("with other roll checks");
  if (Counter(map, "hand_digest") < 0 || Counter(map, "sampler_recipe") < 0) {
    return fail("by an earlier version, which recorded neither the hand nor the sampler's settings");
  }
  if (options.hand_digest != 0 &&
      Counter(map, "hand_digest") != static_cast<std::int64_t>(options.hand_digest)) {
    return fail("for another hand named \"" + map.hand_name() + "\" (its links, joints or shapes differ)");
  }
  if (Counter(map, "sampler_recipe") != static_cast<std::int64_t>(SamplerRecipeDigest(options))) {
    return fail("with other sampler settings (contact tolerance, penetration, retraction, finger steps, "
                "attempts, grasp centre or axis, roll checks)");
  }
  if (map.num_clusters() == 0) return fail("without a cluster");
  if (options.roll_check_rad > 0.0 && (p.roll_check.point_H - options.grasp_point_H).norm() > 1e-9) {
    return fail("with roll checks about another grasp centre");
  }
  return true;
}

TaskMapBuildOptions TaskMapBuildOptionsFor(const HandSpec& hand) {
  TaskMapBuildOptions options;
  options.grasp_point_H = hand.grasp_point_H;
  options.hand_digest = HandDigest(hand);
  return options;
}

namespace {

// An object URDF's rigid parts for the GraspEvaluator, in the frame of its root link (the
// object frame O of the map), at the neutral configuration.
std::vector<GraspEvaluator::Part> UrdfParts(const std::string& urdf) {
  models::ModelBuilder builder;
  models::AddUrdf(urdf, models::UrdfOptions{}, &builder);
  const models::KinematicModel m = std::move(builder).Build();
  FG_THROW_UNLESS(m.num_bodies() > 1, "the object URDF ", urdf, " has no link");
  models::KinematicState state(m);
  state.Update(m.NeutralConfiguration());
  return GraspEvaluator::ObjectParts(state, 1);
}

// The map with its roll checks (TaskMapBuildOptions::roll_check_rad), on every core.
TaskMap WithRollChecks(const TaskMap& map, const HandSpec& hand, const std::vector<GraspEvaluator::Part>& parts,
                       const TaskMapBuildOptions& o) {
  if (!(o.roll_check_rad > 0.0) || o.roll_checks_per_cluster <= 0) return map;
  GraspSamplerOptions check;
  check.quality.torsional_friction_m = o.roll_check_torsional_friction_m;
  std::unique_ptr<GraspEvaluator> evaluator;
  try {
    evaluator = std::make_unique<GraspEvaluator>(hand, parts, check);
  } catch (const InputError&) {
    return map;  // e.g. an object of meshes only, without a volume: not checked
  }
  // Each cluster's best force-closure members, as the grasp planner takes its candidates.
  std::vector<std::vector<int>> members(static_cast<size_t>(map.num_clusters()));
  for (int i = 0; i < map.num_samples(); ++i) {
    const TaskMapSample& s = map.samples()[static_cast<size_t>(i)];
    if (s.cluster >= 0 && s.quality < 0.0) members[static_cast<size_t>(s.cluster)].push_back(i);
  }
  std::vector<int> todo;
  for (auto& m : members) {
    std::stable_sort(m.begin(), m.end(), [&](int a, int b) {
      return map.samples()[static_cast<size_t>(a)].quality < map.samples()[static_cast<size_t>(b)].quality;
    });
    for (size_t k = 0; k < m.size() && static_cast<int>(k) < o.roll_checks_per_cluster; ++k) todo.push_back(m[k]);
  }
  std::vector<TaskMapSample> samples = map.samples();
  const Eigen::Vector3d axis_H = o.grasp_axis_H.normalized();
  internal::ParallelFor(todo.size(), o.sampler.threads, [&](size_t k) {
    TaskMapSample& s = samples[static_cast<size_t>(todo[k])];
    bool holds = true;
    for (const double roll : {o.roll_check_rad, -o.roll_check_rad}) {
      const Eigen::Isometry3d X_OP = s.X_OH() * Eigen::Translation3d(o.grasp_point_H) *
                                     Eigen::AngleAxisd(roll, axis_H) * Eigen::Translation3d(-o.grasp_point_H);
      GraspSample grasp;
      if (!evaluator->Evaluate(X_OP, &grasp).empty() || !grasp.quality.force_closure()) {
        holds = false;
        break;
      }
    }
    s.holds_at_roll = holds ? 1 : 0;
  });
  TaskMapHeader header = map.header();
  header.parameters.roll_check.roll_rad = o.roll_check_rad;
  header.parameters.roll_check.point_H = o.grasp_point_H;
  header.parameters.roll_check.axis_H = axis_H;
  header.parameters.roll_check.torsional_friction_m = o.roll_check_torsional_friction_m;
  return TaskMap::Create(std::move(header), std::move(samples), map.clusters());
}

}  // namespace

ClusteringOptions DefaultTaskMapClustering() {
  ClusteringOptions o;
  o.linkage = Linkage::kWard;
  o.cut_at_largest_gap = true;
  o.cut_distance = 1.0;  // used only if the hierarchy has fewer than two significant merges
  o.min_cluster_size = 10;
  constexpr double kLineWeight = 0.15 * 0.15;  // [m²]
  o.weights.resize(9);
  o.weights << 1.0, 1.0, 1.0, kLineWeight, kLineWeight, kLineWeight, kLineWeight, kLineWeight,
      kLineWeight;
  return o;
}

std::vector<std::string> ModelObjectNames() { return {"basket", "mug", "box", "cylinder"}; }

ObjectTaskMapSpec ModelObjectTaskMapSpec(const std::string& name) {
  ObjectTaskMapSpec spec;
  spec.name = name;
  spec.signature = "model:" + name;
  if (name == "basket") {
    spec.sample_bodies = {"handle_top", "handle_left", "handle_right"};
  } else {
    bool known = false;
    std::string list;
    for (const std::string& n : ModelObjectNames()) {
      known = known || n == name;
      list += (list.empty() ? "" : ", ") + n;
    }
    FG_THROW_UNLESS(known, "no task-map recipe for object \"", name, "\" (known: ", list, ")");
  }
  spec.urdf = models::ModelPath(name);
  return spec;
}

TaskMap MakeTaskMap(const HandSpec& hand, const std::string& signature,
                    const GraspSamplingResult& sampling, const TaskMapBuildOptions& options) {
  FG_THROW_UNLESS(!sampling.samples.empty(), "no valid grasp among ", sampling.attempts,
                  " attempts on object \"", signature, "\"");
  std::vector<TaskMapSample> samples;
  samples.reserve(sampling.samples.size());
  for (const GraspSample& g : sampling.samples) {
    TaskMapSample s;
    s.p_OH = g.X_OP.translation();
    s.q_OH = Eigen::Quaterniond(g.X_OP.linear()).normalized();
    s.quality = g.quality.quality;
    s.contacts = g.contacts;
    samples.push_back(std::move(s));
  }
  const TaskMap raw =
      TaskMap::Create(MakeHeader(hand, signature, sampling, options), std::move(samples), {});
  TaskMap map = options.cluster_feature == GraspClusterFeature::kContacts
                    ? ClusterTaskMapByContacts(raw, options.clustering)
                    : ClusterTaskMap(raw, options.clustering, nullptr, options.grasp_point_H, options.grasp_axis_H);
  // A map without a cluster offers the planner nothing to aim at: not a map to store.
  FG_THROW_UNLESS(map.num_clusters() > 0, "the ", map.num_samples(), " valid grasps of ", sampling.attempts,
                  " attempts on object \"", signature, "\" form no cluster of ", options.clustering.min_cluster_size,
                  " or more: too few grasps for a task map");
  return map;
}

namespace {

// More samples than the clustering takes failed only once they were sampled (minutes later).
void RequireClusterable(const TaskMapBuildOptions& options) {
  FG_THROW_UNLESS(options.clustering.linkage == Linkage::kSingle ||
                      options.sampler.num_samples <= kMaxPointsForMatrixLinkage,
                  "a task map of ", options.sampler.num_samples, " samples cannot be clustered with ",
                  ToString(options.clustering.linkage), " linkage (at most ", kMaxPointsForMatrixLinkage,
                  " samples; single linkage takes any number)");
}

}  // namespace

TaskMap BuildTaskMap(const HandSpec& hand, const ObjectTaskMapSpec& object,
                     const TaskMapBuildOptions& options, const std::function<void(int, int)>& progress,
                     const std::function<bool()>& cancel) {
  RequireClusterable(options);
  TaskMapBuildOptions o = options;
  if (o.sampler.sample_bodies.empty()) o.sampler.sample_bodies = object.sample_bodies;
  const GraspSamplingResult sampling = SampleGrasps(hand, object.urdf, o.sampler, progress, cancel);
  FG_THROW_UNLESS(!sampling.cancelled, "building the task map of \"", object.signature,
                  "\" was cancelled");
  return WithRollChecks(MakeTaskMap(hand, object.signature, sampling, o), hand, UrdfParts(object.urdf), o);
}

TaskMap BuildTaskMap(const HandSpec& hand, const std::vector<models::Shape>& object_shapes,
                     const std::string& signature, const TaskMapBuildOptions& options,
                     const std::function<void(int, int)>& progress,
                     const std::function<bool()>& cancel) {
  RequireClusterable(options);
  const GraspSamplingResult sampling =
      SampleGrasps(hand, object_shapes, signature, options.sampler, progress, cancel);
  FG_THROW_UNLESS(!sampling.cancelled, "building the task map of \"", signature, "\" was cancelled");
  return WithRollChecks(MakeTaskMap(hand, signature, sampling, options), hand,
                        {GraspEvaluator::Part{signature, object_shapes}}, options);
}

std::filesystem::path DefaultTaskMapDirectory() {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v != nullptr ? std::string(v) : std::string();
  };
  if (!env("FLUENTGRASP_TASKMAP_DIR").empty()) return env("FLUENTGRASP_TASKMAP_DIR");
  if (!env("XDG_CACHE_HOME").empty()) return std::filesystem::path(env("XDG_CACHE_HOME")) / "fluentgrasp" / "taskmaps";
  if (!env("HOME").empty()) return std::filesystem::path(env("HOME")) / ".cache" / "fluentgrasp" / "taskmaps";
  return "fluentgrasp-taskmaps";
}

TaskMap FindOrBuildTaskMap(const TaskMapStore& store, const std::string& signature,
                           const std::string& hand_name, const std::function<TaskMap()>& build,
                           TaskMapLookup* lookup, const TaskMapBuildOptions* expected) {
  FG_DEMAND(build != nullptr);
  TaskMapLookup local;
  TaskMapLookup& out = lookup != nullptr ? *lookup : local;
  out = TaskMapLookup{};
  TaskMapLoadResult loaded = store.Load(signature, hand_name);
  out.load = loaded.status;
  std::string stale;
  const bool fits = !loaded.status.ok() || expected == nullptr || TaskMapFits(*loaded.map, *expected, &stale);
  if (loaded.status.ok() && fits) {
    out.cache_hit = true;
    return std::move(*loaded.map);
  }
  if (loaded.status.ok()) out.load.message = stale;
  const auto start = std::chrono::steady_clock::now();
  TaskMap map = build();
  FG_THROW_UNLESS(map.object_signature() == signature && map.hand_name() == hand_name,
                  "the build for the map of \"", signature, "\" for hand \"", hand_name,
                  "\" returned the map of \"", map.object_signature(), "\" for hand \"", map.hand_name(), "\"");
  out.build_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  out.rebuilt = true;
  out.save = store.Save(map);
  return map;
}

}  // namespace fg::planning
