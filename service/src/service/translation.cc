#include "translation.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <set>

#include "fg/models/error.h"

namespace fg::service {
namespace {

constexpr std::uint64_t kMaxRowPadding = 4096;  // bytes a cloud's row may have beyond its points

// A request that fails a check: thrown inside this file only, caught in TranslateRequest.
struct Reject {
  JobStatus status;
  std::string message;
};

template <typename... Args>
[[noreturn]] void Fail(JobStatus status, const Args&... args) {
  throw Reject{status, internal::Concat(args...)};
}

template <typename... Args>
void Malformed(bool ok, const Args&... args) {
  if (!ok) Fail(JobStatus::kMalformedRequest, args...);
}

template <typename... Args>
void BadOption(bool ok, const Args&... args) {
  if (!ok) Fail(JobStatus::kInvalidOptions, args...);
}

std::string Fmt(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", v);
  return buffer;
}

void CheckString(const std::string& s, const char* field, const RequestLimits& limits) {
  Malformed(static_cast<int>(s.size()) <= limits.max_string_length, field, " has ", s.size(),
            " characters, more than ", limits.max_string_length);
  Malformed(s.find('\0') == std::string::npos, field, " contains a NUL character");
}

void CheckFinite(const std::vector<double>& v, const char* field) {
  for (size_t i = 0; i < v.size(); ++i) {
    Malformed(std::isfinite(v[i]), field, "[", i, "] is ", Fmt(v[i]), ", not a finite number");
  }
}

Eigen::VectorXd ToVector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void CheckCoordinate(double v, const std::string& what, int i, const RequestLimits& limits) {
  Malformed(std::isfinite(v), what, "[", i, "] is ", Fmt(v), ", not a finite number");
  Malformed(std::abs(v) <= limits.max_coordinate_m, what, "[", i, "] is ", Fmt(v), " m, beyond ±",
            Fmt(limits.max_coordinate_m), " m");
}

Eigen::Isometry3d ToPose(const idl::Pose& pose, const std::string& what,
                         const RequestLimits& limits) {
  for (int i = 0; i < 3; ++i) CheckCoordinate(pose.position()[i], what + " position", i, limits);
  for (int i = 0; i < 4; ++i) {
    Malformed(std::isfinite(pose.orientation()[i]), what, " orientation[", i, "] is ",
              Fmt(pose.orientation()[i]), ", not a finite number");
  }
  const auto& o = pose.orientation();
  Eigen::Quaterniond q(o[3], o[0], o[1], o[2]);  // w, x, y, z
  Malformed(std::abs(q.norm() - 1.0) <= 1e-3, what, " orientation (x y z w) has norm ",
            Fmt(q.norm()), ", not 1 (±1e-3)");
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() << pose.position()[0], pose.position()[1], pose.position()[2];
  return X;
}

// A sensor_msgs/PointCloud2 with FLOAT32 x, y, z: every size consistent, at least one finite
// point. Big-endian data is not read. The bytes are moved out of `cloud`.
SceneCloud ToCloud(sensor_msgs::msg::PointCloud2* cloud_in, const RequestLimits& limits) {
  const sensor_msgs::msg::PointCloud2& cloud = *cloud_in;
  const std::uint64_t points = std::uint64_t{cloud.width()} * cloud.height();
  Malformed(points > 0, "cloud is ", cloud.width(), " × ", cloud.height(), ": no points");
  Malformed(points <= limits.max_cloud_points, "cloud has ", points, " points, more than ",
            limits.max_cloud_points);
  Malformed(!cloud.is_bigendian(), "cloud is big-endian; only little-endian clouds are read");
  Malformed(cloud.point_step() > 0 && cloud.point_step() <= 4096, "cloud point_step is ",
            cloud.point_step(), "; it must be in [1, 4096]");
  Malformed(std::uint64_t{cloud.row_step()} >= std::uint64_t{cloud.width()} * cloud.point_step(),
            "cloud row_step ", cloud.row_step(), " is less than width × point_step = ",
            std::uint64_t{cloud.width()} * cloud.point_step());
  // A row's padding is for alignment; beyond it the bytes are memory the points do not need.
  Malformed(std::uint64_t{cloud.row_step()} <= std::uint64_t{cloud.width()} * cloud.point_step() + kMaxRowPadding,
            "cloud row_step ", cloud.row_step(), " is more than ", kMaxRowPadding,
            " bytes beyond width × point_step = ", std::uint64_t{cloud.width()} * cloud.point_step());
  const std::uint64_t expected = std::uint64_t{cloud.row_step()} * cloud.height();
  Malformed(cloud.data().size() == expected, "cloud data has ", cloud.data().size(),
            " bytes; row_step × height = ", expected);
  Malformed(expected <= limits.max_cloud_bytes, "cloud has ", expected, " bytes, more than ", limits.max_cloud_bytes);
  SceneCloud out;
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const sensor_msgs::msg::PointField* field = nullptr;
    for (const auto& f : cloud.fields()) {
      if (f.name() != axes[a]) continue;
      Malformed(field == nullptr, "cloud has two fields \"", axes[a], "\"");
      field = &f;
    }
    Malformed(field != nullptr, "cloud has no field \"", axes[a], "\"");
    Malformed(field->datatype() == sensor_msgs::msg::PointField_Constants::FLOAT32,
              "cloud field \"", axes[a], "\" has datatype ", int{field->datatype()},
              "; FLOAT32 (7) is read");
    Malformed(field->count() <= 1, "cloud field \"", axes[a], "\" has count ", field->count(),
              "; 1 is read");
    Malformed(std::uint64_t{field->offset()} + 4 <= cloud.point_step(), "cloud field \"", axes[a],
              "\" at offset ", field->offset(), " does not fit in point_step ", cloud.point_step());
    out.offset[a] = static_cast<int>(field->offset());
    for (int b = 0; b < a; ++b) {
      Malformed(std::abs(out.offset[a] - out.offset[b]) >= 4, "cloud fields \"", axes[b], "\" (offset ",
                out.offset[b], ") and \"", axes[a], "\" (offset ", out.offset[a], ") overlap");
    }
  }
  // Count the finite points (the scan is the check; the points stay in the bytes).
  std::uint64_t finite = 0;
  const std::uint8_t* data = cloud.data().data();
  for (std::uint32_t v = 0; v < cloud.height(); ++v) {
    const std::uint8_t* point = data + std::uint64_t{v} * cloud.row_step();
    for (std::uint32_t u = 0; u < cloud.width(); ++u, point += cloud.point_step()) {
      float p[3];
      for (int a = 0; a < 3; ++a) std::memcpy(&p[a], point + out.offset[a], sizeof(float));
      // 0·c is 0 for a finite c and NaN for ±inf and NaN: exact, and branch-free.
      finite += (p[0] * 0.0f + p[1] * 0.0f + p[2] * 0.0f) == 0.0f;
    }
  }
  Malformed(finite > 0, "cloud has no finite point (all ", points, " are NaN or infinite)");
  CheckString(cloud.header().frame_id(), "cloud header.frame_id", limits);
  out.frame_id = cloud.header().frame_id();
  out.width = static_cast<int>(cloud.width());
  out.height = static_cast<int>(cloud.height());
  out.point_step = static_cast<int>(cloud.point_step());
  out.row_step = static_cast<int>(cloud.row_step());
  out.finite_points = static_cast<int>(finite);
  out.data = std::move(cloud_in->data());
  return out;
}

void TranslateOptions(const idl::PlanOptions& o, const RequestLimits& limits,
                      const RequestDefaults& defaults, PlanJob* job) {
  planning::PlannerOptions& p = job->options;
  Malformed(std::isfinite(o.time_budget_s()), "options.time_budget_s is ", Fmt(o.time_budget_s()),
            ", not a finite number");
  Malformed(std::isfinite(o.duration_s()), "options.duration_s is ", Fmt(o.duration_s()),
            ", not a finite number");
  p.time_budget_s = o.time_budget_s() == 0.0 ? defaults.time_budget_s : o.time_budget_s();
  BadOption(p.time_budget_s > 0.0 && p.time_budget_s <= limits.max_time_budget_s,
            "options.time_budget_s is ", Fmt(p.time_budget_s), " s; it must be in (0, ",
            Fmt(limits.max_time_budget_s), "] (0 = ", Fmt(defaults.time_budget_s), ")");
  p.max_iterations = o.max_iterations() == 0 ? defaults.max_iterations : o.max_iterations();
  BadOption(p.max_iterations >= 1 && p.max_iterations <= limits.max_iterations,
            "options.max_iterations is ", p.max_iterations, "; it must be in [1, ",
            limits.max_iterations, "] (0 = ", defaults.max_iterations, ")");
  CheckString(o.optimizer(), "options.optimizer", limits);
  if (o.optimizer() == "rprop") {
    p.optimizer = planning::OptimizerType::kRprop;
  } else if (o.optimizer().empty() || o.optimizer() == "lbfgs") {
    p.optimizer = planning::OptimizerType::kLbfgs;
  } else {
    BadOption(false, "options.optimizer \"", o.optimizer(), "\" is neither rprop nor lbfgs");
  }
  CheckString(o.gradient(), "options.gradient", limits);
  if (o.gradient().empty() || o.gradient() == "exact") {
    p.gradient = planning::GradientMode::kExact;
  } else if (o.gradient() == "first_order") {
    p.gradient = planning::GradientMode::kFirstOrder;
  } else {
    BadOption(false, "options.gradient \"", o.gradient(), "\" is neither exact nor first_order");
  }
  if (o.num_attractors() != 0) p.attractor.num_attractors = o.num_attractors();
  BadOption(p.attractor.num_attractors >= 1 && p.attractor.num_attractors <= limits.max_attractors,
            "options.num_attractors is ", p.attractor.num_attractors, "; it must be in [1, ",
            limits.max_attractors, "] (0 = 12)");
  if (o.duration_s() != 0.0) p.attractor.duration_s = o.duration_s();
  BadOption(p.attractor.duration_s > 0.0 && p.attractor.duration_s <= limits.max_duration_s,
            "options.duration_s is ", Fmt(p.attractor.duration_s), " s; it must be in (0, ",
            Fmt(limits.max_duration_s), "] (0 = 3)");
  std::string why;
  BadOption(p.attractor.IsValid(&why), "options: ", why);
  job->progress = o.progress();
  CheckString(o.goal(), "options.goal", limits);
  BadOption(o.goal().empty() || o.goal() == "taskmap" || o.goal() == "fixed", "options.goal \"", o.goal(),
            "\" is neither taskmap nor fixed");
  job->use_task_map = o.goal() != "fixed";
  job->all_clusters = o.all_clusters();
  Malformed(std::isfinite(o.tolerance()) && std::isfinite(o.absolute_tolerance()),
            "options.tolerance or options.absolute_tolerance is not a finite number");
  BadOption(o.tolerance() >= 0.0 && o.tolerance() <= 1.0, "options.tolerance is ", Fmt(o.tolerance()),
            "; it must be in [0, 1] (0 = ", Fmt(p.tolerance), ")");
  if (o.tolerance() != 0.0) p.tolerance = o.tolerance();
  BadOption(o.absolute_tolerance() >= 0.0, "options.absolute_tolerance is ", Fmt(o.absolute_tolerance()),
            "; it must be ≥ 0 (0 = ", Fmt(p.absolute_tolerance), ")");
  if (o.absolute_tolerance() != 0.0) p.absolute_tolerance = o.absolute_tolerance();
  BadOption(o.coarse_factor() >= 0 && o.coarse_factor() <= 100, "options.coarse_factor is ", o.coarse_factor(),
            "; it must be in [0, 100] (0 = ", p.coarse_factor, ", 1 = no coarse stage)");
  if (o.coarse_factor() != 0) p.coarse_factor = o.coarse_factor();
  std::set<std::string> weighted;
  for (const idl::NamedValue& w : o.weights()) {
    CheckString(w.name(), "options.weights name", limits);
    Malformed(std::isfinite(w.value()), "options.weights ", w.name(), " is not a finite number");
    double* weight = w.name() == "target"           ? &p.weights.target
                     : w.name() == "collision"      ? &p.weights.collision
                     : w.name() == "joint_limits"   ? &p.weights.joint_limits
                     : w.name() == "length"         ? &p.weights.length
                     : w.name() == "final_velocity" ? &p.weights.final_velocity
                     : w.name() == "detour"         ? &p.weights.detour
                                                    : nullptr;
    BadOption(weight != nullptr, "options.weights: unknown cost term \"", w.name(),
              "\" (known: target, collision, joint_limits, length, final_velocity, detour)");
    BadOption(weighted.insert(w.name()).second, "options.weights: ", w.name(), " given twice");
    // (Beyond 1e6 the costs reach 1e300 and overflow the optimizer's arithmetic.)
    BadOption(w.value() >= 0.0 && w.value() <= 1e6, "options.weights ", w.name(), " is ", Fmt(w.value()),
              "; it must be in [0, 1e6]");
    *weight = w.value();
  }
  BadOption(!(weighted.count("target") > 0 && job->use_task_map && job->target_components.empty()),
            "options.weights: target weighs an explicit target (target.components, or goal \"fixed\"); with the "
            "task map as the goal the map's own terms pull the hand to a grasp, and this weight would do nothing");
}

void Translate(idl::PlanRequest* request, const RequestLimits& limits,
               const RequestDefaults& defaults, PlanJob* job) {
  const idl::PlanRequest& r = *request;
  Malformed(!r.request_id().empty(), "request_id is empty");
  CheckString(r.request_id(), "request_id", limits);
  CheckString(r.client_id(), "client_id", limits);
  CheckString(r.service_id(), "service_id", limits);
  CheckString(r.robot(), "robot", limits);
  CheckString(r.robot_digest(), "robot_digest", limits);
  job->request_id = r.request_id();
  job->client_id = r.client_id();
  job->robot = r.robot();
  job->robot_digest = r.robot_digest();

  // Scene
  const idl::SceneSpec& scene = r.scene();
  CheckString(scene.scenario(), "scene.scenario", limits);
  CheckString(scene.placement(), "scene.placement", limits);
  job->scenario = scene.scenario().empty() ? defaults.scenario : scene.scenario();
  job->placement = scene.placement().empty() ? defaults.placement : scene.placement();
  Malformed(static_cast<int>(scene.objects().size()) <= limits.max_objects, "scene has ",
            scene.objects().size(), " objects, more than ", limits.max_objects);
  for (size_t i = 0; i < scene.objects().size(); ++i) {
    const idl::ObjectPose& o = scene.objects()[i];
    CheckString(o.name(), "scene.objects[].name", limits);
    Malformed(!o.name().empty(), "scene.objects[", i, "] has no name");
    for (const ObjectPlacement& earlier : job->objects) {
      Malformed(earlier.name != o.name(), "scene.objects names \"", o.name(), "\" twice");
    }
    job->objects.push_back(
        {o.name(), ToPose(o.X_WO(), "scene object \"" + o.name() + "\"", limits)});
  }
  if (!scene.cloud().empty()) job->cloud = ToCloud(&request->scene().cloud().front(), limits);

  // Target
  const idl::TargetSpec& target = r.target();
  const size_t n_components = target.components().size();
  Malformed(static_cast<int>(n_components) <= limits.max_components, "target has ", n_components,
            " components, more than ", limits.max_components);
  Malformed(target.values().size() == n_components, "target has ", target.values().size(),
            " values for ", n_components, " components");
  Malformed(target.weights().empty() || target.weights().size() == n_components, "target has ",
            target.weights().size(), " weights for ", n_components, " components (or none)");
  CheckFinite(target.values(), "target.values");
  for (size_t i = 0; i < target.values().size(); ++i) {
    Malformed(std::abs(target.values()[i]) <= limits.max_coordinate_m, "target.values[", i, "] is ",
              Fmt(target.values()[i]), "; beyond ±", Fmt(limits.max_coordinate_m), " (m or rad)");
  }
  CheckFinite(target.weights(), "target.weights");
  bool any_weight = target.weights().empty();
  for (size_t i = 0; i < target.weights().size(); ++i) {
    // (Beyond 1e6 the costs overflow the optimizer's arithmetic, as options.weights'.)
    Malformed(target.weights()[i] >= 0.0 && target.weights()[i] <= 1e6, "target.weights[", i, "] is ",
              Fmt(target.weights()[i]), "; weights must be in [0, 1e6]");
    any_weight = any_weight || target.weights()[i] > 0.0;
  }
  // All zero: no target at all, and every motion would "reach" it.
  Malformed(any_weight || n_components == 0, "target.weights are all 0: at least one component must weigh");
  for (const std::string& c : target.components()) {
    CheckString(c, "target.components[]", limits);
  }
  job->target_components = target.components();
  job->target_values = ToVector(target.values());
  job->target_weights = ToVector(target.weights());
  if (!target.hint_W().empty()) {
    Malformed(target.hint_W().size() == 3, "target.hint_W has ", target.hint_W().size(),
              " values; a point has 3");
    for (int i = 0; i < 3; ++i) CheckCoordinate(target.hint_W()[i], "target.hint_W", i, limits);
    Malformed(n_components == 0, "target gives both components and a hint point; give one");
    job->target_hint_W =
        Eigen::Vector3d(target.hint_W()[0], target.hint_W()[1], target.hint_W()[2]);
  }

  // Start state
  const idl::StartState& start = r.start();
  Malformed(start.q().size() <= static_cast<size_t>(limits.max_components), "start.q has ",
            start.q().size(), " values, more than ", limits.max_components);
  Malformed(start.dof_names().empty() || start.dof_names().size() == start.q().size(), "start has ",
            start.q().size(), " values for ", start.dof_names().size(), " DoF names");
  CheckFinite(start.q(), "start.q");
  for (size_t i = 0; i < start.q().size(); ++i) {
    Malformed(std::abs(start.q()[i]) <= limits.max_coordinate_m, "start.q[", i, "] is ", Fmt(start.q()[i]),
              "; beyond ±", Fmt(limits.max_coordinate_m), " (m or rad)");
  }
  for (const std::string& name : start.dof_names()) CheckString(name, "start.dof_names[]", limits);
  job->start_dof_names = start.dof_names();
  job->start_q = ToVector(start.q());

  TranslateOptions(r.options(), limits, defaults, job);
}

}  // namespace

Translation TranslateRequest(idl::PlanRequest* request, const RequestLimits& limits,
                             const RequestDefaults& defaults, Clock::time_point received) {
  Translation t;
  t.job.received = received;
  try {
    Translate(request, limits, defaults, &t.job);
  } catch (const Reject& reject) {
    t.status = reject.status;
    t.message = reject.message;
  } catch (const std::exception& e) {
    t.status = JobStatus::kInternalError;
    t.message = std::string("internal error while reading the request: ") + e.what();
  }
  return t;
}

idl::StatusCode ToWire(JobStatus status) {
  switch (status) {
    case JobStatus::kSuccess:
      return idl::STATUS_SUCCESS;
    case JobStatus::kTimeout:
      return idl::STATUS_TIMEOUT;
    case JobStatus::kNotConverged:
      return idl::STATUS_NOT_CONVERGED;
    case JobStatus::kTargetNotReached:
      return idl::STATUS_TARGET_NOT_REACHED;
    case JobStatus::kInCollision:
      return idl::STATUS_IN_COLLISION;
    case JobStatus::kStartInCollision:
      return idl::STATUS_START_IN_COLLISION;
    case JobStatus::kTargetOutOfReach:
      return idl::STATUS_TARGET_OUT_OF_REACH;
    case JobStatus::kInvalidOptions:
      return idl::STATUS_INVALID_OPTIONS;
    case JobStatus::kInvalidInput:
      return idl::STATUS_INVALID_INPUT;
    case JobStatus::kCancelled:
      return idl::STATUS_CANCELLED;
    case JobStatus::kMalformedRequest:
      return idl::STATUS_MALFORMED_REQUEST;
    case JobStatus::kInvalidRequest:
      return idl::STATUS_INVALID_REQUEST;
    case JobStatus::kBusy:
      return idl::STATUS_BUSY;
    case JobStatus::kInternalError:
      return idl::STATUS_INTERNAL_ERROR;
    case JobStatus::kShuttingDown:
      return idl::STATUS_SHUTTING_DOWN;
  }
  return idl::STATUS_INTERNAL_ERROR;
}

void TranslateReply(const JobOutcome& o, const std::string& request_id,
                    const std::string& service_id, idl::PlanReply* reply) {
  reply->request_id(request_id);
  reply->service_id(service_id);
  reply->code(ToWire(o.status));
  reply->status(ToString(o.status));
  reply->message(o.message);
  reply->scenario(o.scenario);
  reply->placement(o.placement);
  reply->robot(o.robot);
  reply->cache_hit(o.cache_hit);
  std::vector<idl::NamedValue> timings;
  for (const StageTime& t : o.timings_ms) {
    idl::NamedValue v;
    v.name(t.stage);
    v.value(t.ms);
    timings.push_back(std::move(v));
  }
  reply->timings_ms(std::move(timings));
  if (o.perception) {
    const JobOutcome::Perception& p = *o.perception;
    idl::PerceptionReport w;
    w.status(p.status);
    w.message(p.message);
    w.table_height_m(p.table_height_m);
    w.num_objects(p.num_objects);
    w.target_found(p.target_found);
    w.target_primitive(p.target_primitive);
    w.target_center_W({p.target_center_W.x(), p.target_center_W.y(), p.target_center_W.z()});
    w.target_dims_m({p.target_dims_m.x(), p.target_dims_m.y(), p.target_dims_m.z()});
    w.target_signature(p.target_signature);
    w.target_alternative_signature(p.target_alternative_signature);
    w.target_offset_m(p.target_offset_m);
    w.obstacle_voxels(p.obstacle_voxels);
    w.unmodelled_voxels(p.unmodelled_voxels);
    w.time_ms(p.time_ms);
    reply->perception(std::move(w));
  }
  if (o.grasp) {
    const planning::GraspPlanResult& g = *o.grasp;
    idl::GraspReport w;
    w.used_task_map(true);
    w.taskmap_signature(o.taskmap_signature);
    w.taskmap_cache_hit(o.taskmap_hit);
    w.taskmap_build_ms(o.taskmap_build_ms);
    w.cluster(g.cluster);
    w.comfort_cluster(g.comfort_cluster);
    w.grasp_sample(g.grasp_sample);
    w.grasp_quality(g.grasp_quality);
    w.force_closure(g.force_closure);
    w.smoothed_quality(g.smoothed_quality);
    w.map_distance_m(g.map_distance);
    w.palm_offset_m(g.palm_offset_m);
    w.palm_rotation_rad(g.palm_rotation_rad);
    w.final_grasp_checked(g.final_grasp.checked);
    w.final_force_closure(g.final_grasp.force_closure);
    w.final_quality(g.final_grasp.quality);
    w.final_contacts(g.final_grasp.contacts);
    w.final_grasp_message(g.final_grasp.message);
    w.all_clusters(g.all_clusters_planned);
    w.beat_comfort_choice(g.beat_comfort_choice);
    w.comfort_ms(g.comfort_ms);
    w.roll_check_ms(g.roll_check_ms);
    w.optimize_ms(g.optimize_ms);
    w.grasp_check_ms(g.grasp_check_ms);
    w.goal_checks(g.goal_checks);
    w.motions_planned(g.motions_planned);
    w.roll_repairs(g.roll_repairs);
    w.roll_repaired(g.roll_repaired);
    w.roll_repair_rad(g.roll_repair_rad);
    w.roll_repair_miss_m(g.roll_repair_miss_m);
    w.roll_repair_miss_rad(g.roll_repair_miss_rad);
    w.total_ms(g.total_ms);
    std::vector<idl::ClusterReport> clusters;
    for (const planning::ClusterOutcome& c : g.clusters) {
      idl::ClusterReport cr;
      cr.index(c.cluster);
      cr.reachable(c.comfort.reachable);
      cr.why(c.comfort.why);
      cr.comfort(c.comfort.comfort);
      cr.representative(c.representative);
      cr.goal_clearance_m(std::isfinite(c.comfort.min_clearance_m) ? c.comfort.min_clearance_m : 0.0);
      cr.planned(c.planned);
      cr.status(c.planned ? planning::ToString(c.status) : "");
      cr.cost(c.cost);
      cr.iterations(c.iterations);
      cr.map_distance_m(c.map_distance);
      clusters.push_back(std::move(cr));
    }
    w.clusters(std::move(clusters));
    reply->grasp(std::move(w));
  }
  if (!o.planned) return;

  const planning::PlanResult& r = o.result;
  reply->iterations(r.iterations);
  reply->plan_time_ms(r.plan_time_ms);
  reply->cost(r.cost);
  reply->term_names(r.term_names);
  reply->term_values(r.term_values);
  std::vector<idl::IterationRecord> history;
  history.reserve(r.history.size());
  for (const planning::IterationRecord& h : r.history) {
    idl::IterationRecord w;
    w.iteration(h.iteration);
    w.total(h.total);
    w.terms(h.terms);
    w.time_ms(h.time_ms);
    w.coarse(h.coarse);
    w.min_clearance_m(h.min_clearance_m);
    w.target_error(h.target_error);
    w.limit_excess(h.limit_excess);
    w.feasible(h.feasible);
    history.push_back(std::move(w));
  }
  reply->history(std::move(history));
  reply->task_layout(r.task_layout);
  reply->num_attractors(static_cast<int32_t>(r.attractors.cols()));
  reply->dt_s(r.dt_s);
  reply->duration_s(o.duration_s);
  reply->attractors(
      std::vector<double>(r.attractors.data(), r.attractors.data() + r.attractors.size()));
  reply->dof_names(o.dof_names);
  reply->num_samples(static_cast<int32_t>(r.q_trajectory.cols()));
  reply->q_trajectory(
      std::vector<double>(r.q_trajectory.data(), r.q_trajectory.data() + r.q_trajectory.size()));
  reply->min_clearance_m(r.min_clearance_m);
  reply->min_clearance_pair(r.min_clearance_pair);
  reply->target_error(r.target_error);
  reply->target_components(o.target_components);
  reply->target_residual(std::vector<double>(r.target_residual.data(),
                                             r.target_residual.data() + r.target_residual.size()));
  reply->forward_passes(r.forward_passes);
  reply->backward_passes(r.backward_passes);
  reply->coarse_forward_passes(r.coarse_forward_passes);
  reply->coarse_backward_passes(r.coarse_backward_passes);
  reply->cost_helper_passes(r.cost_helper_passes);
}

}  // namespace fg::service
