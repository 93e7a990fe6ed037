#pragma once
/// @file
/// End-state comfort initialization (paper §III-B): for each candidate goal (e.g. the mean of
/// each task-map cluster), the inverse kinematics to the goal posture, whether it is reachable
/// (the inverse kinematics converges inside the joint limits), its clearance, and its comfort, the squared
/// deviation of the joints from their zero position. The most comfortable reachable goal
/// seeds the linear interpolation of the attractors.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fg/planning/planner.h"

namespace fg::planning {

struct IkOptions {
  int max_iterations = 400;      ///< controller steps, ≥ 1
  double gain = 0.1;             ///< fraction of the remaining task error commanded per step, (0, 1]
  double tolerance = 5e-3;       ///< on the target rows' weighted residual [m, 0.1 rad ≙ 1 cm], > 0
  /// Give up on a goal once, at the rate its residual fell over the last stall_window steps,
  /// it would not reach the tolerance within max_iterations (a residual that stays, as for a
  /// goal beyond the joint limits): an unreachable goal costs tens of steps, not all of them.
  /// The rate of a residual still falling only slows, so a goal it gives up on stays out of
  /// reach. ≥ 0; 0: every goal runs to max_iterations.
  int stall_window = 20;
  int threads = 1;               ///< candidates solved at once, ≥ 0 (0: every core); the results do not depend on it
  bool IsValid(std::string* why) const;
};

/// A goal for the target rows of a planning problem.
struct GoalCandidate {
  std::string name;        ///< e.g. "cluster 2"
  Eigen::VectorXd target;  ///< one value per PlanningProblem::target_rows
};

struct ComfortResult {
  std::string name;
  bool reachable = false;
  std::string why;          ///< why not reachable, empty otherwise
  double comfort = 0.0;     ///< Σ q_i² over the joints the controller moves, base excluded [rad²]
  double residual = 0.0;    ///< final weighted target residual
  int iterations = 0;       ///< steps taken (fewer than the limit: converged, or given up on)
  Eigen::VectorXd q_goal;   ///< the goal posture
  Eigen::VectorXd x_goal;   ///< its task state: the initialization's goal
  double min_clearance_m = 0.0;  ///< of the goal posture (negative: it penetrates)
  std::string min_clearance_pair;
};

/// Solves the inverse kinematics of each candidate from problem.q_start with the planner's
/// controller (its other task rows held at their start values; joints clamped into their
/// limits after every step) and rates it.
/// @throws InputError for a candidate of the wrong size or invalid options.
std::vector<ComfortResult> EvaluateEndStateComfort(const PlanningProblem& problem,
                                                   const std::vector<GoalCandidate>& candidates,
                                                   const PlannerOptions& options,
                                                   const IkOptions& ik = {});

/// Index of the most comfortable reachable result, or -1 if none is reachable.
int MostComfortable(const std::vector<ComfortResult>& results);

}  // namespace fg::planning
