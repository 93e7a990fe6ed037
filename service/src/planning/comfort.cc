#include "fg/planning/comfort.h"

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "fg/models/error.h"
#include "parallel_for.h"

namespace fg::planning {

bool IkOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (max_iterations < 1) return fail("IK max_iterations must be ≥ 1");
  if (!(gain > 0.0 && gain <= 1.0)) return fail("IK gain must be in (0, 1]");
  if (!(tolerance > 0.0)) return fail("IK tolerance must be > 0");
  if (threads < 0) return fail("IK threads must be ≥ 0 (0: every core)");
  if (stall_window < 0) return fail("IK stall_window must be ≥ 0 (0: off)");
  return true;
}

std::vector<ComfortResult> EvaluateEndStateComfort(const PlanningProblem& problem,
                                                   const std::vector<GoalCandidate>& candidates,
                                                   const PlannerOptions& options,
                                                   const IkOptions& ik) {
  FG_THROW_UNLESS(problem.scenario != nullptr, "the problem has no scenario");
  std::string why;
  FG_THROW_UNLESS(ik.IsValid(&why), why);
  const models::Scenario& scenario = *problem.scenario;
  const models::KinematicModel& model = scenario.model;
  const int n = model.num_dofs();
  ControllerOptions controller_options = options.controller;
  if (controller_options.inverse_weights.size() == 0) {
    controller_options.inverse_weights =
        scenario.inverse_weights.size() == n ? scenario.inverse_weights : Eigen::VectorXd::Ones(n);
    for (const int f : scenario.finger_dofs) controller_options.inverse_weights[f] = 0.0;
  }
  // The scenario's own collision model when it has one (it may hold octree obstacles that its
  // pairs alone cannot rebuild), else one from its pairs.
  const bool shared = scenario.collision != nullptr &&
                      scenario.collision->num_pairs() == static_cast<int>(scenario.pairs.size());
  const std::shared_ptr<const models::CollisionModel> collision_model =
      shared ? scenario.collision : std::make_shared<const models::CollisionModel>(model, scenario.pairs);
  const models::CollisionModel& collision = *collision_model;
  const Eigen::VectorXd& P = controller_options.inverse_weights;
  // The candidates give the target values; the problem's own target is not used.
  const auto num_rows = static_cast<Eigen::Index>(problem.target_rows.size());
  Eigen::VectorXd row_weights = problem.target_row_weights.size() == num_rows
                                    ? problem.target_row_weights
                                    : Eigen::VectorXd::Ones(num_rows);
  for (const GoalCandidate& candidate : candidates) {
    FG_THROW_UNLESS(candidate.target.size() == static_cast<int>(problem.target_rows.size()),
                    "goal candidate '", candidate.name, "' has ", candidate.target.size(),
                    " values for ", problem.target_rows.size(), " target rows");
  }
  // Each candidate on its own (state, controller, workspace): on ik.threads threads.
  std::vector<ComfortResult> results(candidates.size());
  internal::ParallelFor(candidates.size(), ik.threads, [&](size_t index) {
    const GoalCandidate& candidate = candidates[index];
    models::KinematicState state(model);
    ControllerWorkspace ws;
    std::vector<models::PairDistance> distances;
    ComfortResult& r = results[index];
    r.name = candidate.name;
    // A posture, not a motion: a joint that reaches a limit is locked there (its W⁻¹ set to
    // 0) and the redundancy finds the rest; the controller is rebuilt when the set changes.
    ControllerOptions locked = controller_options;
    auto controller = std::make_unique<WholeBodyController>(model, scenario.task, locked);
    Eigen::VectorXd q = problem.q_start, q_next(n);
    state.Update(q);
    controller->Linearize(state, &ws);
    // The goal: the start task state with the target rows replaced by the candidate.
    Eigen::VectorXd goal = ws.x;
    for (size_t i = 0; i < problem.target_rows.size(); ++i) goal[problem.target_rows[i]] = candidate.target[i];
    goal = ws.x + scenario.task.Difference(goal, ws.x);
    auto residual = [&] {
      const Eigen::VectorXd e = scenario.task.Difference(goal, ws.x);
      double s = 0.0;
      for (size_t i = 0; i < problem.target_rows.size(); ++i) {
        s += row_weights[i] * e[problem.target_rows[i]] * e[problem.target_rows[i]];
      }
      return std::sqrt(s);
    };
    // The last stall_window residuals (a ring), for the rate at which the residual falls.
    std::vector<double> recent(static_cast<size_t>(ik.stall_window));
    bool stalled = false;
    for (r.iterations = 0; r.iterations < ik.max_iterations; ++r.iterations) {
      r.residual = residual();
      if (r.residual < ik.tolerance) break;
      if (ik.stall_window > 0) {
        double& slot = recent[static_cast<size_t>(r.iterations % ik.stall_window)];
        if (r.iterations >= ik.stall_window) {
          const double fell = slot - r.residual;  // over the last stall_window steps
          const double steps_needed = (r.residual - ik.tolerance) / fell * ik.stall_window;
          if (!(fell > 0.0) || steps_needed > ik.max_iterations - r.iterations) {
            stalled = true;
            break;
          }
        }
        slot = r.residual;
      }
      const Eigen::VectorXd x_next = ws.x + ik.gain * scenario.task.Difference(goal, ws.x);
      controller->Step(q, x_next, &ws, q_next);
      if (!q_next.allFinite()) break;
      bool changed = false;
      for (int i = 0; i < n; ++i) {
        if (locked.inverse_weights[i] > 0.0 &&
            (q_next[i] < model.lower_limits()[i] || q_next[i] > model.upper_limits()[i])) {
          locked.inverse_weights[i] = 0.0;
          changed = true;
        }
      }
      q = q_next.cwiseMax(model.lower_limits()).cwiseMin(model.upper_limits());
      if (changed && locked.inverse_weights.maxCoeff() > 0.0) {
        controller = std::make_unique<WholeBodyController>(model, scenario.task, locked);
      }
      state.Update(q);
      controller->Linearize(state, &ws);
    }
    r.residual = residual();
    r.q_goal = q;
    r.x_goal = ws.x;
    for (int i = 0; i < n; ++i) {
      const models::Body& body = model.body(model.dof(i).body);
      const bool base = !model.dof(i).limited && body.joint_type != models::JointType::kRevolute;
      if (P[i] > 0.0 && !base && model.dof(i).limited) r.comfort += q[i] * q[i];
    }
    if (r.residual >= ik.tolerance) {
      r.why = "the inverse kinematics stops " + std::to_string(r.residual * 1000.0) + " mm short of the goal" +
              (stalled ? " (its residual stopped falling fast enough, after " + std::to_string(r.iterations) + " steps)"
                       : "");
    }
    for (int i = 0; i < n && r.why.empty(); ++i) {
      if (q[i] < model.lower_limits()[i] - 1e-6 || q[i] > model.upper_limits()[i] + 1e-6) {
        r.why = "joint " + model.dof(i).name + " is outside its limits at the goal";
      }
    }
    r.reachable = r.why.empty();
    // A snapshot of the end posture only (III-B): contact is reported, the optimization
    // resolves it.
    collision.ComputeDistances(state, &distances);
    r.min_clearance_m = std::numeric_limits<double>::infinity();
    for (size_t p = 0; p < distances.size(); ++p) {
      if (distances[p].distance_m < r.min_clearance_m) {
        r.min_clearance_m = distances[p].distance_m;
        r.min_clearance_pair = scenario.pairs[p].name;
      }
    }
  });
  return results;
}

int MostComfortable(const std::vector<ComfortResult>& results) {
  int best = -1;
  for (size_t i = 0; i < results.size(); ++i) {
    if (!results[i].reachable) continue;
    if (best < 0 || results[i].comfort < results[best].comfort) best = static_cast<int>(i);
  }
  return best;
}

}  // namespace fg::planning
