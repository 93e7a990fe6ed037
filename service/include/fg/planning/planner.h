#pragma once
/// @file
/// The planner: optimizes the attractor sequence of a planning problem by gradient descent
/// through the whole rollout (paper §III-A), from a linear initialization (§III-B).

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fg/models/collision.h"
#include "fg/models/scenario.h"
#include "fg/planning/rollout.h"

namespace fg::planning {

enum class OptimizerType { kRprop, kLbfgs };
const char* ToString(OptimizerType type);

struct CostWeights {
  double target = 1e4;          ///< final task-state distance [1/m²], ≥ 0
  double collision = 1e3;       ///< collision / proximity penalty [1/m²], ≥ 0
  double joint_limits = 1000.0;  ///< joint-limit proximity, ≥ 0
  double length = 0.1;          ///< joint-space trajectory length, ≥ 0
  double final_velocity = 1.0;  ///< velocity at the end [s²], ≥ 0
  /// The joint-space path beyond the straight line from start to end [1/rad], ≥ 0
  /// (DetourCost). 10: on the evaluation's 21 scenes the paths 31 % shorter in all than
  /// without (the basket's 4.45 / 5.05 / 5.56 → 2.93 / 3.72 / 2.59 rad), every final grasp
  /// still holding, the total time the same (docs/results.md).
  double detour = 10.0;
};

struct PlannerOptions {
  AttractorOptions attractor;
  ControllerOptions controller;
  CostWeights weights;
  double joint_limit_margin = 0.05;  ///< fraction of each range that counts as "near", (0, 0.5)
  /// L-BFGS by default: on the paper scenario it reached a lower cost in fewer iterations than
  /// iRprop+ (planning_bench BM_PlanPaperBasket; the numbers in issue 3's note).
  OptimizerType optimizer = OptimizerType::kLbfgs;
  GradientMode gradient = GradientMode::kExact;
  int max_iterations = 150;        ///< ≥ 1
  /// Stop when the best cost fell by less than this fraction over the last `window`
  /// iterations, or by less than absolute_tolerance (for costs near zero, where a fraction of
  /// them is below anything that changes the motion), ≥ 0.
  double tolerance = 1e-2;
  double absolute_tolerance = 0.1;
  int window = 10;  ///< ≥ 1
  /// The window of the fine stage after a coarse one, which starts near the optimum, ≥ 1.
  /// 5: the paper plan ends at cost 0.488 after 67 iterations (10: 0.470 after 72), every
  /// scene of the tests and the demo grasps as with 10.
  int polish_window = 5;
  /// The gradient of that fine stage: first order, a backward pass a fifth as long; from the
  /// coarse optimum it ends where the exact one does (paper plan: cost 0.4880 vs 0.4881, the
  /// same 67 iterations; planning_bench BM_PlanPaperBasket/1/0/4/0 is the exact polish).
  GradientMode polish_gradient = GradientMode::kFirstOrder;
  double time_budget_s = 10.0;     ///< wall-clock limit; the best so far is returned, > 0
  /// The final weighted target residual that counts as reached [m; 0.1 rad weighs as 1 cm], > 0.
  double target_tolerance = 0.01;
  double rprop_initial_step = 0.005;  ///< RPROP initial step [m or rad], > 0
  /// Coarse-to-fine: the optimization first runs on a rollout at coarse_factor × dt with the
  /// same continuous attractor dynamics (Coarsened(), the null-space gain scaled alike), whose
  /// iterations cost about 1/coarse_factor of a fine one, until it converges or has used half
  /// the iterations; then on the fine rollout from the coarse stage's best attractors. 1: fine
  /// only. A movement with fewer than kMinCoarseSteps coarse steps, or whose gains have no valid
  /// coarse equivalent, is planned fine only. ≥ 1. (5 against 4, on the evaluation's 21 scenes,
  /// evaluation_bench --coarse-factor: 10–15 % less time, every grasp holding, the basket's
  /// paths shorter; 6 and 8 were faster still on some scenes, slower on the basket at left.)
  int coarse_factor = 5;
  /// Where the rollouts evaluate their cost terms (Rollout::set_cost_helper): by default on a
  /// second core beside the dynamics when one is free (not beside another plan of the
  /// process, nor on a machine whose cores are busy). The same plan, to the bit, either way.
  CostHelperUse cost_helper = CostHelperUse::kWhenFree;
  bool IsValid(int num_dofs, std::string* why) const;
};

/// The fewest steps a coarse rollout may have (see PlannerOptions::coarse_factor).
inline constexpr int kMinCoarseSteps = 24;

/// What to plan: a scenario's model, task and collision pairs, a start posture, and an
/// explicit target for chosen task rows (e.g. the hand's pose relative to the basket).
struct PlanningProblem {
  std::shared_ptr<const models::Scenario> scenario;
  Eigen::VectorXd q_start;
  std::vector<int> target_rows;      ///< rows of the scenario's task vector
  Eigen::VectorXd target;            ///< their goal values
  Eigen::VectorXd target_row_weights;  ///< per row (e.g. metres vs radians); empty = 1
  /// Goal of the whole task vector for the linear initialization; empty: the start task
  /// state with the target rows replaced by the target.
  Eigen::VectorXd x_goal;
  /// Optional task state the initialization passes through on its way to x_goal, e.g. a
  /// pregrasp with the hand a few centimetres back from the grasp along its approach, so that
  /// the open hand comes onto the object from the front rather than sideways through it. The
  /// attractors run linearly from the start to it over the first `pregrasp_fraction` of them,
  /// then on to x_goal. Empty: straight to x_goal.
  Eigen::VectorXd x_pregrasp;
  double pregrasp_fraction = 0.75;  ///< (0, 1)
  /// A warm start: the attractors x*_1..x*_K (d × K) the optimization starts from, e.g. an
  /// earlier plan's, instead of the linear initialization; empty: the linear one.
  Eigen::MatrixXd initial_attractors;
  /// Task rows whose attractors the optimizer moves; the others keep their initialization
  /// (held rows such as the feet). Empty: every row.
  std::vector<int> optimized_rows;
  /// Further cost terms (e.g. the task map's proximity and quality, task_map_cost.h), cloned
  /// into each rollout after the built-in ones and reported with them.
  std::vector<std::shared_ptr<const CostTerm>> extra_terms;
};

enum class PlanStatus {
  kSuccess,
  kTimeout,           ///< the time budget ran out; best so far returned
  kNotConverged,      ///< max iterations reached with a remaining violation
  kTargetNotReached,  ///< converged, but the final state misses the target
  kInCollision,       ///< converged, but the motion still penetrates
  kStartInCollision,
  kTargetOutOfReach,
  kInvalidOptions,
  kInvalidInput,
  kCancelled,
};
const char* ToString(PlanStatus status);

struct IterationRecord {
  int iteration = 0;
  double total = 0.0;
  std::vector<double> terms;  ///< in the order of PlanResult::term_names
  double time_ms = 0.0;       ///< since the start of the optimization
  bool coarse = false;        ///< an iteration of the coarse stage (PlannerOptions::coarse_factor)
  /// The motion of this iteration's attractors: its smallest signed distance over the pairs
  /// and steps (pairs farther than their threshold count as the threshold) [m], the weighted
  /// target residual at the end [m], and the largest joint-limit excess along it [rad or m].
  double min_clearance_m = 0.0;
  double target_error = 0.0;
  double limit_excess = 0.0;
  /// Collision-free, the target within PlannerOptions::target_tolerance, limits kept.
  bool feasible = false;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kInvalidInput;
  std::string message;
  int iterations = 0;
  double plan_time_ms = 0.0;
  double cost = 0.0;
  std::vector<std::string> term_names;
  std::vector<double> term_values;
  std::vector<IterationRecord> history;
  Eigen::MatrixXd attractors;     ///< d × K, the optimized x*_1..x*_K
  std::vector<std::string> task_layout;  ///< names of the d task components
  Eigen::MatrixXd q_trajectory;   ///< n × (T+1)
  double dt_s = 0.01;
  double min_clearance_m = 0.0;   ///< minimum signed distance over all pairs and steps
  std::string min_clearance_pair;
  double target_error = 0.0;      ///< weighted norm of the final target residual
  Eigen::VectorXd target_residual;  ///< final task value − target, per target row
  // Timing (means over the run)
  double forward_ms = 0.0;
  double backward_ms = 0.0;
  int forward_passes = 0;
  int backward_passes = 0;
  /// The coarse stage: its iterations (counted in `iterations`) and mean pass times.
  int coarse_iterations = 0;
  double coarse_forward_ms = 0.0;
  double coarse_backward_ms = 0.0;
  int coarse_forward_passes = 0;
  int coarse_backward_passes = 0;
  /// The forward passes (both stages) whose cost terms ran beside the dynamics.
  int cost_helper_passes = 0;
};

/// Cancellation: return true to stop (checked once per iteration).
using CancelCallback = std::function<bool()>;
/// Per-iteration progress (e.g. published over DDS).
using ProgressCallback = std::function<void(const IterationRecord&)>;

/// Plans; never throws for bad input: every problem becomes a status and message.
PlanResult Plan(const PlanningProblem& problem, const PlannerOptions& options,
                const CancelCallback& cancel = nullptr, const ProgressCallback& progress = nullptr);

/// The task rows a plan optimizes by default (PlanningProblem::optimized_rows): every row but
/// the feet's, whose attractors stay at the start (a humanoid keeps standing where it stands).
std::vector<int> StandingRows(const models::Scenario& scenario);

/// Why a motion cannot start at the problem's start posture: its first penetrating pair and
/// by how much ("the start posture penetrates pair …"), or "" if none penetrates. (Plan() and
/// PlanGrasp() answer kStartInCollision with it before anything else.)
std::string StartPenetration(const PlanningProblem& problem);

/// How far back from a grasp along its approach the initialization's pregrasp lies [m].
inline constexpr double kPregraspDistance_m = 0.06;

/// A scenario's reference problem: its reference grasp (models::Scenario::reference_grasp) as an
/// explicit target of the hand task, the hand's grasp centre there and the palm's grasp axis
/// along its axis, the roll about the axis free. For paper-basket: the top bar at its centre,
/// the axis along the bar.
PlanningProblem MakeHandleTargetProblem(std::shared_ptr<const models::Scenario> scenario);

}  // namespace fg::planning
