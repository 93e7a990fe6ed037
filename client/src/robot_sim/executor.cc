#include "executor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "fg/models/error.h"

namespace fg::robot_sim {
namespace {

// A guarded move stops when the palm is this fraction of the contact tolerance from the
// object: touching, not merely within the tolerance the contacts are counted at.
constexpr double kTouch = 0.25;


constexpr double kInf = std::numeric_limits<double>::infinity();
// A movement of more steps is refused (60 s at 1 kHz): it would hold the robot for too long.
constexpr long kMaxSteps = 60000;

std::string Mm(double m) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << m * 1000.0 << " mm";
  return s.str();
}

}  // namespace

bool ExecutorOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  const std::pair<const char*, double> positive[] = {
      {"proximity_m", proximity_m},
      {"approach_speed_m_s", approach_speed_m_s},
      {"finger_speed_rad_s", finger_speed_rad_s},
      {"contact_tolerance_m", contact_tolerance_m},
      {"max_penetration_m", max_penetration_m},
      {"lift_duration_s", lift_duration_s},
      {"start_tolerance", start_tolerance}};
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0 && std::isfinite(value))) {
      return fail(std::string(name) + " must be finite and > 0, got " + std::to_string(value));
    }
  }
  const std::pair<const char*, double> non_negative[] = {
      {"max_approach_m", max_approach_m}, {"lift_m", lift_m}, {"settle_s", settle_s}};
  for (const auto& [name, value] : non_negative) {
    if (!(value >= 0.0 && std::isfinite(value))) {
      return fail(std::string(name) + " must be finite and ≥ 0, got " + std::to_string(value));
    }
  }
  if (!(sensor_armed_from >= 0.0 && sensor_armed_from <= 1.0)) {
    return fail("sensor_armed_from must be in [0, 1], got " + std::to_string(sensor_armed_from));
  }
  return quality.IsValid(why);
}

// One execution: the kinematic state, the controller's workspace, the commanded task state of
// the attractor dynamics, and what the outcome collects along the way.
struct Executor::Run {
  explicit Run(const models::KinematicModel& model) : state(model), probe(model) {}
  models::KinematicState state;
  models::KinematicState probe;  // for trying a finger angle before commanding it
  planning::ControllerWorkspace ws;
  Eigen::VectorXd q, q_next, qd, x, x_prev, x_next;
  double dt = 0.01;
  std::vector<models::PairDistance> distances;
  std::vector<bool> penetrating;  // per scenario pair, at the last step
  // Per body: the object bodies the order names, which the palm's sensor looks for and the
  // hand approaches; the fingers close on, and touch, any body of the object (it is one
  // rigid thing: a finger stops at a side bar as at the top bar).
  std::vector<bool> target;
  bool grasping = false;          // hand-object pairs are the grasp from now on, not collisions
  bool attached = false;          // the object moves with the hand: no object pair is watched
  const StepCallback* on_step = nullptr;
  bool aborted = false;
  ExecutionOutcome out;
};

Executor::Executor(std::shared_ptr<const models::Scenario> scenario, ExecutorOptions options)
    : scenario_(std::move(scenario)), options_(std::move(options)) {
  FG_THROW_UNLESS(scenario_ != nullptr, "robot-sim: no scenario");
  std::string why;
  FG_THROW_UNLESS(options_.IsValid(&why), "robot-sim options: ", why);
  const models::Scenario& s = *scenario_;
  const models::KinematicModel& m = s.model;
  FG_THROW_UNLESS(s.hand > 0 && s.object > 0 && !s.object_bodies.empty(), "scenario ", s.name,
                  " has no hand or no object to grasp");
  robot_ = s.robot_urdfs.empty() ? "" : std::filesystem::path(s.robot_urdfs.front()).stem().string();
  // The planner's controller exactly: its default options with the scenario's mobility, the
  // coupled fingers out of the inverse kinematics (planner.cc does the same).
  planning::ControllerOptions controller;
  controller.inverse_weights =
      s.inverse_weights.size() == m.num_dofs() ? s.inverse_weights : Eigen::VectorXd::Ones(m.num_dofs());
  for (const int f : s.finger_dofs) controller.inverse_weights[f] = 0.0;
  controller_ = planning::WholeBodyController(m, s.task, controller);

  // The palm frame sits on a fixed joint; the nearest moving body above it carries the hand.
  const std::vector<int>& support = m.body(s.hand).support;
  FG_THROW_UNLESS(!support.empty(), "the hand of ", s.name, " does not move");
  const int carrier = support.back();
  // The body whose shape makes palm contact and the hand's root, as the scenario names them
  // (the arm7's palm cylinder is a body fixed to its last link); else the carrier for both.
  palm_body_ = carrier;
  int hand_root = carrier;
  const models::ScenarioHand& named = s.grasp_hand;
  if (!named.palm_body.empty()) {
    palm_body_ = m.FindBody(named.palm_body);
    FG_THROW_UNLESS(palm_body_ > 0, "scenario ", s.name, " has no palm body \"", named.palm_body, "\"");
  }
  if (!named.root_link.empty()) {
    hand_root = m.FindBody(named.root_link);
    FG_THROW_UNLESS(hand_root > 0, "scenario ", s.name, " has no hand root \"", named.root_link, "\"");
  }
  auto in_hand = [&](int b) {
    while (b > 0 && b != hand_root) b = m.body(b).parent;
    return b == hand_root;
  };
  for (const int f : s.finger_dofs) {
    for (int b = 1; b < m.num_bodies(); ++b) {
      const auto& sb = m.body(b).support;
      if (m.body(b).dof == f && std::find(sb.begin(), sb.end(), carrier) != sb.end()) finger_dof_ = f;
    }
  }
  FG_THROW_UNLESS(finger_dof_ >= 0, "no coupled finger DoF of ", s.name, " moves a finger of ",
                  m.body(palm_body_).name);
  for (int b = 1; b < m.num_bodies(); ++b) {
    const auto& sb = m.body(b).support;
    if (!m.body(b).collision.empty() && std::find(sb.begin(), sb.end(), carrier) != sb.end() && in_hand(b)) {
      hand_bodies_.push_back(b);
    }
  }
  std::vector<models::CollisionPair> pairs;
  for (const int a : hand_bodies_) {
    for (const int b : s.object_bodies) {
      if (m.body(b).collision.empty()) continue;
      pairs.push_back({a, b, 0.0, m.body(a).name + "/" + m.body(b).name});
    }
  }
  grasp_collision_ = std::make_unique<models::CollisionModel>(m, pairs);
  // Each grasp pair's finger: the topmost body on its hand body's path that the coupled finger
  // DoF moves (−1: the palm, not moved by it).
  std::map<int, int> finger_of_root;
  for (const models::CollisionPair& pair : pairs) {
    int root = -1;
    for (int b = pair.body_a; b > 0 && m.body(b).dof == finger_dof_; b = m.body(b).parent) root = b;
    if (root >= 0 && !finger_of_root.count(root)) {
      const int next = static_cast<int>(finger_of_root.size());
      finger_of_root[root] = next;
    }
    grasp_pair_finger_.push_back(root >= 0 ? finger_of_root[root] : -1);
  }
  num_fingers_ = static_cast<int>(finger_of_root.size());
  for (const auto& p : s.pairs) {
    const bool hand = std::count(hand_bodies_.begin(), hand_bodies_.end(), p.body_a) > 0;
    const bool object = std::count(s.object_bodies.begin(), s.object_bodies.end(), p.body_b) > 0;
    pair_is_grasp_.push_back(hand && object);
  }
  const int position = s.task.FindElement("hand_position");
  if (position >= 0) {
    position_row_ = s.task.offset(position);
    position_reference_ = s.task.elements()[position].reference;
  }
}

std::vector<std::string> Executor::dof_names() const {
  std::vector<std::string> names;
  for (const auto& d : scenario_->model.dofs()) names.push_back(d.name);
  return names;
}

std::string Executor::Validate(const ExecuteOrder& o, const Eigen::VectorXd& q_now) const {
  const models::Scenario& s = *scenario_;
  const models::KinematicModel& m = s.model;
  if (o.request_id.empty()) return "request_id is empty";
  if (o.request_id.size() > 256) {
    return "request_id has " + std::to_string(o.request_id.size()) + " characters, more than 256";
  }
  if (!o.robot.empty() && o.robot != robot_) {
    return "robot \"" + o.robot + "\" is not this robot (" + robot_ + ")";
  }
  const std::vector<std::string> layout = s.task.ComponentNames();
  if (o.task_layout.size() != layout.size()) {
    return "task layout has " + std::to_string(o.task_layout.size()) +
           " components, the robot's task has " + std::to_string(layout.size());
  }
  for (size_t i = 0; i < layout.size(); ++i) {
    if (o.task_layout[i] != layout[i]) {
      return "task component " + std::to_string(i) + " is \"" + o.task_layout[i] +
             "\", the robot's is \"" + layout[i] + "\"";
    }
  }
  if (o.num_attractors < 1 || o.num_attractors > 100) {
    return "num_attractors " + std::to_string(o.num_attractors) + " is outside [1, 100]";
  }
  if (!(o.dt_s > 0.0 && o.dt_s <= 0.1)) return "dt_s " + std::to_string(o.dt_s) + " is outside (0, 0.1]";
  if (!(o.duration_s > 0.0 && o.duration_s <= 60.0)) {
    return "duration_s " + std::to_string(o.duration_s) + " is outside (0, 60]";
  }
  const long steps = std::lround(o.duration_s / o.dt_s);
  if (steps < 1) return "duration_s is less than one step of dt_s";
  if (steps > kMaxSteps) {
    return "duration_s / dt_s = " + std::to_string(steps) + " steps, more than " + std::to_string(kMaxSteps);
  }
  {
    // The phases after the reach run at the order's step too: the final approach, the
    // settling, the fingers closing (at most π), the lift.
    const double after_s = options_.max_approach_m / options_.approach_speed_m_s + 2.0 * options_.settle_s +
                           M_PI / options_.finger_speed_rad_s + options_.lift_duration_s;
    // (In doubles: at a dt_s of 1e-19 the count overflows a long.)
    const double total = static_cast<double>(steps) + after_s / o.dt_s;
    if (!(total <= static_cast<double>(kMaxSteps))) {
      char count[32];
      std::snprintf(count, sizeof count, "%.3g", total);
      return "dt_s " + std::to_string(o.dt_s) + " makes " + count +
             " steps with the approach, grasp and lift after the reach (" + std::to_string(steps) +
             " for the reach), more than " + std::to_string(kMaxSteps) + "; the planner's step is 0.01 s";
    }
  }
  const size_t expected = layout.size() * static_cast<size_t>(o.num_attractors);
  if (o.attractors.size() != expected) {
    return "attractors has " + std::to_string(o.attractors.size()) + " values, expected d × K = " +
           std::to_string(layout.size()) + " × " + std::to_string(o.num_attractors) + " = " +
           std::to_string(expected);
  }
  for (size_t i = 0; i < o.attractors.size(); ++i) {
    if (!std::isfinite(o.attractors[i])) {
      return "attractor value " + std::to_string(i) + " (component \"" + layout[i % layout.size()] +
             "\" of attractor " + std::to_string(i / layout.size() + 1) + ") is not finite";
    }
  }
  if (o.dof_names.size() != o.q_start.size()) {
    return "start posture has " + std::to_string(o.q_start.size()) + " values for " +
           std::to_string(o.dof_names.size()) + " DoF names";
  }
  for (size_t i = 0; i < o.dof_names.size(); ++i) {
    const int dof = m.FindDof(o.dof_names[i]);
    if (dof < 0) return "start posture names an unknown DoF \"" + o.dof_names[i] + "\"";
    if (!std::isfinite(o.q_start[i])) return "start posture of " + o.dof_names[i] + " is not finite";
    const double off = std::abs(o.q_start[i] - q_now[dof]);
    if (off > options_.start_tolerance) {
      return "the plan starts with " + o.dof_names[i] + " = " + std::to_string(o.q_start[i]) +
             ", the robot is at " + std::to_string(q_now[dof]) + " (more than " +
             std::to_string(options_.start_tolerance) + " apart): plan from the robot's state";
    }
  }
  if (!o.target_object.empty() && o.target_object != m.body(s.object).name) {
    bool known = false;
    std::string names;
    for (const int b : s.object_bodies) {
      known = known || m.body(b).name == o.target_object;
      names += (names.empty() ? "" : ", ") + m.body(b).name;
    }
    if (!known) return "target object \"" + o.target_object + "\" is none of " + names;
  }
  return "";
}

models::PairDistance Executor::PalmNearest(const Run& run, const models::KinematicState& state,
                                           bool sensor_cone) const {
  // The sensor looks out of the palm face: an object counts where the nearest point lies within
  // 60° of the palm normal (+z of the palm frame), not beside the hand's edge.
  constexpr double kCosSensorHalfAngle = 0.5;
  const Eigen::Vector3d z_W = state.X_WB(scenario_->hand).linear().col(2);
  models::PairDistance nearest;
  for (int i = 0; i < grasp_collision_->num_pairs(); ++i) {
    const models::CollisionPair& p = grasp_collision_->pair(i);
    if (p.body_a != palm_body_ || !run.target[p.body_b]) continue;
    const models::PairDistance pd = grasp_collision_->ComputeDistance(state, i);
    // n_W points from the object to the palm: an object in front of the face has n_W ≈ −z_W.
    if (sensor_cone && -pd.n_W.dot(z_W) < kCosSensorHalfAngle) continue;
    if (pd.distance_m < nearest.distance_m) nearest = pd;
  }
  return nearest;
}

double Executor::PalmDistance(const Run& run, const models::KinematicState& state) const {
  return PalmNearest(run, state, true).distance_m;
}

bool Executor::MoveHand(Run* run, const Eigen::Vector3d& offset_W, int ramp, double finger,
                        const std::function<bool()>& done) {
  const Eigen::Matrix3d R_RW = run->state.X_WB(position_reference_).linear().transpose();
  const Eigen::Vector3d offset_R = R_RW * offset_W;
  Eigen::VectorXd r = run->x;
  const Eigen::Vector3d start = r.segment<3>(position_row_);
  ramp = std::max(1, ramp);
  const int settle = static_cast<int>(std::lround(options_.settle_s / run->dt));
  for (int i = 1; i <= ramp + settle; ++i) {
    if (done && done()) return true;
    r.segment<3>(position_row_) = start + (std::min(i, ramp) / static_cast<double>(ramp)) * offset_R;
    if (!Advance(run, r, finger)) return false;
  }
  return true;
}

double Executor::DeepestFinger(const models::KinematicState& state) const {
  double d = kInf;
  for (int i = 0; i < grasp_collision_->num_pairs(); ++i) {
    if (grasp_collision_->pair(i).body_a == palm_body_) continue;
    d = std::min(d, grasp_collision_->ComputeDistance(state, i).distance_m);
  }
  return d;
}

void Executor::Track(Run* run) const {
  const models::Scenario& s = *scenario_;
  s.collision->ComputeDistances(run->state, &run->distances);
  for (size_t i = 0; i < run->distances.size(); ++i) {
    const models::CollisionPair& p = s.pairs[i];
    const bool object_pair = std::count(s.object_bodies.begin(), s.object_bodies.end(), p.body_b) > 0;
    if ((run->grasping && pair_is_grasp_[i]) || (run->attached && object_pair)) {
      run->penetrating[i] = false;
      continue;
    }
    const double d = run->distances[i].distance_m;
    if (d < run->out.min_clearance_m) {
      run->out.min_clearance_m = d;
      run->out.min_clearance_pair = p.name;
    }
    if (d < 0.0) {
      if (!run->penetrating[i]) ++run->out.collisions;  // a new contact event
      run->out.max_penetration_m = std::max(run->out.max_penetration_m, -d);
    }
    run->penetrating[i] = d < 0.0;
  }
}

bool Executor::Advance(Run* run, const Eigen::VectorXd& r, double finger) {
  const planning::AttractorOptions& g = gains_;
  // (A.3, A.4) x_{t+1} = x_t + a (r_{t+1} − x_t) + b (x_t − x_{t−1}), as the planner's rollout
  run->x_next = run->x + g.a * (r - run->x) + g.b * (run->x - run->x_prev);
  // (A.2) the whole-body controller, linearized at q_t
  controller_.Step(run->q, run->x_next, &run->ws, run->q_next);
  if (std::isfinite(finger)) run->q_next[finger_dof_] = finger;
  FG_THROW_UNLESS(run->q_next.allFinite(), "the controller diverged at step ", run->out.steps + 1);
  run->qd = (run->q_next - run->q) / run->dt;
  run->x_prev = run->x;
  run->x = run->x_next;
  run->q = run->q_next;
  run->state.Update(run->q);
  controller_.Linearize(run->state, &run->ws);
  ++run->out.steps;
  Track(run);
  if (*run->on_step && !(*run->on_step)(run->q, run->qd)) run->aborted = true;
  return !run->aborted;
}

bool Executor::CloseFingers(Run* run, double finger) {
  run->q_next = run->q;
  run->q_next[finger_dof_] = finger;
  run->qd = (run->q_next - run->q) / run->dt;
  run->q = run->q_next;
  run->state.Update(run->q);
  controller_.Linearize(run->state, &run->ws);
  run->x = run->x_prev = run->ws.x;  // at rest in the task where the arm holds
  ++run->out.steps;
  Track(run);
  if (*run->on_step && !(*run->on_step)(run->q, run->qd)) run->aborted = true;
  return !run->aborted;
}

void Executor::Rest(Run* run) const { run->x = run->x_prev = run->ws.x; }

ExecutionOutcome Executor::Execute(const ExecuteOrder& order, const Eigen::VectorXd& q_now,
                                   const StepCallback& on_step) {
  const models::Scenario& s = *scenario_;
  const models::KinematicModel& m = s.model;
  Run run(m);
  run.out.final_q = q_now;
  run.out.message = Validate(order, q_now);
  if (!run.out.message.empty()) return run.out;
  const int d = s.task.dim(), n = m.num_dofs(), K = order.num_attractors;
  const int T = static_cast<int>(std::lround(order.duration_s / order.dt_s));
  run.dt = order.dt_s;
  run.on_step = &on_step;
  run.out.min_clearance_m = kInf;
  run.penetrating.assign(s.pairs.size(), false);
  run.target.assign(m.num_bodies(), false);
  for (const int b : s.object_bodies) {
    run.target[b] = order.target_object.empty() || order.target_object == m.body(s.object).name ||
                    order.target_object == m.body(b).name;
  }
  run.ws.Resize(d, n);
  run.q = q_now;
  run.q_next = run.qd = Eigen::VectorXd::Zero(n);
  run.x_next = Eigen::VectorXd::Zero(d);
  run.state.Update(run.q);
  controller_.Linearize(run.state, &run.ws);
  run.x = run.x_prev = run.ws.x;
  Track(&run);
  auto finish = [&](std::string message) {
    run.out.message = std::move(message);
    run.out.final_q = run.q;
    run.out.execution_time_s = run.out.steps * run.dt;
    return run.out;
  };

  // 1. The attractor sequence: column 0 the robot's task state now, then x*_1..x*_K.
  Eigen::MatrixXd X(d, K + 1);
  X.col(0) = run.x;
  X.rightCols(K) = Eigen::Map<const Eigen::MatrixXd>(order.attractors.data(), d, K);
  Eigen::VectorXd r(d);
  for (int t = 0; t < T; ++t) {
    // (A.5) reference between attractors
    planning::Reference(X, t + 1, T, r);
    if (!Advance(&run, r)) return finish("stopped during the reach");
    const double palm = PalmDistance(run, run.state);
    if (t + 1 >= options_.sensor_armed_from * T && palm <= options_.proximity_m && !run.out.proximity_fired) {
      // The sensor sees the object: the reach goes on to the planned end (where the grasp is)
      // unless the palm touches first.
      run.out.proximity_fired = true;
      run.out.palm_distance_m = palm;
    }
    if (run.out.proximity_fired && palm <= kTouch * options_.contact_tolerance_m) break;
  }

  // 2. The final approach along the palm's approach axis (+z): until the sensor fires, then on
  // (a guarded move, the distance read from the sensor) until the palm touches the object.
  const Eigen::Vector3d p_palm_before = run.state.X_WB(s.hand).translation();
  const double step_m = options_.approach_speed_m_s * run.dt;
  if (position_row_ >= 0 && options_.max_approach_m > 0.0) {
    // From rest where the reach ended (its residual velocity would carry the palm sideways on
    // the way: 0.9 mm at the basket's left placement, enough to lose the force closure), in a
    // line along the axis, as the planner's grasp check closes the hand from the final posture.
    Rest(&run);
    const Eigen::Vector3d axis_W = run.state.X_WB(s.hand).linear().col(2);
    const auto palm_contact = [&] {
      const double palm = PalmDistance(run, run.state);
      if (palm <= options_.proximity_m && !run.out.proximity_fired) {
        run.out.proximity_fired = true;
        run.out.palm_distance_m = palm;  // when the sensor fired
      }
      return palm <= kTouch * options_.contact_tolerance_m;
    };
    const int ramp = static_cast<int>(std::ceil(options_.max_approach_m / step_m));
    if (!MoveHand(&run, options_.max_approach_m * axis_W, ramp, kNoFinger, palm_contact)) {
      return finish("stopped during the final approach");
    }
  }
  run.out.approach_m = (run.state.X_WB(s.hand).translation() - p_palm_before).norm();
  const double palm_contact = PalmDistance(run, run.state);
  if (!run.out.proximity_fired) {
    run.out.palm_distance_m = palm_contact;
    return finish("the palm proximity sensor did not see the object" +
                  (std::isfinite(palm_contact) ? ": the palm stopped " + Mm(palm_contact) + " from it"
                                               : std::string(": nothing in front of the palm")) +
                  " after a final approach of " + Mm(run.out.approach_m));
  }

  // 2b. Centre the object on the palm: the palm feels where it touches (the nearest point on its
  // face) and slides along its finger axis x until that point is at the palm's centre, so that
  // fingers and thumb, which close from opposite edges, meet around it.
  if (options_.centre_on_palm && position_row_ >= 0 && palm_contact <= options_.contact_tolerance_m) {
    const Eigen::Isometry3d& X_WP = run.state.X_WB(s.hand);
    const double offset_m = (X_WP.inverse() * PalmNearest(run, run.state, false).p_A_W).x();
    Rest(&run);  // from where the approach stopped
    const int ramp = static_cast<int>(std::ceil(std::abs(offset_m) / step_m));
    if (!MoveHand(&run, offset_m * X_WP.linear().col(0), ramp, kNoFinger, nullptr)) {
      return finish("stopped while centring the object on the palm");
    }
    run.out.centred_m = offset_m;
    // The slide may have left the palm off the object (where it bends): on along the approach
    // axis until it touches again.
    auto touching = [&] { return PalmDistance(run, run.state) <= kTouch * options_.contact_tolerance_m; };
    if (!touching()) {
      Rest(&run);
      const Eigen::Vector3d axis_W = run.state.X_WB(s.hand).linear().col(2);
      const int approach = static_cast<int>(std::ceil(options_.max_approach_m / step_m));
      if (!MoveHand(&run, options_.max_approach_m * axis_W, approach, kNoFinger, touching)) {
        return finish("stopped during the approach after centring");
      }
    }
  }

  // 3. Close the coupled fingers until a segment touches: the next angle would make one
  // penetrate beyond the tolerance, or the limit (as the grasp sampler does). The arm holds its
  // joints: the controller's null-space motion would otherwise go on turning the hand about its
  // grasp axis, which the 5-D hand task leaves free (measured at the basket's left placement:
  // 0.08 rad while the fingers closed), away from the palm pose the planner's check closed at.
  run.grasping = true;
  Rest(&run);
  double finger = run.q[finger_dof_];
  const double upper = m.dof(finger_dof_).upper;
  const double finger_step = options_.finger_speed_rad_s * run.dt;
  auto penetrates = [&](double angle) {
    Eigen::VectorXd q_try = run.q;
    q_try[finger_dof_] = angle;
    run.probe.Update(q_try);
    return DeepestFinger(run.probe) < -options_.max_penetration_m;
  };
  for (bool touching = false; !touching && finger < upper;) {
    double next = std::min(upper, finger + finger_step);
    if (penetrates(next)) {
      // The segments touch within this step: the largest angle short of the tolerance.
      touching = true;
      double lo = finger, hi = next;
      for (int i = 0; i < 12; ++i) (penetrates(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
      next = lo;
    }
    finger = next;
    if (!CloseFingers(&run, finger)) return finish("stopped while closing the hand");
  }
  run.out.finger_rad = finger;

  // 4. The contacts (hand segments within the tolerance of the object) and their force closure,
  // in the object's frame O. The hand's coupling is adaptive (as the grasp sampler models it):
  // a finger the coupled closing left short of the object closes on by itself until it
  // touches, so each finger's contacts are those at its own angle. (The model has one finger
  // coordinate: the state keeps the coupled angle.)
  const Eigen::Isometry3d X_OW = run.state.X_WB(s.object).inverse();
  std::vector<planning::GraspContact> contacts;
  auto collect = [&](const models::KinematicState& at, int finger_group) {
    for (int i = 0; i < grasp_collision_->num_pairs(); ++i) {
      if (grasp_pair_finger_[static_cast<size_t>(i)] != finger_group) continue;
      const models::PairDistance pd = grasp_collision_->ComputeDistance(at, i);
      if (pd.distance_m > options_.contact_tolerance_m) continue;
      planning::GraspContact c;
      c.p_OC = X_OW * pd.p_B_W;
      c.n_O = -(X_OW.linear() * pd.n_W).normalized();  // n_W points from the object to the hand
      c.penetration_m = std::max(0.0, -pd.distance_m);
      contacts.push_back(c);
      run.out.contact_pairs.push_back(grasp_collision_->pair(i).name);
    }
  };
  collect(run.state, -1);  // the palm
  for (int g = 0; g < num_fingers_; ++g) {
    auto finger_penetrates = [&](double angle) {
      Eigen::VectorXd q_try = run.q;
      q_try[finger_dof_] = angle;
      run.probe.Update(q_try);
      double d = kInf;
      for (int i = 0; i < grasp_collision_->num_pairs(); ++i) {
        if (grasp_pair_finger_[static_cast<size_t>(i)] != g) continue;
        d = std::min(d, grasp_collision_->ComputeDistance(run.probe, i).distance_m);
      }
      return d < -options_.max_penetration_m;
    };
    double angle = finger;
    while (angle < upper) {
      const double next = std::min(upper, angle + finger_step);
      if (finger_penetrates(next)) {
        double lo = angle, hi = next;
        for (int i = 0; i < 12; ++i) (finger_penetrates(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
        angle = lo;
        break;
      }
      angle = next;
    }
    Eigen::VectorXd q_finger = run.q;
    q_finger[finger_dof_] = angle;
    run.probe.Update(q_finger);
    collect(run.probe, g);
  }
  run.out.contacts = static_cast<int>(contacts.size());
  const planning::GraspQuality quality = planning::EvaluateGraspQuality(contacts, options_.quality);
  run.out.force_closure = quality.force_closure();
  run.out.epsilon = quality.force_closure() ? quality.epsilon : 0.0;
  if (!run.out.force_closure) {
    // Which segments touched which bar, e.g. "r_hand/handle_right ×2".
    std::map<std::string, int> touching;
    for (const std::string& pair : run.out.contact_pairs) ++touching[pair];
    std::string list;
    for (const auto& [pair, count] : touching) {
      list += (list.empty() ? "" : ", ") + pair + (count > 1 ? " ×" + std::to_string(count) : "");
    }
    return finish("the hand closed at " + std::to_string(finger) + " rad with " +
                  std::to_string(contacts.size()) + " contacts (" + list + ") but no force closure (" +
                  planning::ToString(quality.status) + "): not lifted");
  }

  // 5. Lift: the hand's attractor raised by lift_m (world +z), the object attached to it.
  run.attached = true;
  const Eigen::Vector3d p_palm_grasp = run.state.X_WB(s.hand).translation();
  if (position_row_ >= 0 && options_.lift_m > 0.0) {
    const int ramp = static_cast<int>(std::lround(options_.lift_duration_s / run.dt));
    if (!MoveHand(&run, Eigen::Vector3d(0.0, 0.0, options_.lift_m), ramp, finger, nullptr)) {
      return finish("stopped during the lift");
    }
  }
  run.out.lifted_m = run.state.X_WB(s.hand).translation().z() - p_palm_grasp.z();
  // Lifted by most of lift_m; with no lift asked for (lift_m 0), the closure alone.
  run.out.grasped = options_.lift_m > 0.0 ? run.out.lifted_m >= 0.8 * options_.lift_m : true;
  const bool clean = run.out.max_penetration_m <= options_.max_penetration_m;
  run.out.success = run.out.grasped && clean;
  std::ostringstream why;
  why << (run.out.success ? (options_.lift_m > 0.0 ? "grasped and lifted" : "grasped (no lift asked for)") : "failed")
      << ": the sensor fired with the palm "
      << Mm(run.out.palm_distance_m) << " from the object, palm contact after a final approach of "
      << Mm(run.out.approach_m) << ", fingers at "
      << finger << " rad, " << contacts.size() << " contacts, force closure ε " << run.out.epsilon;
  if (options_.lift_m > 0.0) why << ", lifted " << Mm(run.out.lifted_m);
  if (!clean) why << "; penetration " << Mm(run.out.max_penetration_m) << " beyond the tolerance";
  if (!run.out.grasped) why << "; the lift fell short of " << Mm(options_.lift_m);
  return finish(why.str());
}

}  // namespace fg::robot_sim
