// Evaluation against a sampling-based pipeline (issue 7), side by side in one process, on the
// paper's three basket placements (near, far, left) and on the arm7 scenes (mug, box, cylinder
// at near, far, left, each with and without an obstacle wall between hand and object; ours and
// the baseline's one group, every arm joint, there):
//
//  - BM_Ours: the full pipeline, PlanGrasp (end-state comfort over the task map's clusters, then
//    the attractor optimization with the map's proximity and quality costs), the map built once
//    and cached in the task-map store ($FLUENTGRASP_TASKMAP_DIR); BM_OursShort stops the
//    optimization at 40 iterations, BM_OursOneCore runs on one thread (the baseline does; the
//    others use both cores for the comfort candidates and the cost terms),
//    BM_OursAllClusters optimizes from every reachable cluster.
//  - BM_Baseline: what a user of a MoveIt-style pipeline would do with the same map: the map's
//    grasps ordered by quality (force closure first), each solved by inverse kinematics (our
//    controller's, EvaluateEndStateComfort, to the grasp's 5-D hand task value), the first one
//    whose goal posture is reachable and collision-free planned to with OMPL's RRTConnect in
//    joint space, the path simplified by og::PathSimplifier and timed over the same 3 s at 10 ms.
//    Two planning groups: "arm" (the right arm's joints, everything else held at the start
//    posture, the IK on the hand task alone) and "body" (every DoF the controller moves; the
//    IK keeps the feet, the centre of gravity and the gaze as our controller does, but the path
//    between start and goal does not: the feet may drift along it, see foot_drift_m), and
//    "body-pose" (the body's DoFs, the IK to the grasp's full palm pose: the 5-D value and the
//    palm's orientation in the object frame, so the roll about the grasp axis is the sampled one).
//    Run i of a baseline benchmark seeds OMPL with --seed + i.
//    --length-weight=W sets our path-length term's weight (default: the planner's, 0.1);
//    --detour-weight=W our detour term's weight (default: the planner's);
//    --coarse-factor=N our coarse stage's step factor (default: the planner's, 5);
//    --threads=N our threads (TaskMapPlanOptions::threads; default 0, every core);
//    --optimizer=rprop|lbfgs our optimizer (default: the planner's, L-BFGS).
//
// Per run: success, planning time, joint-space path length Σ‖q_{t+1} − q_t‖ over the moved DoFs
// (fingers excluded), peak jerk max_t ‖Δ³q_t‖ / dt³, minimum signed distance over the
// scenario's collision pairs along the sampled trajectory, the force closure (quality) of the
// map's grasp nearest the final pose, and the grasp check at the final posture (the hand closed
// there as the executing robot closes it, PlanGrasp's check, not timed). Counters per benchmark aggregate the runs; every run, plus the data of the
// figures (cost terms along a trajectory, quality over a hand rotation, a top view), goes to one
// JSON file.
//
//   FLUENTGRASP_TASKMAP_DIR=/tmp/maps build/bench/evaluation_bench --runs=10 --seed=1
//       --results=evaluation_results.json --benchmark_out=evaluation_bench.json
//       --benchmark_out_format=json       (one command line)

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "fg/models/kinematics.h"
#include "fg/models/scenario.h"
#include "fg/planning/comfort.h"
#include "fg/planning/grasp_planner.h"
#include "fg/planning/grasp_sampler.h"
#include "fg/planning/task_map_builder.h"
#include "fg/planning/task_map_cost.h"

namespace {

using namespace fg;
namespace ob = ompl::base;
namespace og = ompl::geometric;

const std::vector<std::string> kPlacements = {"near", "far", "left"};
const char kBasket[] = "paper-basket";
const std::vector<std::string> kArm7Scenarios = {"arm7-mug", "arm7-box", "arm7-cylinder"};
// The baseline's planning group and IK goal: the right arm to the grasp's 5-D hand task value;
// every moved DoF to it; every moved DoF to the grasp's full palm pose (the 5-D value and the
// palm's orientation relative to the object: the roll the 5-D task leaves free fixed as sampled).
enum class Group { kArm = 0, kBody = 1, kPose = 2 };
const char* ToString(Group g) { return g == Group::kArm ? "arm" : g == Group::kBody ? "body" : "body-pose"; }

// Command-line settings (parsed in main before Google Benchmark sees the arguments).
struct Settings {
  int runs = 10;                            // runs per benchmark, ≥ 1
  std::string results = "evaluation_results.json";
  unsigned seed = 1;                        // run i of a baseline benchmark uses seed + i, > 0
  double rrt_time_s = 10.0;                 // RRTConnect's budget per run [s]
  double budget_s = 10.0;                   // the baseline's whole budget per run (IK + RRT) [s]
  double margin_m = 0.0;                    // a state is valid if every pair is ≥ −margin apart
  double resolution_rad = 0.01;             // motion-check step in joint space [rad]
  double duration_s = 3.0;                  // the timed path: same as our 3 s
  double dt_s = 0.01;                       // and 10 ms
  int short_iterations = 40;                // BM_OursShort: our planner stopped early; 0: not run
  int arm7_runs = -1;                       // runs per arm7 scene and pipeline; < 0: as runs; 0: none
  double length_weight = -1.0;              // ours: the path-length term's weight; < 0: the default
  double detour_weight = -1.0;              // ours: the detour term's weight; < 0: the default
  std::string optimizer;                    // ours: "lbfgs" or "rprop"; empty: the planner's default
  int threads = 0;                          // ours: TaskMapPlanOptions::threads (0: every core)
  int coarse_factor = 0;                    // ours: PlannerOptions::coarse_factor; 0: the default
};
Settings& Config() {
  static Settings s;
  return s;
}

double MsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// ---------------------------------------------------------------------------------------------
// The problems: a scenario at a placement, and its object's task map (built with its hand).

struct Fixture {
  std::string scenario_name;
  std::string placement;
  std::shared_ptr<const models::Scenario> scenario;
  std::shared_ptr<const models::Scenario> arm_scenario;  // same robot, the hand task alone
  // The scenario's task and the palm's orientation relative to the object (3 rows after it).
  std::shared_ptr<const models::Scenario> pose_scenario;
  std::vector<int> arm_dofs;    // the right arm: the moved DoFs on the hand's chain, base excluded
  std::vector<int> body_dofs;   // every DoF the controller moves (inverse weight > 0)
  Eigen::Vector3d point_H = Eigen::Vector3d::Zero();  // the hand task's point (grasp centre)
};

// The map of a scenario's object with the scenario's hand, built once per process (and kept in
// the task-map store across processes).
std::shared_ptr<const planning::TaskMap> ObjectMap(const models::Scenario& s,
                                                   planning::TaskMapLookup* lookup_out = nullptr) {
  struct Entry {
    std::shared_ptr<const planning::TaskMap> map;
    planning::TaskMapLookup lookup;
  };
  static std::map<std::string, Entry> maps;
  const std::string object = s.model.body(s.object).name;
  const planning::HandSpec hand = planning::ScenarioHandSpec(s);
  const std::string key = object + "/" + hand.name;
  auto it = maps.find(key);
  if (it == maps.end()) {
    const planning::TaskMapStore store(planning::DefaultTaskMapDirectory());
    const planning::ObjectTaskMapSpec spec = planning::ModelObjectTaskMapSpec(object);
    Entry e;
    const planning::TaskMapBuildOptions options = planning::TaskMapBuildOptionsFor(hand);
    e.map = std::make_shared<const planning::TaskMap>(planning::FindOrBuildTaskMap(
        store, spec.signature, hand.name, [&] { return planning::BuildTaskMap(hand, spec, options); }, &e.lookup,
        &options));
    it = maps.emplace(key, std::move(e)).first;
  }
  if (lookup_out != nullptr) *lookup_out = it->second.lookup;
  return it->second.map;
}

const Fixture& GetFixture(const std::string& scenario_name, const std::string& placement) {
  static std::map<std::string, Fixture> cache;
  const std::string key = scenario_name + "/" + placement;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Fixture f;
  f.scenario_name = scenario_name;
  f.placement = placement;
  auto scenario = std::make_shared<models::Scenario>(models::MakeScenario(scenario_name, placement));
  const models::KinematicModel& m = scenario->model;
  // The hand task's two elements (position relative to the object, grasp axis), alone.
  std::vector<models::TaskElement> hand_elements;
  for (const models::TaskElement& e : scenario->task.elements()) {
    if (e.effector != scenario->hand) continue;
    if (e.type == models::TaskType::kPosition && e.reference == scenario->object) {
      f.point_H = e.point_E;
      hand_elements.push_back(e);
    }
    if (e.type == models::TaskType::kAxisPolar) hand_elements.push_back(e);
  }
  auto arm = std::make_shared<models::Scenario>(*scenario);
  arm->task = models::TaskVector(m, hand_elements);
  // The hand's chain up to the floating base.
  std::vector<bool> on_chain(static_cast<size_t>(m.num_bodies()), false);
  for (int b = scenario->hand; b >= 0; b = m.body(b).parent) on_chain[static_cast<size_t>(b)] = true;
  for (int i = 0; i < m.num_dofs(); ++i) {
    if (!(scenario->inverse_weights[i] > 0.0)) continue;
    f.body_dofs.push_back(i);
    const bool base = m.dof(i).name.rfind("base_", 0) == 0;
    if (on_chain[static_cast<size_t>(m.dof(i).body)] && !base) f.arm_dofs.push_back(i);
  }
  arm->inverse_weights = Eigen::VectorXd::Zero(m.num_dofs());
  for (const int i : f.arm_dofs) arm->inverse_weights[i] = 1.0;
  auto pose = std::make_shared<models::Scenario>(*scenario);
  std::vector<models::TaskElement> pose_elements = scenario->task.elements();
  pose_elements.push_back(models::TaskElement::Orientation("palm_orientation", scenario->hand, scenario->object));
  pose->task = models::TaskVector(m, pose_elements);
  f.scenario = scenario;
  f.arm_scenario = arm;
  f.pose_scenario = pose;
  return cache.emplace(key, std::move(f)).first->second;
}

// ---------------------------------------------------------------------------------------------
// Metrics of a sampled trajectory, the same for both pipelines.

struct PathMetrics {
  double length = 0.0;           // Σ‖q_{t+1} − q_t‖ over the moved DoFs [rad, m for the base]
  double peak_jerk = 0.0;        // max_t ‖Δ³q_t‖ / dt³ over the moved DoFs
  double min_clearance_m = std::numeric_limits<double>::infinity();
  std::string min_clearance_pair;
  double foot_drift_m = 0.0;     // largest displacement of either sole from its start [m]
  Eigen::Vector3d p_W_grasp = Eigen::Vector3d::Zero();  // the grasp centre at the end
};

PathMetrics Measure(const Fixture& f, const Eigen::MatrixXd& q, double dt_s) {
  const models::Scenario& s = *f.scenario;
  const models::KinematicModel& m = s.model;
  PathMetrics out;
  if (q.cols() == 0) return out;
  Eigen::VectorXd mask = Eigen::VectorXd::Zero(m.num_dofs());
  for (const int i : f.body_dofs) mask[i] = 1.0;
  for (Eigen::Index t = 0; t + 1 < q.cols(); ++t) {
    out.length += (q.col(t + 1) - q.col(t)).cwiseProduct(mask).norm();
  }
  for (Eigen::Index t = 0; t + 3 < q.cols(); ++t) {
    const Eigen::VectorXd d3 = q.col(t + 3) - 3.0 * q.col(t + 2) + 3.0 * q.col(t + 1) - q.col(t);
    out.peak_jerk = std::max(out.peak_jerk, d3.cwiseProduct(mask).norm() / (dt_s * dt_s * dt_s));
  }
  models::KinematicState state(m);
  std::vector<models::PairDistance> distances;
  // The humanoid's soles (a robot without feet drifts nowhere).
  const int soles[2] = {m.FindBody("l_sole"), m.FindBody("r_sole")};
  const bool feet = soles[0] > 0 && soles[1] > 0;
  state.Update(q.col(0));
  Eigen::Vector3d p_sole0[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (int k = 0; feet && k < 2; ++k) p_sole0[k] = state.X_WB(soles[k]).translation();
  for (Eigen::Index t = 0; t < q.cols(); ++t) {
    state.Update(q.col(t));
    s.collision->ComputeDistances(state, &distances);
    for (size_t p = 0; p < distances.size(); ++p) {
      if (distances[p].distance_m < out.min_clearance_m) {
        out.min_clearance_m = distances[p].distance_m;
        out.min_clearance_pair = s.pairs[p].name;
      }
    }
    for (int k = 0; feet && k < 2; ++k) {
      out.foot_drift_m = std::max(out.foot_drift_m, (state.X_WB(soles[k]).translation() - p_sole0[k]).norm());
    }
  }
  out.p_W_grasp = state.X_WB(s.hand) * f.point_H;
  return out;
}

// ---------------------------------------------------------------------------------------------
// One run of either pipeline.

struct RunRecord {
  std::string method;     // "ours" or "baseline"
  std::string scenario;
  std::string placement;
  std::string group;      // baseline's planning group; "body" for ours (it moves every DoF)
  int run = 0;
  unsigned seed = 0;      // baseline: OMPL's seed of this run
  bool success = false;
  std::string status;
  double time_ms = 0.0;   // the whole pipeline, from call to trajectory
  double ik_ms = 0.0;     // baseline: the IK over the grasp list; ours: the comfort evaluation
  double rrt_ms = 0.0;    // baseline: RRTConnect
  double simplify_ms = 0.0;
  int grasps_tried = 0;   // baseline: grasps solved by IK until one was accepted
  int grasp_sample = -1;
  int cluster = -1;
  double quality = 0.0;   // the grasp sample's quality: < 0 is force closure
  bool force_closure = false;
  int waypoints = 0;      // baseline: after simplification
  // The grasp check at the final posture (successful runs, not timed): the hand closed there
  // as the executing robot closes it, the same check for both pipelines (ours runs it itself;
  // the baseline's IK reaches the grasp's 5-D hand task, whose roll is free).
  bool checked = false;
  bool check_holds = false;      // force closure by ε ≥ TaskMapPlanOptions::min_grasp_epsilon
  double check_epsilon = 0.0;    // ε of the closed hand's contacts, 0 without force closure
  int check_contacts = 0;
  std::string check_message;
  PathMetrics metrics;
  Eigen::MatrixXd q_trajectory;  // kept for the figures
};

std::vector<RunRecord>& Records() {
  static std::vector<RunRecord> r;
  return r;
}

// Our planner in one of its configurations.
struct OursVariant {
  int max_iterations = 0;     // ≤ 0: the planner's default (150); else a shorter optimization
  bool all_clusters = false;  // optimize from every reachable cluster (on every core), keep the best
  bool one_core = false;      // one thread, as the baseline (TaskMapPlanOptions::threads = 1)
  std::string Name() const {
    std::string name = "ours";
    if (max_iterations > 0) name += "-" + std::to_string(max_iterations) + "it";
    if (all_clusters) name += "-all-clusters";
    if (one_core) name += "-1core";
    return name;
  }
};

RunRecord RunOurs(const Fixture& f, int run, const OursVariant& variant) {
  RunRecord r;
  r.method = variant.Name();
  r.scenario = f.scenario_name;
  r.placement = f.placement;
  r.group = "body";
  r.run = run;
  const auto map = ObjectMap(*f.scenario);
  const auto start = std::chrono::steady_clock::now();
  planning::PlannerOptions options;
  if (Config().length_weight >= 0.0) options.weights.length = Config().length_weight;
  if (Config().detour_weight >= 0.0) options.weights.detour = Config().detour_weight;
  if (Config().coarse_factor > 0) options.coarse_factor = Config().coarse_factor;
  if (Config().optimizer == "rprop") options.optimizer = planning::OptimizerType::kRprop;
  if (Config().optimizer == "lbfgs") options.optimizer = planning::OptimizerType::kLbfgs;
  if (variant.max_iterations > 0) options.max_iterations = variant.max_iterations;
  planning::TaskMapPlanOptions map_options;
  map_options.plan_all_clusters = variant.all_clusters;
  map_options.threads = variant.one_core ? 1 : Config().threads;
  // The map's roll checks are kept with it, as the map itself is (the service does the same).
  static const auto checks = std::make_shared<planning::GraspCheckCache>();
  map_options.check_cache = checks;
  const planning::GraspPlanResult g =
      planning::PlanGrasp(planning::MakeTaskMapProblem(f.scenario), map, map_options, options);
  r.time_ms = MsSince(start);
  r.ik_ms = g.comfort_ms;
  r.success = g.plan.status == planning::PlanStatus::kSuccess;
  r.status = planning::ToString(g.plan.status);
  r.grasp_sample = g.grasp_sample;
  r.cluster = g.cluster;
  r.quality = g.grasp_quality;
  r.force_closure = g.force_closure;
  r.q_trajectory = g.plan.q_trajectory;
  r.metrics = Measure(f, g.plan.q_trajectory, g.plan.dt_s);
  return r;
}

// The path's waypoints (columns, in the group's coordinates) timed by a minimum-jerk scaling
// of its arc length s(τ) = L (10τ³ − 15τ⁴ + 6τ⁵), τ = t / duration, sampled every dt: the
// motion is at rest at both ends and follows the polyline (velocity jumps at its corners).
Eigen::MatrixXd TimePath(const Eigen::MatrixXd& waypoints, double duration_s, double dt_s) {
  const Eigen::Index n = waypoints.cols();
  std::vector<double> s(static_cast<size_t>(n), 0.0);
  for (Eigen::Index i = 1; i < n; ++i) {
    s[static_cast<size_t>(i)] = s[static_cast<size_t>(i - 1)] + (waypoints.col(i) - waypoints.col(i - 1)).norm();
  }
  const double length = s.back();
  const int steps = static_cast<int>(std::lround(duration_s / dt_s));
  Eigen::MatrixXd out(waypoints.rows(), steps + 1);
  Eigen::Index segment = 0;
  for (int t = 0; t <= steps; ++t) {
    const double tau = static_cast<double>(t) / steps;
    const double at = length * tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    while (segment + 2 < n && s[static_cast<size_t>(segment + 1)] < at) ++segment;
    const double ds = s[static_cast<size_t>(segment + 1)] - s[static_cast<size_t>(segment)];
    const double u = n < 2 || ds <= 0.0 ? 0.0 : std::clamp((at - s[static_cast<size_t>(segment)]) / ds, 0.0, 1.0);
    out.col(t) = n < 2 ? waypoints.col(0).eval()
                       : ((1.0 - u) * waypoints.col(segment) + u * waypoints.col(segment + 1)).eval();
  }
  return out;
}

RunRecord RunBaseline(const Fixture& f, Group group, int run) {
  const Settings& cfg = Config();
  RunRecord r;
  r.method = "baseline";
  r.scenario = f.scenario_name;
  r.placement = f.placement;
  r.group = ToString(group);
  r.run = run;
  // Every OMPL generator made from here on (planner, samplers, simplifier) draws its seed from
  // this one, so a run is reproducible on its own. OMPL reports an error when the seed changes
  // after the first generator was made, yet reseeds: silence it.
  r.seed = cfg.seed + static_cast<unsigned>(run);
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(r.seed);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const auto map = ObjectMap(*f.scenario);
  const models::Scenario& s = *f.scenario;
  const models::KinematicModel& m = s.model;
  const auto start = std::chrono::steady_clock::now();
  auto finish = [&](const std::string& status) {
    r.status = status;
    r.time_ms = MsSince(start);
    return r;
  };

  // 1. The grasp list: the map's samples as hand task values, force closure first, best first.
  const auto& ik_scenario = group == Group::kArm ? f.arm_scenario : group == Group::kBody ? f.scenario : f.pose_scenario;
  const Eigen::VectorXd metric = (Eigen::VectorXd(5) << 1.0, 1.0, 1.0, 0.01, 0.01).finished();
  const planning::ScenarioTaskMap features = planning::MakeScenarioTaskMap(*ik_scenario, *map, metric, false);
  // kPose: the palm's roll, pitch, yaw in the object frame as the orientation task computes them.
  const bool full_pose = group == Group::kPose;
  auto palm_rpy = [](const Eigen::Matrix3d& R) {
    return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2))),
                           std::atan2(R(1, 0), R(0, 0)));
  };
  std::vector<int> order(static_cast<size_t>(map->num_samples()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return map->samples()[static_cast<size_t>(a)].quality < map->samples()[static_cast<size_t>(b)].quality;
  });
  // Column of each sample (its first one; later ones are the azimuth's repeats).
  std::vector<int> column(static_cast<size_t>(map->num_samples()), -1);
  for (size_t c = features.source.size(); c-- > 0;) column[static_cast<size_t>(features.source[c])] = static_cast<int>(c);

  // 2. IK to each in turn; the first reachable, collision-free goal posture wins.
  planning::PlanningProblem ik;
  ik.scenario = ik_scenario;
  ik.q_start = s.q_start;
  ik.target_rows = features.features.rows;
  ik.target = Eigen::VectorXd::Zero(5);
  ik.target_row_weights = metric;
  if (full_pose) {
    const int orientation = ik_scenario->task.offset(ik_scenario->task.FindElement("palm_orientation"));
    for (int i = 0; i < 3; ++i) ik.target_rows.push_back(orientation + i);
    ik.target = Eigen::VectorXd::Zero(8);
    ik.target_row_weights = (Eigen::VectorXd(8) << metric, 0.01, 0.01, 0.01).finished();
  }
  planning::PlannerOptions ik_options;
  ik_options.controller.inverse_weights = ik_scenario->inverse_weights;
  Eigen::VectorXd q_goal;
  const auto ik_start = std::chrono::steady_clock::now();
  for (const int sample : order) {
    if (MsSince(start) > cfg.budget_s * 1000.0) break;
    planning::GoalCandidate candidate;
    candidate.name = "grasp " + std::to_string(sample);
    candidate.target = features.features.samples.col(column[static_cast<size_t>(sample)]);
    if (full_pose) {
      candidate.target.conservativeResize(8);
      candidate.target.tail<3>() = palm_rpy(map->samples()[static_cast<size_t>(sample)].q_OH.toRotationMatrix());
    }
    const planning::ComfortResult c = planning::EvaluateEndStateComfort(ik, {candidate}, ik_options).front();
    ++r.grasps_tried;
    if (c.reachable && c.min_clearance_m >= -cfg.margin_m) {
      q_goal = c.q_goal;
      r.grasp_sample = sample;
      break;
    }
  }
  r.ik_ms = MsSince(ik_start);
  if (r.grasp_sample < 0) return finish("no_reachable_grasp");
  const planning::TaskMapSample& grasp = map->samples()[static_cast<size_t>(r.grasp_sample)];
  r.quality = grasp.quality;
  r.force_closure = grasp.quality < 0.0;
  r.cluster = grasp.cluster;

  // 3. RRTConnect in the group's joint space, the other DoFs at the start posture.
  const std::vector<int>& dofs = group == Group::kArm ? f.arm_dofs : f.body_dofs;  // kPose: the body's
  const auto k = static_cast<unsigned>(dofs.size());
  auto space = std::make_shared<ob::RealVectorStateSpace>(k);
  ob::RealVectorBounds bounds(k);
  for (unsigned j = 0; j < k; ++j) {
    const int i = dofs[j];
    if (m.dof(i).limited) {
      bounds.setLow(j, m.lower_limits()[i]);
      bounds.setHigh(j, m.upper_limits()[i]);
    } else {  // the floating base: a box around start and goal
      bounds.setLow(j, std::min(s.q_start[i], q_goal[i]) - 0.2);
      bounds.setHigh(j, std::max(s.q_start[i], q_goal[i]) + 0.2);
    }
  }
  space->setBounds(bounds);
  og::SimpleSetup setup(space);
  models::KinematicState state(m);
  std::vector<models::PairDistance> distances;
  Eigen::VectorXd q = s.q_start;
  setup.setStateValidityChecker([&](const ob::State* x) {
    const double* v = x->as<ob::RealVectorStateSpace::StateType>()->values;
    for (unsigned j = 0; j < k; ++j) q[dofs[j]] = v[j];
    state.Update(q);
    s.collision->ComputeDistances(state, &distances);
    for (const models::PairDistance& d : distances) {
      if (d.distance_m < -cfg.margin_m) return false;
    }
    return true;
  });
  setup.getSpaceInformation()->setStateValidityCheckingResolution(cfg.resolution_rad / space->getMaximumExtent());
  ob::ScopedState<> from(space), to(space);
  for (unsigned j = 0; j < k; ++j) {
    from[j] = s.q_start[dofs[j]];
    to[j] = q_goal[dofs[j]];
  }
  setup.setStartAndGoalStates(from, to);
  setup.setPlanner(std::make_shared<og::RRTConnect>(setup.getSpaceInformation()));
  const auto rrt_start = std::chrono::steady_clock::now();
  const ob::PlannerStatus solved = setup.solve(cfg.rrt_time_s);
  r.rrt_ms = MsSince(rrt_start);
  if (solved != ob::PlannerStatus::EXACT_SOLUTION) return finish(std::string("rrt_") + solved.asString());

  // 4. Shortcutting and simplification, then the 3 s timing.
  const auto simplify_start = std::chrono::steady_clock::now();
  og::PathGeometric path = setup.getSolutionPath();
  og::PathSimplifier simplifier(setup.getSpaceInformation());
  simplifier.simplifyMax(path);
  r.simplify_ms = MsSince(simplify_start);
  r.waypoints = static_cast<int>(path.getStateCount());
  Eigen::MatrixXd waypoints(k, path.getStateCount());
  for (size_t w = 0; w < path.getStateCount(); ++w) {
    const double* v = path.getState(static_cast<unsigned>(w))->as<ob::RealVectorStateSpace::StateType>()->values;
    for (unsigned j = 0; j < k; ++j) waypoints(j, static_cast<Eigen::Index>(w)) = v[j];
  }
  const Eigen::MatrixXd timed = TimePath(waypoints, cfg.duration_s, cfg.dt_s);
  r.q_trajectory = s.q_start.replicate(1, timed.cols());
  for (unsigned j = 0; j < k; ++j) r.q_trajectory.row(dofs[j]) = timed.row(j);
  finish("exact_solution");
  r.metrics = Measure(f, r.q_trajectory, cfg.dt_s);
  // The sampled motion must be as free as the states the planner checked.
  r.success = r.metrics.min_clearance_m >= -cfg.margin_m;
  if (!r.success) r.status = "sampled_path_penetrates";
  return r;
}

// The grasp check of PlanGrasp (TaskMapPlanOptions's grasp_check) on a scenario's object.
const planning::GraspEvaluator& CheckEvaluator(const Fixture& f) {
  static std::map<std::string, std::unique_ptr<planning::GraspEvaluator>> evaluators;
  const models::Scenario& s = *f.scenario;
  std::unique_ptr<planning::GraspEvaluator>& evaluator = evaluators[f.scenario_name];
  if (!evaluator) {
    models::KinematicState start(s.model);
    start.Update(s.q_start);
    evaluator = std::make_unique<planning::GraspEvaluator>(planning::ScenarioHandSpec(s),
                                                           planning::GraspEvaluator::ObjectParts(start, s.object),
                                                           planning::TaskMapPlanOptions().grasp_check);
  }
  return *evaluator;
}

// The grasp check of PlanGrasp (TaskMapPlanOptions's grasp_check and min_grasp_epsilon) at a
// run's final posture.
void CheckFinalGrasp(const Fixture& f, RunRecord* r) {
  if (!r->success || r->q_trajectory.cols() == 0) return;
  const models::Scenario& s = *f.scenario;
  const planning::GraspEvaluator* evaluator = &CheckEvaluator(f);
  const planning::TaskMapPlanOptions map_options;
  models::KinematicState at(s.model);
  at.Update(r->q_trajectory.col(r->q_trajectory.cols() - 1));
  planning::GraspSample grasp;
  const std::string why = evaluator->Evaluate(at.X_WB(s.object).inverse() * at.X_WB(s.hand), &grasp);
  r->checked = true;
  r->check_contacts = why.empty() ? static_cast<int>(grasp.contacts.size()) : 0;
  r->check_epsilon = why.empty() && grasp.quality.force_closure() ? grasp.quality.epsilon : 0.0;
  r->check_holds = r->check_epsilon > 0.0 && r->check_epsilon >= map_options.min_grasp_epsilon;
  r->check_message = why.empty() ? grasp.quality.message : why;
}

// ---------------------------------------------------------------------------------------------
// Benchmarks: one run per iteration, counters over the runs.

double Quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double at = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

void Summarize(benchmark::State& bench, const std::vector<RunRecord>& runs) {
  std::vector<double> times;
  double ok = 0, length = 0, jerk = 0, clearance = 0, quality = 0, closure = 0, tried = 0, holds = 0;
  for (const RunRecord& r : runs) {
    times.push_back(r.time_ms);
    tried += r.grasps_tried;
    if (!r.success) continue;
    ++ok;
    length += r.metrics.length;
    jerk += r.metrics.peak_jerk;
    clearance += r.metrics.min_clearance_m;
    quality += r.quality;
    closure += r.force_closure ? 1.0 : 0.0;
    holds += r.check_holds ? 1.0 : 0.0;
  }
  const double n = std::max(1.0, ok);
  bench.counters["success_rate"] = ok / static_cast<double>(runs.size());
  bench.counters["median_ms"] = Quantile(times, 0.5);
  bench.counters["p95_ms"] = Quantile(times, 0.95);
  bench.counters["path_length"] = length / n;
  bench.counters["peak_jerk"] = jerk / n;
  bench.counters["min_clearance_mm"] = 1000.0 * clearance / n;
  bench.counters["grasp_quality"] = quality / n;
  bench.counters["force_closure_rate"] = closure / n;
  bench.counters["checked_holds_rate"] = holds / n;
  bench.counters["grasps_tried"] = tried / static_cast<double>(runs.size());
}

void BM_Ours(benchmark::State& bench, std::string scenario, std::string placement, OursVariant variant) {
  const Fixture& f = GetFixture(scenario, placement);
  ObjectMap(*f.scenario);
  std::vector<RunRecord> runs;
  for (auto _ : bench) {
    runs.push_back(RunOurs(f, static_cast<int>(runs.size()), variant));
    benchmark::DoNotOptimize(static_cast<const RunRecord&>(runs.back()));
    bench.PauseTiming();
    CheckFinalGrasp(f, &runs.back());
    bench.ResumeTiming();
  }
  Summarize(bench, runs);
  bench.SetLabel(scenario + "/" + placement + "/" + variant.Name());
  for (RunRecord& r : runs) Records().push_back(std::move(r));
}

void BM_Baseline(benchmark::State& bench, std::string scenario, std::string placement, Group group) {
  const Fixture& f = GetFixture(scenario, placement);
  ObjectMap(*f.scenario);
  std::vector<RunRecord> runs;
  for (auto _ : bench) {
    runs.push_back(RunBaseline(f, group, static_cast<int>(runs.size())));
    benchmark::DoNotOptimize(static_cast<const RunRecord&>(runs.back()));
    bench.PauseTiming();
    CheckFinalGrasp(f, &runs.back());
    bench.ResumeTiming();
  }
  Summarize(bench, runs);
  bench.SetLabel(scenario + "/" + placement + "/" + ToString(group));
  for (RunRecord& r : runs) Records().push_back(std::move(r));
}

// ---------------------------------------------------------------------------------------------
// Figure data.

nlohmann::json Vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

// The hand task's 5-D value at a hand pose in the object frame (as grasp_planner.cc maps a map
// sample): the grasp centre in O, the grasp axis's polar angles in the axis element's frame.
struct HandFeature {
  Eigen::Vector3d point_H, axis_H;
  Eigen::Matrix3d R_FO;
  Eigen::VectorXd operator()(const Eigen::Isometry3d& X_OH) const {
    const Eigen::Vector3d a_F = R_FO * (X_OH.linear() * axis_H);
    Eigen::VectorXd f(5);
    f.head<3>() = X_OH * point_H;
    f[3] = std::atan2(a_F.y(), a_F.x());
    f[4] = std::atan2(a_F.head<2>().norm(), a_F.z());
    return f;
  }
};

HandFeature MakeHandFeature(const models::Scenario& s) {
  HandFeature h;
  models::KinematicState state(s.model);
  state.Update(s.q_start);
  for (const models::TaskElement& e : s.task.elements()) {
    if (e.effector != s.hand) continue;
    if (e.type == models::TaskType::kPosition && e.reference == s.object) h.point_H = e.point_E;
    if (e.type == models::TaskType::kAxisPolar) {
      h.axis_H = e.axis_E.normalized();
      h.R_FO = state.X_WB(e.reference).linear().transpose() * state.X_WB(s.object).linear();
    }
  }
  return h;
}

// Proximity (18, unweighted: the squared W_map distance to the nearest force-closure grasp)
// and quality (20, unweighted) of the hand pose at every step of a trajectory.
struct MapCosts {
  std::shared_ptr<const planning::TaskMapIndex> closure, all;
  std::vector<int> all_source;
  double sigma = planning::TaskMapPlanOptions{}.kernel_width;
  std::vector<int> rows;
  int num_dofs = 0;
  double Proximity(const Eigen::VectorXd& f) const {
    double d2 = 0.0;
    closure->Nearest(f, &d2);
    return d2;
  }
  double Quality(const Eigen::VectorXd& x_task) const {
    planning::TaskMapQualityCost q(all, sigma, 1.0);
    planning::StepContext ctx;
    ctx.t = ctx.num_steps = 1;
    ctx.x = &x_task;
    ctx.need_gradient = false;
    Eigen::VectorXd unused = Eigen::VectorXd::Zero(num_dofs);
    return q.StepCost(ctx, unused);
  }
};

MapCosts MakeMapCosts(const models::Scenario& s, const planning::TaskMap& map) {
  const Eigen::VectorXd metric = (Eigen::VectorXd(5) << 1.0, 1.0, 1.0, 0.01, 0.01).finished();
  const planning::ScenarioTaskMap closure = planning::MakeScenarioTaskMap(s, map, metric, true);
  const planning::ScenarioTaskMap all = planning::MakeScenarioTaskMap(s, map, metric, false);
  MapCosts c;
  c.closure = std::make_shared<const planning::TaskMapIndex>(closure.features);
  c.all = std::make_shared<const planning::TaskMapIndex>(all.features);
  c.all_source = all.source;
  c.rows = all.features.rows;
  c.num_dofs = s.model.num_dofs();
  return c;
}

nlohmann::json AlongTrajectory(const Fixture& f, const MapCosts& costs, const Eigen::MatrixXd& q, double dt_s) {
  const models::Scenario& s = *f.scenario;
  models::KinematicState state(s.model);
  Eigen::VectorXd x(s.task.dim());
  nlohmann::json t_s = nlohmann::json::array(), prox = nlohmann::json::array(), qual = nlohmann::json::array(),
                 xy = nlohmann::json::array();
  for (Eigen::Index t = 0; t < q.cols(); ++t) {
    state.Update(q.col(t));
    s.task.Evaluate(state, x, nullptr);
    Eigen::VectorXd feature(5);
    for (int i = 0; i < 5; ++i) feature[i] = x[costs.rows[static_cast<size_t>(i)]];
    t_s.push_back(static_cast<double>(t) * dt_s);
    prox.push_back(costs.Proximity(feature));
    qual.push_back(costs.Quality(x));
    const Eigen::Vector3d p_W = state.X_WB(s.hand) * f.point_H;
    xy.push_back({p_W.x(), p_W.y(), p_W.z()});
  }
  return {{"t_s", t_s}, {"proximity", prox}, {"quality_cost", qual}, {"p_W_grasp", xy}};
}

// Quality over a rotation of the hand about its approach axis (+z of the palm) at a grasp of
// the map: "raw" is the quality of the map sample nearest to the rotated pose (the map's own,
// unsmoothed values), "smoothed" the Gaussian mixture (20) there, as the optimizer sees it, and
// "regrasp" (every kRegraspEvery-th angle) the quality of the grasp the hand makes when it
// closes at the rotated pose (the grasp check; null where it makes none).
constexpr int kRegraspEvery = 3;
nlohmann::json OverRotation(const models::Scenario& s, const planning::TaskMap& map, const MapCosts& costs,
                            int sample, const planning::GraspEvaluator& evaluator) {
  const HandFeature feature = MakeHandFeature(s);
  const Eigen::Isometry3d X_OH = map.samples()[static_cast<size_t>(sample)].X_OH();
  nlohmann::json angle = nlohmann::json::array(), raw = nlohmann::json::array(), smooth = nlohmann::json::array(),
                 dist = nlohmann::json::array(), regrasp_angle = nlohmann::json::array(),
                 regrasp = nlohmann::json::array();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(s.task.dim());
  for (int i = 0; i <= 360; ++i) {
    const double a = -M_PI + 2.0 * M_PI * i / 360.0;
    const Eigen::Isometry3d X = X_OH * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ());
    const Eigen::VectorXd f = feature(X);
    for (int r = 0; r < 5; ++r) x[costs.rows[static_cast<size_t>(r)]] = f[r];
    double d2 = 0.0;
    const int c = costs.all->Nearest(f, &d2);
    angle.push_back(a);
    raw.push_back(map.samples()[static_cast<size_t>(costs.all_source[static_cast<size_t>(c)])].quality);
    smooth.push_back(costs.Quality(x));
    dist.push_back(std::sqrt(d2));
    if (i % kRegraspEvery == 0) {
      planning::GraspSample grasp;
      regrasp_angle.push_back(a);
      if (evaluator.Evaluate(X, &grasp).empty()) {
        regrasp.push_back(grasp.quality.quality);
      } else {
        regrasp.push_back(nullptr);
      }
    }
  }
  return {{"sample", sample},         {"angle_rad", angle},         {"raw_quality", raw},
          {"smoothed_quality", smooth}, {"nearest_distance", dist}, {"regrasp_angle_rad", regrasp_angle},
          {"regrasp_quality", regrasp}};
}

// The scene from above: every collision shape of the table and the basket, and the soles, in
// the world at the start posture.
nlohmann::json Scene(const models::Scenario& s) {
  models::KinematicState state(s.model);
  state.Update(s.q_start);
  nlohmann::json shapes = nlohmann::json::array();
  for (int b = 0; b < s.model.num_bodies(); ++b) {
    const models::Body& body = s.model.body(b);
    for (const models::Shape& shape : body.collision) {
      const Eigen::Isometry3d X_WS = state.X_WB(b) * shape.X_BS;
      nlohmann::json j = {{"body", body.name},
                          {"type", models::ToString(shape.type)},
                          {"p_W", Vec(X_WS.translation())},
                          {"R_W", {Vec(X_WS.linear().col(0)), Vec(X_WS.linear().col(1)), Vec(X_WS.linear().col(2))}},
                          {"radius", shape.radius},
                          {"length", shape.length},
                          {"box_size", Vec(shape.box_size)}};
      shapes.push_back(j);
    }
  }
  nlohmann::json soles = nlohmann::json::array();
  for (const char* sole : {"l_sole", "r_sole"}) {
    const int b = s.model.FindBody(sole);
    if (b > 0) soles.push_back(Vec(state.X_WB(b).translation()));
  }
  return {{"shapes", shapes}, {"p_W_object", Vec(state.X_WB(s.object).translation())}, {"p_W_soles", soles}};
}

nlohmann::json RecordJson(const RunRecord& r) {
  return {{"method", r.method},
          {"scenario", r.scenario},
          {"placement", r.placement},
          {"group", r.group},
          {"run", r.run},
          {"seed", r.seed},
          {"success", r.success},
          {"status", r.status},
          {"time_ms", r.time_ms},
          {"ik_ms", r.ik_ms},
          {"rrt_ms", r.rrt_ms},
          {"simplify_ms", r.simplify_ms},
          {"grasps_tried", r.grasps_tried},
          {"grasp_sample", r.grasp_sample},
          {"cluster", r.cluster},
          {"quality", r.quality},
          {"force_closure", r.force_closure},
          {"checked", r.checked},
          {"check_holds", r.check_holds},
          {"check_epsilon", r.check_epsilon},
          {"check_contacts", r.check_contacts},
          {"check_message", r.check_message},
          {"waypoints", r.waypoints},
          {"path_length", r.metrics.length},
          {"peak_jerk", r.metrics.peak_jerk},
          {"min_clearance_m", std::isfinite(r.metrics.min_clearance_m) ? r.metrics.min_clearance_m : 0.0},
          {"min_clearance_pair", r.metrics.min_clearance_pair},
          {"foot_drift_m", r.metrics.foot_drift_m},
          {"p_W_grasp", Vec(r.metrics.p_W_grasp)}};
}

void WriteResults(const std::string& path) {
  const Settings& cfg = Config();
  planning::TaskMapLookup lookup;
  const auto map = ObjectMap(*GetFixture(kBasket, "near").scenario, &lookup);
  nlohmann::json out;
  out["settings"] = {{"runs", cfg.runs},
                     {"short_iterations", cfg.short_iterations},
                     {"first_seed", cfg.seed},
                     {"rrt_time_s", cfg.rrt_time_s},
                     {"budget_s", cfg.budget_s},
                     {"margin_m", cfg.margin_m},
                     {"resolution_rad", cfg.resolution_rad},
                     {"duration_s", cfg.duration_s},
                     {"dt_s", cfg.dt_s}};
  out["taskmap"] = {{"signature", map->object_signature()}, {"samples", map->num_samples()},
                    {"clusters", map->num_clusters()}, {"cache_hit", lookup.cache_hit},
                    {"build_time_ms", lookup.build_time_ms}};
  nlohmann::json runs = nlohmann::json::array();
  for (const RunRecord& r : Records()) runs.push_back(RecordJson(r));
  out["runs"] = runs;
  // The arm7 maps (one per object, the arm7 hand).
  nlohmann::json arm7_maps = nlohmann::json::object();
  if (cfg.arm7_runs != 0) {
    for (const std::string& name : kArm7Scenarios) {
      planning::TaskMapLookup l;
      const auto m = ObjectMap(*GetFixture(name, "near").scenario, &l);
      arm7_maps[name] = {{"signature", m->object_signature()}, {"samples", m->num_samples()},
                         {"clusters", m->num_clusters()}, {"cache_hit", l.cache_hit},
                         {"build_time_ms", l.build_time_ms}};
    }
  }
  out["arm7_taskmaps"] = arm7_maps;
  // Per basket placement: the scene, and for the first successful run of each method and group
  // the costs along its trajectory; the quality over a hand rotation at our grasp.
  nlohmann::json figures = nlohmann::json::object();
  for (const std::string& placement : kPlacements) {
    const Fixture& f = GetFixture(kBasket, placement);
    const MapCosts costs = MakeMapCosts(*f.scenario, *map);
    nlohmann::json fig = {{"scene", Scene(*f.scenario)}};
    nlohmann::json trajectories = nlohmann::json::object();
    for (const RunRecord& r : Records()) {
      const std::string key = r.method + "/" + r.group;
      if (r.scenario != kBasket || r.placement != placement || r.q_trajectory.cols() == 0 ||
          trajectories.contains(key)) {
        continue;
      }
      if (r.method != "ours" && r.method != "baseline") continue;
      nlohmann::json j = AlongTrajectory(f, costs, r.q_trajectory, cfg.dt_s);
      j["success"] = r.success;
      j["grasp_sample"] = r.grasp_sample;
      j["grasp_quality"] = r.quality;
      j["foot_drift_m"] = r.metrics.foot_drift_m;
      trajectories[key] = j;
      if (r.method == "ours" && r.grasp_sample >= 0) {
        fig["rotation"] = OverRotation(*f.scenario, *map, costs, r.grasp_sample, CheckEvaluator(f));
      }
    }
    fig["trajectories"] = trajectories;
    figures[placement] = fig;
  }
  out["figures"] = figures;
  std::ofstream file(path);
  file << out.dump(1) << "\n";
  std::cerr << "evaluation results: " << Records().size() << " runs written to " << path << "\n";
}

bool TakeFlag(const char* arg, const char* name, std::string* value) {
  const size_t n = std::strlen(name);
  if (std::strncmp(arg, name, n) != 0 || arg[n] != '=') return false;
  *value = arg + n + 1;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  // Our flags first; the rest is Google Benchmark's.
  Settings& cfg = Config();
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    std::string v;
    if (TakeFlag(argv[i], "--runs", &v)) {
      cfg.runs = std::max(1, std::atoi(v.c_str()));
    } else if (TakeFlag(argv[i], "--results", &v)) {
      cfg.results = v;
    } else if (TakeFlag(argv[i], "--seed", &v)) {
      cfg.seed = static_cast<unsigned>(std::strtoul(v.c_str(), nullptr, 10));
    } else if (TakeFlag(argv[i], "--rrt-time", &v)) {
      cfg.rrt_time_s = std::atof(v.c_str());
    } else if (TakeFlag(argv[i], "--budget", &v)) {
      cfg.budget_s = std::atof(v.c_str());
    } else if (TakeFlag(argv[i], "--short-iterations", &v)) {
      cfg.short_iterations = std::atoi(v.c_str());
    } else if (TakeFlag(argv[i], "--margin", &v)) {
      cfg.margin_m = std::atof(v.c_str());
    } else if (TakeFlag(argv[i], "--threads", &v)) {
      cfg.threads = std::max(0, std::atoi(v.c_str()));
    } else if (TakeFlag(argv[i], "--coarse-factor", &v)) {
      cfg.coarse_factor = std::max(0, std::atoi(v.c_str()));
    } else if (TakeFlag(argv[i], "--length-weight", &v)) {
      cfg.length_weight = std::atof(v.c_str());
    } else if (TakeFlag(argv[i], "--detour-weight", &v)) {
      cfg.detour_weight = std::atof(v.c_str());
    } else if (TakeFlag(argv[i], "--optimizer", &v)) {
      if (v != "rprop" && v != "lbfgs") {
        std::fprintf(stderr, "evaluation_bench: --optimizer must be rprop or lbfgs, got '%s'\n", v.c_str());
        return 2;
      }
      cfg.optimizer = v;
    } else if (TakeFlag(argv[i], "--arm7-runs", &v)) {
      cfg.arm7_runs = std::atoi(v.c_str());
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (cfg.seed == 0) cfg.seed = 1;  // OMPL takes no seed 0
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  for (const std::string& p : kPlacements) {
    benchmark::RegisterBenchmark(("BM_Ours/" + p).c_str(), BM_Ours, kBasket, p, OursVariant{})
        ->Iterations(cfg.runs)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    if (cfg.short_iterations > 0) {
      benchmark::RegisterBenchmark(("BM_OursShort/" + p).c_str(), BM_Ours, kBasket, p,
                                   OursVariant{cfg.short_iterations, false})
          ->Iterations(cfg.runs)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
    benchmark::RegisterBenchmark(("BM_OursOneCore/" + p).c_str(), BM_Ours, kBasket, p, OursVariant{0, false, true})
        ->Iterations(cfg.runs)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("BM_OursAllClusters/" + p).c_str(), BM_Ours, kBasket, p, OursVariant{0, true})
        ->Iterations(cfg.runs)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    for (const Group g : {Group::kArm, Group::kBody, Group::kPose}) {
      benchmark::RegisterBenchmark(("BM_Baseline/" + p + "/" + ToString(g)).c_str(), BM_Baseline, kBasket, p, g)
          ->Iterations(cfg.runs)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  // The arm7 scenes: ours and the baseline's body group (for a fixed-base arm every moved joint
  // is on the hand's chain, so "arm" and "body" are the same group).
  const int arm7_runs = cfg.arm7_runs < 0 ? cfg.runs : cfg.arm7_runs;
  for (const std::string& name : arm7_runs > 0 ? kArm7Scenarios : std::vector<std::string>{}) {
    for (const std::string& p : models::ScenarioPlacements(name)) {
      benchmark::RegisterBenchmark(("BM_Ours/" + name + "/" + p).c_str(), BM_Ours, name, p, OursVariant{})
          ->Iterations(arm7_runs)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
      for (const Group g : {Group::kBody, Group::kPose}) {
        benchmark::RegisterBenchmark(("BM_Baseline/" + name + "/" + p + "/" + ToString(g)).c_str(), BM_Baseline,
                                     name, p, g)
            ->Iterations(arm7_runs)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
      }
    }
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  WriteResults(cfg.results);
  return 0;
}
