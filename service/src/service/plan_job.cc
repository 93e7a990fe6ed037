#include "plan_job.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <set>

#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "fg/models/robot_description.h"
#include "fg/perception/perceive.h"
#include "fg/perception/signature.h"

#include <octomap/OcTree.h>

#include "scene_cache.h"
#include "task_map_cache.h"

namespace fg::service {
namespace {

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }
double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

std::string Fmt(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", v);
  return buffer;
}

// "a, b, c" of the first `limit` names, then ", ... (N in all)".
std::string List(const std::vector<std::string>& names, size_t limit = 12) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < limit; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > limit) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}

// A hint point further than this from every body of the object names no object.
constexpr double kHintRadius_m = 0.5;
// A described robot's own links, grown by this, are cut out of its camera's cloud [m].
constexpr double kSelfFilterMargin_m = 0.03;
// A start coordinate this far beyond its joint's limits [rad or m] is refused.
constexpr double kStartLimitSlack = 0.05;

Eigen::VectorXd StartConfiguration(const PlanJob& job, const models::Scenario& s) {
  const models::KinematicModel& m = s.model;
  Eigen::VectorXd q = s.q_start;
  if (!job.start_dof_names.empty()) {
    FG_DEMAND(job.start_q.size() == static_cast<Eigen::Index>(job.start_dof_names.size()));
    std::set<std::string> seen;
    for (size_t i = 0; i < job.start_dof_names.size(); ++i) {
      const std::string& name = job.start_dof_names[i];
      const int dof = m.FindDof(name);
      if (dof < 0) {
        std::vector<std::string> names;
        for (const models::Dof& d : m.dofs()) names.push_back(d.name);
        FG_THROW_UNLESS(false, "start state: unknown DoF \"", name, "\" (the robot has ",
                        m.num_dofs(), ": ", List(names), ")");
      }
      FG_THROW_UNLESS(seen.insert(name).second, "start state: DoF \"", name, "\" given twice");
      q[dof] = job.start_q[static_cast<Eigen::Index>(i)];
    }
  } else if (job.start_q.size() > 0) {
    FG_THROW_UNLESS(job.start_q.size() == m.num_dofs(), "start state has ", job.start_q.size(),
                    " values without DoF names; the robot of ", s.name, " has ", m.num_dofs(),
                    " DoF");
    q = job.start_q;
  }
  // A start posture beyond a joint's limits is no state the robot can be in (a robot at a
  // limit may read a little past it: kStartLimitSlack).
  for (int i = 0; i < m.num_dofs(); ++i) {
    const models::Dof& d = m.dof(i);
    if (!d.limited) continue;
    const double beyond = std::max(d.lower - q[i], q[i] - d.upper);
    FG_THROW_UNLESS(beyond <= kStartLimitSlack, "start state: ", d.name, " = ", Fmt(q[i]),
                    " is outside its limits [", Fmt(d.lower), ", ", Fmt(d.upper), "] by ", Fmt(beyond));
  }
  return q;
}

planning::PlanningProblem MakeProblem(const PlanJob& job,
                                      const std::shared_ptr<const models::Scenario>& scenario,
                                      bool map_goal, std::vector<std::string>* target_components) {
  const models::Scenario& s = *scenario;
  const Eigen::VectorXd q_start = StartConfiguration(job, s);
  if (!job.target_components.empty()) {
    const std::vector<std::string> layout = s.task.ComponentNames();
    std::map<std::string, int> row_of;
    for (size_t i = 0; i < layout.size(); ++i) row_of[layout[i]] = static_cast<int>(i);
    planning::PlanningProblem p;
    p.scenario = scenario;
    p.q_start = q_start;
    std::set<std::string> seen;
    for (const std::string& name : job.target_components) {
      const auto it = row_of.find(name);
      FG_THROW_UNLESS(it != row_of.end(), "target: unknown task component \"", name,
                      "\" (the task of ", s.name, " has ", layout.size(), ": ", List(layout, 30),
                      ")");
      FG_THROW_UNLESS(seen.insert(name).second, "target: component \"", name, "\" given twice");
      p.target_rows.push_back(it->second);
    }
    p.target = job.target_values;
    p.target_row_weights = job.target_weights;
    // The feet stay where they stand (as with a grasp target), but for rows the target names.
    p.optimized_rows = planning::StandingRows(s);
    for (const int row : p.target_rows) {
      if (std::find(p.optimized_rows.begin(), p.optimized_rows.end(), row) == p.optimized_rows.end()) {
        p.optimized_rows.push_back(row);
      }
    }
    std::sort(p.optimized_rows.begin(), p.optimized_rows.end());
    *target_components = job.target_components;
    return p;
  }
  if (job.target_hint_W) {
    models::KinematicState state(s.model);
    state.Update(q_start);
    double nearest = std::numeric_limits<double>::infinity();
    for (const int b : s.object_bodies) {
      nearest = std::min(nearest, (state.X_WB(b).translation() - *job.target_hint_W).norm());
    }
    FG_THROW_UNLESS(nearest <= kHintRadius_m, "target hint (", Fmt(job.target_hint_W->x()), ", ",
                    Fmt(job.target_hint_W->y()), ", ", Fmt(job.target_hint_W->z()), ") m is ",
                    Fmt(nearest), " m from the nearest part of ", s.model.body(s.object).name,
                    ", beyond the ", kHintRadius_m, " m that name an object");
  }
  // A grasp of the scenario's object from its task map, or its reference grasp.
  planning::PlanningProblem p =
      map_goal ? planning::MakeTaskMapProblem(scenario) : planning::MakeHandleTargetProblem(scenario);
  p.q_start = q_start;
  const std::vector<std::string> layout = s.task.ComponentNames();
  for (const int row : p.target_rows) target_components->push_back(layout[row]);
  return p;
}

// The request's cloud through perception: seen from the scenario's body named by its frame
// (e.g. the head camera's optical frame) at the start posture; the target is the object
// nearest `hint_W`, within max_hint_m. Points inside `self_W` (world boxes: the robot's own
// links, which the camera sees too) are left out, as invalid points.
perception::PerceptionResult PerceiveIn(const SceneCloud& c, const models::Scenario& s, const Eigen::VectorXd& q_start,
                                        const Eigen::Vector3d& hint_W, double max_hint_m,
                                        const std::vector<Eigen::AlignedBox3d>& self_W,
                                        const perception::CancelCallback& stop) {
  const int sensor = s.model.FindBody(c.frame_id);
  FG_THROW_UNLESS(sensor > 0, "cloud frame \"", c.frame_id, "\" names no body of scenario ", s.name,
                  " (the camera's is \"camera\")");
  models::KinematicState state(s.model);
  state.Update(q_start);
  perception::PointCloud cloud;
  cloud.width = c.width;
  cloud.height = c.height;
  cloud.points.reserve(static_cast<size_t>(c.width) * static_cast<size_t>(c.height));
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const std::uint8_t* point = c.data.data() + std::size_t(v) * c.row_step + std::size_t(u) * c.point_step;
      float p[3];
      for (int a = 0; a < 3; ++a) std::memcpy(&p[a], point + c.offset[a], sizeof(float));
      cloud.points.emplace_back(p[0], p[1], p[2]);
    }
  }
  const Eigen::Isometry3d X_WS = state.X_WB(sensor);
  if (!self_W.empty()) {
    const Eigen::Vector3f nan = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    size_t finite = 0, cut = 0;
    for (Eigen::Vector3f& p : cloud.points) {
      if (!p.allFinite()) continue;
      ++finite;
      const Eigen::Vector3d p_W = X_WS * p.cast<double>();
      for (const Eigen::AlignedBox3d& box : self_W) {
        if (box.contains(p_W)) {
          p = nan;
          ++cut;
          break;
        }
      }
    }
    // Every point on the robot itself: say so (perception would see only "NaN or infinite").
    FG_THROW_UNLESS(finite == 0 || cut < finite, "every one of the cloud's ", finite,
                    " finite points lies on the robot's own links (their collision shapes grown by ",
                    kSelfFilterMargin_m * 1000.0, " mm): check the camera pose and the robot's shapes");
  }
  perception::PerceptionOptions options;
  // The world's z is up (the scenarios', URDF's convention): the table faces it, a wall or the
  // floor seen beside it is not the support plane.
  options.plane_axis_W = Eigen::Vector3d::UnitZ();
  options.target_hint_W = hint_W;
  options.max_hint_distance_m = max_hint_m;
  return perception::Perceive(cloud, X_WS, options, stop);
}

JobOutcome::Perception Summary(const perception::PerceptionResult& r, const Eigen::Vector3d& hint_W) {
  JobOutcome::Perception out;
  out.status = perception::ToString(r.status);
  out.message = r.message;
  out.table_height_m = r.support.found ? r.support.height_m : 0.0;
  out.num_objects = static_cast<int>(r.objects.size());
  out.obstacle_voxels = r.counts.obstacle_voxels;
  out.time_ms = r.timings.total_ms;
  if (r.target >= 0) {
    const perception::ObjectEstimate& t = r.target_object();
    out.target_found = true;
    out.target_primitive = perception::ToString(t.primitive.type);
    out.target_center_W = t.center_W;
    out.target_dims_m = t.dims_m;
    out.target_signature = t.signature;
    if (t.alternative) {
      out.target_alternative_signature = perception::ComputeSignature(t.alternative->type, t.alternative->size_m).key;
    }
    out.target_offset_m = (t.center_W.head<2>() - hint_W.head<2>()).norm();
  }
  return out;
}

// The scenario's modelled object in the cloud: the target is the object nearest it.
JobOutcome::Perception PerceiveCloud(const SceneCloud& c, const models::Scenario& s, const Eigen::VectorXd& q_start,
                                     std::shared_ptr<const octomap::OcTree>* obstacles,
                                     const perception::CancelCallback& stop, bool* stopped) {
  models::KinematicState state(s.model);
  state.Update(q_start);
  Eigen::Vector3d object_W = Eigen::Vector3d::Zero();
  for (const int b : s.object_bodies) object_W += state.X_WB(b).translation();
  object_W /= std::max<size_t>(1, s.object_bodies.size());
  const perception::PerceptionResult r = PerceiveIn(c, s, q_start, object_W, 0.3, {}, stop);
  *stopped = r.status == perception::PerceptionStatus::kCancelled;
  *obstacles = r.obstacles;
  return Summary(r, object_W);
}

// A perceived target as the object to plan for: its primitive at its signature's dimensions
// (the geometry its task map is built on, so that a map found by the signature fits), in the
// frame O the signature's order defines — a box's edges ascending along O's x, y, z (a right-
// handed turn of the primitive's axes, the x axis reversed if need be); a cylinder's axis along z; a sphere at its centre.
struct PerceivedObject {
  std::vector<models::Shape> shapes;  // in O
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  std::string signature;
  perception::Primitive primitive;  // the estimate's (or its alternative) the object is modelled as
};

// `sig`: the estimate's signature or one of its candidates (perception/signature.h rules 3, 5).
PerceivedObject ObjectOf(const perception::ObjectEstimate& t, const perception::ObjectSignature& sig) {
  const perception::SignatureOptions options;
  // The primitive the signature stands for: the estimate's, or the alternative a close choice
  // kept (perception/signature.h rule 5).
  const perception::Primitive& p =
      sig.type != t.primitive.type && t.alternative && t.alternative->type == sig.type ? *t.alternative : t.primitive;
  PerceivedObject o;
  o.signature = sig.key;
  o.primitive = p;
  o.X_WO = p.X_WP;
  std::vector<double> dims;
  for (const int b : sig.buckets) dims.push_back(std::max(1, b) * options.bucket_m);
  switch (p.type) {
    case perception::PrimitiveType::kBox: {
      std::array<int, 3> axis = {0, 1, 2};
      std::stable_sort(axis.begin(), axis.end(), [&](int a, int b) { return p.size_m[a] < p.size_m[b]; });
      Eigen::Matrix3d R_PO;
      for (int k = 0; k < 3; ++k) R_PO.col(k) = Eigen::Vector3d::Unit(axis[static_cast<size_t>(k)]);
      if (R_PO.determinant() < 0.0) R_PO.col(0) = -R_PO.col(0);  // O's z stays P's if it was
      o.X_WO.linear() = p.X_WP.linear() * R_PO;
      o.shapes.push_back(models::Shape::Box(Eigen::Vector3d(dims[0], dims[1], dims[2])));
      break;
    }
    case perception::PrimitiveType::kCylinder:
      o.shapes.push_back(models::Shape::Cylinder(0.5 * dims[0], dims[1]));
      break;
    case perception::PrimitiveType::kSphere:
      o.shapes.push_back(models::Shape::Sphere(0.5 * dims[0]));
      break;
  }
  o.shapes.back().name = "object";
  return o;
}

// The world-aligned box of every collision shape of the scene's bodies at q, grown by margin_m.
std::vector<Eigen::AlignedBox3d> ShapeBounds(const models::Scenario& s, const Eigen::VectorXd& q, double margin_m) {
  models::KinematicState state(s.model);
  state.Update(q);
  std::vector<Eigen::AlignedBox3d> boxes;
  for (int b = 0; b < s.model.num_bodies(); ++b) {
    for (const models::Shape& shape : s.model.body(b).collision) {
      const Eigen::Isometry3d X_WS = state.X_WB(b) * shape.X_BS;
      Eigen::Vector3d half = Eigen::Vector3d::Zero();
      switch (shape.type) {
        case models::ShapeType::kBox: half = 0.5 * shape.box_size; break;
        case models::ShapeType::kSphere: half.setConstant(shape.radius); break;
        case models::ShapeType::kCapsule: half << shape.radius, shape.radius, 0.5 * shape.length + shape.radius; break;
        case models::ShapeType::kCylinder: half << shape.radius, shape.radius, 0.5 * shape.length; break;
        case models::ShapeType::kMesh:
          if (shape.mesh) {
            for (const Eigen::Vector3d& v : shape.mesh->vertices) half = half.cwiseMax(v.cwiseAbs());
          }
          break;
      }
      // The shape's box in its own frame, then its world-aligned bound.
      const Eigen::Vector3d extent = X_WS.linear().cwiseAbs() * half + Eigen::Vector3d::Constant(margin_m);
      boxes.emplace_back(X_WS.translation() - extent, X_WS.translation() + extent);
    }
  }
  return boxes;
}

// The perceived obstacles the scene model does not explain: the occupied cells farther than
// `margin_m` outside the world-aligned box of every collision shape of the scene (robot, table,
// the object) at the start posture. What remains is what the model lacks: e.g. a box put next
// to the basket.
std::shared_ptr<octomap::OcTree> UnmodelledObstacles(const octomap::OcTree& perceived, const models::Scenario& s,
                                                     const Eigen::VectorXd& q_start, double margin_m) {
  const std::vector<Eigen::AlignedBox3d> boxes = ShapeBounds(s, q_start, margin_m);
  auto out = std::make_shared<octomap::OcTree>(perceived.getResolution());
  for (auto it = perceived.begin_leafs(); it != perceived.end_leafs(); ++it) {
    if (!perceived.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    const Eigen::Vector3d p(c.x(), c.y(), c.z());
    bool explained = false;
    for (const Eigen::AlignedBox3d& box : boxes) explained = explained || box.contains(p);
    if (!explained) out->updateNode(c, true);
  }
  return out;
}

// The scene with the unmodelled obstacles attached to the world and watched by the hand and arm
// (threshold 3 cm), or null if there are none.
std::shared_ptr<const models::Scenario> WithObstacles(const std::shared_ptr<const models::Scenario>& scene,
                                                      const std::shared_ptr<octomap::OcTree>& obstacles) {
  size_t occupied = 0;
  for (auto it = obstacles->begin_leafs(); it != obstacles->end_leafs(); ++it) occupied += obstacles->isNodeOccupied(*it);
  if (occupied == 0) return nullptr;
  auto s = std::make_shared<models::Scenario>(*scene);
  auto collision = std::make_shared<models::CollisionModel>(*scene->collision);
  collision->AddOctree(obstacles, 0, Eigen::Isometry3d::Identity(), "perceived_obstacles");
  // The robot's bodies that the scenario watches against its object (hand, fingers, forearm).
  std::vector<models::CollisionPair> pairs;
  std::vector<int> watched;
  for (const models::CollisionPair& p : scene->pairs) {
    const bool object = std::count(scene->object_bodies.begin(), scene->object_bodies.end(), p.body_b) > 0;
    if (!object || std::count(watched.begin(), watched.end(), p.body_a) > 0) continue;
    watched.push_back(p.body_a);
    pairs.push_back({p.body_a, 0, 0.03, s->model.body(p.body_a).name + "/perceived_obstacles"});
  }
  collision->AddPairs(pairs);
  s->pairs.insert(s->pairs.end(), pairs.begin(), pairs.end());
  s->collision = collision;
  return s;
}

}  // namespace

Eigen::Matrix3Xf SceneCloud::FinitePoints() const {
  Eigen::Matrix3Xf p_C(3, finite_points);
  Eigen::Index n = 0;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::uint8_t* point =
          data.data() + std::size_t(v) * row_step + std::size_t(u) * point_step;
      float p[3];
      for (int a = 0; a < 3; ++a) std::memcpy(&p[a], point + offset[a], sizeof(float));
      if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && n < finite_points) {
        p_C.col(n++) << p[0], p[1], p[2];
      }
    }
  }
  return p_C;
}

const char* ToString(JobStatus status) {
  switch (status) {
    case JobStatus::kSuccess:
      return "success";
    case JobStatus::kTimeout:
      return "timeout";
    case JobStatus::kNotConverged:
      return "not_converged";
    case JobStatus::kTargetNotReached:
      return "target_not_reached";
    case JobStatus::kInCollision:
      return "in_collision";
    case JobStatus::kStartInCollision:
      return "start_in_collision";
    case JobStatus::kTargetOutOfReach:
      return "target_out_of_reach";
    case JobStatus::kInvalidOptions:
      return "invalid_options";
    case JobStatus::kInvalidInput:
      return "invalid_input";
    case JobStatus::kCancelled:
      return "cancelled";
    case JobStatus::kMalformedRequest:
      return "malformed_request";
    case JobStatus::kInvalidRequest:
      return "invalid_request";
    case JobStatus::kBusy:
      return "busy";
    case JobStatus::kInternalError:
      return "internal_error";
    case JobStatus::kShuttingDown:
      return "shutting_down";
  }
  return "unknown";
}

JobStatus FromPlanStatus(planning::PlanStatus status) {
  switch (status) {
    case planning::PlanStatus::kSuccess:
      return JobStatus::kSuccess;
    case planning::PlanStatus::kTimeout:
      return JobStatus::kTimeout;
    case planning::PlanStatus::kNotConverged:
      return JobStatus::kNotConverged;
    case planning::PlanStatus::kTargetNotReached:
      return JobStatus::kTargetNotReached;
    case planning::PlanStatus::kInCollision:
      return JobStatus::kInCollision;
    case planning::PlanStatus::kStartInCollision:
      return JobStatus::kStartInCollision;
    case planning::PlanStatus::kTargetOutOfReach:
      return JobStatus::kTargetOutOfReach;
    case planning::PlanStatus::kInvalidOptions:
      return JobStatus::kInvalidOptions;
    case planning::PlanStatus::kInvalidInput:
      return JobStatus::kInvalidInput;
    case planning::PlanStatus::kCancelled:
      return JobStatus::kCancelled;
  }
  return JobStatus::kInternalError;
}

JobOutcome Rejection(JobStatus status, std::string message) {
  JobOutcome out;
  out.status = status;
  out.message = std::move(message);
  return out;
}

JobRunner::JobRunner(SceneCache* cache, TaskMapCache* task_maps) : cache_(cache), task_maps_(task_maps) {
  FG_DEMAND(cache != nullptr && task_maps != nullptr);
}

void JobRunner::AddRobot(std::shared_ptr<const models::RobotDescription> robot) {
  FG_DEMAND(robot != nullptr);
  robots_[robot->name] = std::move(robot);
}

std::vector<std::string> JobRunner::RobotNames() const {
  std::vector<std::string> names;
  for (const auto& [name, robot] : robots_) names.push_back(name);
  return names;
}

JobOutcome JobRunner::Run(const PlanJob& job, const planning::CancelCallback& cancel,
                          const planning::ProgressCallback& progress) const {
  const Clock::time_point start = Clock::now();
  JobOutcome out;
  out.scenario = job.scenario;
  out.placement = job.placement;
  out.robot = job.robot;
  out.timings_ms.push_back({"accept", Ms(job.accepted - job.received)});
  out.timings_ms.push_back({"queue", Ms(start - job.accepted)});
  const double budget_s = job.options.time_budget_s;
  // Long steps before the planner (perception, a task map being built) end when the request is
  // cancelled or out of its budget.
  const Clock::time_point deadline =
      job.received + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(budget_s));
  auto give_up = [&] { return (cancel && cancel()) || Clock::now() >= deadline; };
  auto stopped_while = [&](const std::string& what, Clock::time_point since) {
    const bool cancelled = cancel && cancel();
    out.status = cancelled ? JobStatus::kCancelled : JobStatus::kTimeout;
    out.message = std::string(cancelled ? "cancelled" : "the time budget of " + Fmt(budget_s) + " s ran out") +
                  " while " + what + " (" + Fmt(Seconds(Clock::now() - since)) + " s so far); not planned";
  };
  try {
    const double waited_s = Seconds(start - job.received);
    if (waited_s >= budget_s) {
      out.status = JobStatus::kTimeout;
      out.message = "waited " + Fmt(waited_s) + " s in the queue, beyond its time budget of " +
                    Fmt(budget_s) + " s; not planned";
      return out;
    }
    std::shared_ptr<const models::Scenario> scenario;  // the scene as modelled
    std::shared_ptr<const models::Scenario> planned_scene;  // and with what perception adds
    // The object's task map: in memory, from the store, or built now (and saved).
    std::function<TaskMapCache::Entry(const TaskMapCache::GiveUp&)> find_map;
    if (job.scenario == kPerceivedScenario) {
      // A described robot in the scene its camera saw: the object nearest the hint and the
      // table are perceived, the rest of what the cloud holds becomes obstacles.
      const auto described = robots_.find(job.robot);
      if (described == robots_.end()) {
        std::vector<std::string> known;
        for (const auto& [name, robot] : robots_) known.push_back(name);
        FG_THROW_UNLESS(false, "scenario ", kPerceivedScenario, ": unknown robot \"", job.robot, "\" (",
                        known.empty() ? std::string("no robot description is loaded")
                                      : "described robots: " + List(known), ")");
      }
      FG_THROW_UNLESS(job.cloud.has_value(), "scenario ", kPerceivedScenario, " needs the scene's point cloud");
      FG_THROW_UNLESS(job.target_hint_W.has_value(), "scenario ", kPerceivedScenario,
                      " needs a target hint: a point near the object to grasp");
      const models::RobotDescription& robot = *described->second;
      FG_THROW_UNLESS(job.robot_digest.empty() || job.robot_digest == robot.digest, "robot \"", robot.name,
                      "\": the request's description (digest ", job.robot_digest,
                      ") differs from the one this service loaded from ", robot.file, " (digest ", robot.digest,
                      "); start the service with the same description file, or plan with --local");
      models::Scenario alone;  // the robot and its camera, to see from
      alone.name = kPerceivedScenario;
      alone.model = models::MakeRobotModel(robot);
      alone.q_start = models::RobotStart(robot, alone.model);
      const Eigen::VectorXd q_sense = StartConfiguration(job, alone);
      const Clock::time_point perceive_start = Clock::now();
      const perception::PerceptionResult r = PerceiveIn(*job.cloud, alone, q_sense, *job.target_hint_W, kHintRadius_m,
                                                        ShapeBounds(alone, q_sense, kSelfFilterMargin_m), give_up);
      out.perception = Summary(r, *job.target_hint_W);
      out.timings_ms.push_back({"perception", out.perception->time_ms});
      if (r.status == perception::PerceptionStatus::kCancelled) {
        stopped_while("perceiving the cloud", perceive_start);
        return out;
      }
      if (r.target < 0) {
        out.status = JobStatus::kTargetOutOfReach;
        out.message = "perception found no object within " + Fmt(kHintRadius_m) + " m of the target hint (" +
                      Fmt(job.target_hint_W->x()) + ", " + Fmt(job.target_hint_W->y()) + ", " +
                      Fmt(job.target_hint_W->z()) + ") m: " + (r.ok() ? std::string("") : r.message + "; ") +
                      std::to_string(r.objects.size()) + " object(s) seen";
        return out;
      }
      // The estimate's signature, or — when its map is neither in memory nor stored — a
      // neighbouring one's whose map is (a dimension near a bucket edge falls either way in
      // two views, and so does a close choice of primitive: perception/signature.h rules 3
      // and 5), before a map is built for it.
      const std::vector<perception::ObjectSignature> candidates = perception::CandidateSignatureSet(r.target_object());
      PerceivedObject object = ObjectOf(r.target_object(), candidates.front());
      auto scenario_of = [&](const PerceivedObject& o) {
        models::PerceivedScene scene;
        scene.object_shapes = o.shapes;
        scene.X_WO = o.X_WO;
        scene.object_signature = o.signature;
        scene.has_table = r.support.found;
        if (scene.has_table) scene.table = r.support.collision_box;
        return std::make_shared<const models::Scenario>(models::MakeRobotScenario(robot, scene));
      };
      scenario = scenario_of(object);
      const planning::HandSpec hand = planning::ScenarioHandSpec(*scenario);
      const bool map_goal = job.use_task_map && job.target_components.empty();
      if (map_goal && candidates.size() > 1 && task_maps_->Find(object.signature, hand) == nullptr) {
        for (size_t c = 1; c < candidates.size(); ++c) {
          const auto& buckets = candidates[c].buckets;
          if (*std::min_element(buckets.begin(), buckets.end()) < 1) continue;  // (no object of 0 mm)
          if (task_maps_->Find(candidates[c].key, hand) == nullptr) continue;
          object = ObjectOf(r.target_object(), candidates[c]);
          scenario = scenario_of(object);
          if (object.primitive.type != r.target_object().primitive.type) {
            // The object is modelled as the other primitive of a close choice (rule 5).
            out.perception->target_primitive = perception::ToString(object.primitive.type);
            out.perception->target_center_W = object.primitive.X_WP.translation();
            out.perception->target_dims_m = object.primitive.size_m;
            out.perception->message += "; the object is modelled as the " + out.perception->target_primitive +
                                       " it fits nearly as well, whose task map " + object.signature + " is stored";
          } else {
            out.perception->message += "; the task map of the neighbouring signature " + object.signature + " is used";
          }
          break;
        }
      }
      planned_scene = scenario;
      if (r.obstacles) {
        const auto unmodelled = UnmodelledObstacles(*r.obstacles, *scenario, q_sense, 0.03);
        out.perception->unmodelled_voxels = static_cast<int>(unmodelled->getNumLeafNodes());
        if (auto with = WithObstacles(scenario, unmodelled)) planned_scene = with;
      }
      find_map = [this, object, hand](const TaskMapCache::GiveUp& give_up) {
        return task_maps_->Get(object.signature, object.shapes, hand, give_up);
      };
      out.taskmap_signature = object.signature;
    } else {
      const SceneCache::Entry entry = cache_->Get(job.scenario, job.placement, job.objects);
      out.cache_hit = entry.hit;
      scenario = entry.scenario;
      planned_scene = scenario;
      const models::Scenario& s = *scenario;
      const std::string robot = RobotName(s);
      FG_THROW_UNLESS(job.robot.empty() || job.robot == robot, "robot \"", job.robot,
                      "\" is not the robot of scenario ", s.name, " (", robot, ")");
      // The cloud: perceived; what the scene model does not explain becomes an obstacle.
      if (job.cloud) {
        const Eigen::VectorXd q_start = StartConfiguration(job, s);
        std::shared_ptr<const octomap::OcTree> perceived;
        bool stopped = false;
        const Clock::time_point perceive_start = Clock::now();
        out.perception = PerceiveCloud(*job.cloud, s, q_start, &perceived, give_up, &stopped);
        if (stopped) {
          out.timings_ms.push_back({"perception", out.perception->time_ms});
          stopped_while("perceiving the cloud", perceive_start);
          return out;
        }
        if (perceived) {
          const auto unmodelled = UnmodelledObstacles(*perceived, s, q_start, 0.03);
          out.perception->unmodelled_voxels = static_cast<int>(unmodelled->getNumLeafNodes());
          if (auto with = WithObstacles(scenario, unmodelled)) planned_scene = with;
        }
        out.timings_ms.push_back({"perception", out.perception->time_ms});
      }
      const planning::ObjectTaskMapSpec spec = planning::ModelObjectTaskMapSpec(s.model.body(s.object).name);
      find_map = [this, spec, hand = planning::ScenarioHandSpec(s)](const TaskMapCache::GiveUp& give_up) {
        return task_maps_->Get(spec, hand, give_up);
      };
      out.taskmap_signature = spec.signature;
    }
    const models::Scenario& s = *scenario;
    out.robot = s.name == kPerceivedScenario ? job.robot : RobotName(s);
    for (const models::Dof& d : s.model.dofs()) out.dof_names.push_back(d.name);
    const bool map_goal = job.use_task_map && job.target_components.empty();
    const planning::PlanningProblem problem =
        MakeProblem(job, planned_scene, map_goal, &out.target_components);
    std::shared_ptr<const planning::TaskMap> map;
    std::string store_note;  // a stored map not used, or one that could not be stored
    if (map_goal) {
      const Clock::time_point map_start = Clock::now();
      // A map being loaded or built is waited for while the request is wanted and in time.
      const TaskMapCache::Entry entry = find_map(give_up);
      if (!entry.busy.empty()) {
        out.status = JobStatus::kBusy;
        out.message = "the task map of " + out.taskmap_signature + " is not in memory and " + entry.busy;
        return out;
      }
      if (entry.gave_up) {
        out.timings_ms.push_back({"taskmap", Ms(Clock::now() - map_start)});
        stopped_while("the task map of " + out.taskmap_signature + " was being built", map_start);
        out.message += ". The build goes on (in a service while it runs, in plan --local until the process ends) and is stored (kept in memory if the store cannot take it): the next request for this object finds it";
        return out;
      }
      map = entry.map;
      store_note = entry.store_note;
      out.taskmap_hit = entry.hit;
      out.taskmap_build_ms = entry.build_ms;
      out.timings_ms.push_back({"taskmap", Ms(Clock::now() - map_start)});
    } else {
      out.taskmap_signature.clear();
    }

    // A first request for an object pays for its map out of its own budget: said on a timeout.
    auto map_note = [&]() -> std::string {
      if (!map_goal || out.taskmap_hit) return "";
      return " (the task map of " + out.taskmap_signature + " was built for this request in " +
             Fmt(out.taskmap_build_ms / 1000.0) + " s of its " + Fmt(budget_s) + " s budget; " +
             (store_note.empty() ? "it is stored now" : "it is kept in memory") +
             ", so the next request plans with the whole budget)";
    };
    planning::PlannerOptions options = job.options;
    const Clock::time_point setup_done = Clock::now();
    out.timings_ms.push_back({"setup", Ms(setup_done - start)});
    // The budget counts from the request's arrival: what the queue and the setup left.
    options.time_budget_s = budget_s - Seconds(setup_done - job.received);
    if (options.time_budget_s <= 0.0) {
      out.status = JobStatus::kTimeout;
      out.message = "the time budget of " + Fmt(budget_s) + " s ran out before planning began" + map_note();
      if (!store_note.empty()) out.message += "; task-map store: " + store_note;
      return out;
    }
    out.num_attractors = options.attractor.num_attractors;
    out.duration_s = options.attractor.duration_s;
    if (map_goal) {
      planning::TaskMapPlanOptions map_options;
      map_options.plan_all_clusters = job.all_clusters;
      map_options.check_cache = grasp_checks_;
      out.grasp = planning::PlanGrasp(problem, map, map_options, options, cancel, progress);
      out.result = out.grasp->plan;
      // The residual is the final hand task's distance to the grasp reached, per component.
      if (out.result.target_residual.size() > 0) {
        const std::vector<std::string> layout = s.task.ComponentNames();
        for (const char* element : {"hand_position", "hand_axis"}) {
          const int e = s.task.FindElement(element);
          if (e < 0) continue;
          for (int i = 0; i < s.task.elements()[e].dim(); ++i) out.target_components.push_back(layout[s.task.offset(e) + i]);
        }
        if (static_cast<Eigen::Index>(out.target_components.size()) != out.result.target_residual.size()) {
          out.target_components.clear();
          out.result.target_residual.resize(0);
        }
      }
    } else {
      out.result = planning::Plan(problem, options, cancel, progress);
    }
    out.planned = true;
    out.timings_ms.push_back({"optimize", Ms(Clock::now() - setup_done)});
    out.timings_ms.push_back({"forward_pass", out.result.forward_ms});
    out.timings_ms.push_back({"backward_pass", out.result.backward_ms});
    if (out.result.coarse_forward_passes > 0) {
      out.timings_ms.push_back({"coarse_forward_pass", out.result.coarse_forward_ms});
      out.timings_ms.push_back({"coarse_backward_pass", out.result.coarse_backward_ms});
    }
    out.status = FromPlanStatus(out.result.status);
    out.message = out.result.message;
    if (out.status == JobStatus::kTimeout) out.message += map_note();
    if (!store_note.empty()) out.message += "; task-map store: " + store_note;
  } catch (const InputError& e) {
    out.status = JobStatus::kInvalidRequest;
    out.message = e.what();
  } catch (const std::exception& e) {
    out.status = JobStatus::kInternalError;
    out.message = std::string("internal error while planning: ") + e.what();
  } catch (...) {
    out.status = JobStatus::kInternalError;
    out.message = "internal error while planning: an unknown exception";
  }
  return out;
}

}  // namespace fg::service
