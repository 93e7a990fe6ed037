#include "translation.h"

namespace fg::client {
namespace {

std::vector<double> ToStd(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

Eigen::VectorXd ToEigen(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// rows × cols from a column-major sequence; false if the sizes do not agree.
bool ToMatrix(const std::vector<double>& v, long rows, long cols, Eigen::MatrixXd* m) {
  if (rows < 0 || cols < 0 || static_cast<unsigned long>(rows * cols) != v.size()) return false;
  *m = Eigen::Map<const Eigen::MatrixXd>(v.data(), rows, cols);
  return true;
}

}  // namespace

ReplyStatus FromWire(idl::StatusCode code, bool* known) {
  *known = true;
  switch (code) {
    case idl::STATUS_SUCCESS:
      return ReplyStatus::kSuccess;
    case idl::STATUS_TIMEOUT:
      return ReplyStatus::kTimeout;
    case idl::STATUS_NOT_CONVERGED:
      return ReplyStatus::kNotConverged;
    case idl::STATUS_TARGET_NOT_REACHED:
      return ReplyStatus::kTargetNotReached;
    case idl::STATUS_IN_COLLISION:
      return ReplyStatus::kInCollision;
    case idl::STATUS_START_IN_COLLISION:
      return ReplyStatus::kStartInCollision;
    case idl::STATUS_TARGET_OUT_OF_REACH:
      return ReplyStatus::kTargetOutOfReach;
    case idl::STATUS_INVALID_OPTIONS:
      return ReplyStatus::kInvalidOptions;
    case idl::STATUS_INVALID_INPUT:
      return ReplyStatus::kInvalidInput;
    case idl::STATUS_CANCELLED:
      return ReplyStatus::kCancelled;
    case idl::STATUS_MALFORMED_REQUEST:
      return ReplyStatus::kMalformedRequest;
    case idl::STATUS_INVALID_REQUEST:
      return ReplyStatus::kInvalidRequest;
    case idl::STATUS_BUSY:
      return ReplyStatus::kBusy;
    case idl::STATUS_INTERNAL_ERROR:
      return ReplyStatus::kInternalError;
    case idl::STATUS_SHUTTING_DOWN:
      return ReplyStatus::kShuttingDown;
  }
  *known = false;
  return ReplyStatus::kProtocolError;
}

void TranslateRequest(const ClientPlanRequest& r, const std::string& request_id,
                      const std::string& client_id, const std::string& service_id, bool progress,
                      idl::PlanRequest* wire) {
  wire->request_id(request_id);
  wire->client_id(client_id);
  wire->service_id(service_id);
  wire->robot(r.robot);
  wire->robot_digest(r.robot_digest);

  idl::SceneSpec& scene = wire->scene();
  scene.scenario(r.scenario);
  scene.placement(r.placement);
  for (const ObjectPose& o : r.objects) {
    idl::ObjectPose w;
    w.name(o.name);
    const Eigen::Quaterniond q(o.X_WO.linear());
    w.X_WO().position(
        {o.X_WO.translation().x(), o.X_WO.translation().y(), o.X_WO.translation().z()});
    w.X_WO().orientation({q.x(), q.y(), q.z(), q.w()});
    scene.objects().push_back(std::move(w));
  }
  if (r.cloud) {
    const PointCloud& c = *r.cloud;
    sensor_msgs::msg::PointCloud2 w;
    w.header().frame_id(c.frame_id);
    w.header().stamp().sec(c.stamp_sec);
    w.header().stamp().nanosec(c.stamp_nanosec);
    w.height(c.height);
    w.width(c.width);
    for (const PointCloud::Field& f : c.fields) {
      sensor_msgs::msg::PointField field;
      field.name(f.name);
      field.offset(f.offset);
      field.datatype(f.datatype);
      field.count(f.count);
      w.fields().push_back(std::move(field));
    }
    w.is_bigendian(c.is_bigendian);
    w.point_step(c.point_step);
    w.row_step(c.row_step);
    w.data(c.data);
    w.is_dense(c.is_dense);
    scene.cloud().push_back(std::move(w));
  }

  idl::TargetSpec& target = wire->target();
  target.components(r.target_components);
  target.values(ToStd(r.target_values));
  target.weights(ToStd(r.target_weights));
  if (r.target_hint_W)
    target.hint_W({r.target_hint_W->x(), r.target_hint_W->y(), r.target_hint_W->z()});

  wire->start().dof_names(r.start_dof_names);
  wire->start().q(ToStd(r.q_start));

  idl::PlanOptions& o = wire->options();
  o.time_budget_s(r.options.time_budget_s);
  o.max_iterations(r.options.max_iterations);
  o.optimizer(r.options.optimizer);
  o.gradient(r.options.gradient);
  o.goal(r.options.goal);
  o.all_clusters(r.options.all_clusters);
  o.tolerance(r.options.tolerance);
  o.absolute_tolerance(r.options.absolute_tolerance);
  o.coarse_factor(r.options.coarse_factor);
  o.weights().clear();
  for (const auto& [name, value] : r.options.weights) {
    idl::NamedValue w;
    w.name(name);
    w.value(value);
    o.weights().push_back(w);
  }
  o.num_attractors(r.options.num_attractors);
  o.duration_s(r.options.duration_s);
  o.progress(progress);
}

ClientPlanReply TranslateReply(const idl::PlanReply& w) {
  ClientPlanReply r;
  bool known = false;
  r.status = FromWire(w.code(), &known);
  r.status_name = known ? ToString(r.status) : w.status();
  r.message = w.message();
  if (!known)
    r.message =
        "unknown status code " + std::to_string(w.code()) + " (" + w.status() + "): " + r.message;
  r.request_id = w.request_id();
  r.service_id = w.service_id();
  r.scenario = w.scenario();
  r.placement = w.placement();
  r.robot = w.robot();
  r.iterations = w.iterations();
  r.plan_time_ms = w.plan_time_ms();
  r.cost = w.cost();
  r.term_names = w.term_names();
  r.term_values = w.term_values();
  for (const idl::IterationRecord& h : w.history()) {
    IterationRecord rec;
    rec.iteration = h.iteration();
    rec.total = h.total();
    rec.terms = h.terms();
    rec.time_ms = h.time_ms();
    rec.coarse = h.coarse();
    rec.min_clearance_m = h.min_clearance_m();
    rec.target_error = h.target_error();
    rec.limit_excess = h.limit_excess();
    rec.feasible = h.feasible();
    r.history.push_back(std::move(rec));
  }
  r.task_layout = w.task_layout();
  r.dt_s = w.dt_s();
  r.duration_s = w.duration_s();
  r.dof_names = w.dof_names();
  r.min_clearance_m = w.min_clearance_m();
  r.min_clearance_pair = w.min_clearance_pair();
  r.target_error = w.target_error();
  r.target_components = w.target_components();
  r.target_residual = ToEigen(w.target_residual());
  for (const idl::NamedValue& t : w.timings_ms()) r.timings_ms.push_back({t.name(), t.value()});
  r.forward_passes = w.forward_passes();
  r.backward_passes = w.backward_passes();
  r.coarse_forward_passes = w.coarse_forward_passes();
  r.coarse_backward_passes = w.coarse_backward_passes();
  r.cost_helper_passes = w.cost_helper_passes();
  r.cache_hit = w.cache_hit();
  const idl::PerceptionReport& pr = w.perception();
  r.perception.present = !pr.status().empty();
  r.perception.status = pr.status();
  r.perception.message = pr.message();
  r.perception.table_height_m = pr.table_height_m();
  r.perception.num_objects = pr.num_objects();
  r.perception.target_found = pr.target_found();
  r.perception.target_primitive = pr.target_primitive();
  r.perception.target_center_W = Eigen::Vector3d(pr.target_center_W()[0], pr.target_center_W()[1], pr.target_center_W()[2]);
  r.perception.target_dims_m = Eigen::Vector3d(pr.target_dims_m()[0], pr.target_dims_m()[1], pr.target_dims_m()[2]);
  r.perception.target_signature = pr.target_signature();
  r.perception.target_alternative_signature = pr.target_alternative_signature();
  r.perception.target_offset_m = pr.target_offset_m();
  r.perception.obstacle_voxels = pr.obstacle_voxels();
  r.perception.unmodelled_voxels = pr.unmodelled_voxels();
  r.perception.time_ms = pr.time_ms();
  const idl::GraspReport& g = w.grasp();
  r.grasp.used_task_map = g.used_task_map();
  r.grasp.taskmap_signature = g.taskmap_signature();
  r.grasp.taskmap_cache_hit = g.taskmap_cache_hit();
  r.grasp.taskmap_build_ms = g.taskmap_build_ms();
  r.grasp.cluster = g.cluster();
  r.grasp.comfort_cluster = g.comfort_cluster();
  r.grasp.grasp_sample = g.grasp_sample();
  r.grasp.grasp_quality = g.grasp_quality();
  r.grasp.force_closure = g.force_closure();
  r.grasp.smoothed_quality = g.smoothed_quality();
  r.grasp.map_distance_m = g.map_distance_m();
  r.grasp.palm_offset_m = g.palm_offset_m();
  r.grasp.palm_rotation_rad = g.palm_rotation_rad();
  r.grasp.final_grasp_checked = g.final_grasp_checked();
  r.grasp.final_force_closure = g.final_force_closure();
  r.grasp.final_quality = g.final_quality();
  r.grasp.final_contacts = g.final_contacts();
  r.grasp.final_grasp_message = g.final_grasp_message();
  r.grasp.all_clusters = g.all_clusters();
  r.grasp.beat_comfort_choice = g.beat_comfort_choice();
  r.grasp.comfort_ms = g.comfort_ms();
  r.grasp.roll_check_ms = g.roll_check_ms();
  r.grasp.optimize_ms = g.optimize_ms();
  r.grasp.grasp_check_ms = g.grasp_check_ms();
  r.grasp.goal_checks = g.goal_checks();
  r.grasp.motions_planned = g.motions_planned();
  r.grasp.roll_repairs = g.roll_repairs();
  r.grasp.roll_repaired = g.roll_repaired();
  r.grasp.roll_repair_rad = g.roll_repair_rad();
  r.grasp.roll_repair_miss_m = g.roll_repair_miss_m();
  r.grasp.roll_repair_miss_rad = g.roll_repair_miss_rad();
  r.grasp.total_ms = g.total_ms();
  for (const idl::ClusterReport& c : g.clusters()) {
    client::ClusterReport cr;
    cr.index = c.index();
    cr.reachable = c.reachable();
    cr.why = c.why();
    cr.comfort = c.comfort();
    cr.representative = c.representative();
    cr.goal_clearance_m = c.goal_clearance_m();
    cr.planned = c.planned();
    cr.status = c.status();
    cr.cost = c.cost();
    cr.iterations = c.iterations();
    cr.map_distance_m = c.map_distance_m();
    r.grasp.clusters.push_back(cr);
  }
  const long d = static_cast<long>(w.task_layout().size());
  const long n = static_cast<long>(w.dof_names().size());
  if (!ToMatrix(w.attractors(), w.attractors().empty() ? 0 : d,
                w.attractors().empty() ? 0 : w.num_attractors(), &r.attractors) ||
      !ToMatrix(w.q_trajectory(), w.q_trajectory().empty() ? 0 : n,
                w.q_trajectory().empty() ? 0 : w.num_samples(), &r.q_trajectory)) {
    r.status = ReplyStatus::kProtocolError;
    r.status_name = ToString(r.status);
    r.message = "reply matrices do not fit their shapes (" + std::to_string(w.attractors().size()) +
                " attractor values for " + std::to_string(d) + " × " +
                std::to_string(w.num_attractors()) + ", " +
                std::to_string(w.q_trajectory().size()) + " trajectory values for " +
                std::to_string(n) + " × " + std::to_string(w.num_samples()) + ")";
  }
  return r;
}

ServiceInfo TranslateStatus(const idl::ServiceStatus& w) {
  ServiceInfo s;
  s.instance_id = w.instance_id();
  s.hostname = w.hostname();
  s.pid = w.pid();
  s.workers = w.workers();
  s.busy_workers = w.busy_workers();
  s.load = w.load();
  s.queue_length = w.queue_length();
  s.queue_capacity = w.queue_capacity();
  s.scenarios = w.scenarios();
  s.cached_maps = w.cached_maps();
  return s;
}

}  // namespace fg::client
