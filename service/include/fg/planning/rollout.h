#pragma once
/// @file
/// The rollout of an attractor sequence through the attractor dynamics and the whole-body
/// controller (A.2–A.5) over T steps, the cost (A.1) along it, and dC/dx* for every attractor
/// by one forward and one backward pass (A.6–A.17). One Rollout per worker thread: it owns
/// every buffer, sized once.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fg/models/task_derivatives.h"
#include "fg/planning/attractor.h"
#include "fg/planning/controller.h"
#include "fg/planning/cost.h"

namespace fg::planning {

enum class GradientMode {
  /// The whole of (A.11), including the ∂J#/∂q terms (second-order task kinematics).
  kExact,
  /// (A.11) without the ∂J#/∂q and ∂(J#J)/∂q terms: cheaper, approximate.
  kFirstOrder,
};
const char* ToString(GradientMode mode);

/// Where Rollout::Forward() evaluates the cost terms.
enum class CostHelperUse {
  kNever,     ///< on the caller's thread, step by step with the dynamics
  kWhenFree,  ///< on the process's helper thread beside the dynamics, when a core is free for it
  kAlways,    ///< on the helper whenever no other rollout has it, however busy the machine
};

class Rollout {
 public:
  /// `model` must outlive the rollout. Cost terms are owned.
  Rollout(const models::KinematicModel& model, WholeBodyController controller,
          AttractorOptions attractor, std::vector<std::unique_ptr<CostTerm>> terms);

  int task_dim() const { return controller_.task().dim(); }
  int num_dofs() const { return model_->num_dofs(); }
  int num_steps() const { return T_; }
  const AttractorOptions& attractor_options() const { return attractor_; }
  const WholeBodyController& controller() const { return controller_; }
  const std::vector<std::unique_ptr<CostTerm>>& terms() const { return terms_; }

  /// The task state φ(q) of a configuration.
  Eigen::VectorXd TaskState(const Eigen::Ref<const Eigen::VectorXd>& q);

  /// Runs the rollout from q_start for attractors (d × (K+1), column 0 = φ(q_start)) and
  /// returns the total cost. With need_gradient, keeps what Backward() needs.
  /// abort_above: stop as soon as the cost so far, with every term's MinimumRemaining(), is
  /// above it (the total would be too) and return +∞; the trajectories and term values are then
  /// partial, and Backward() must not follow. A line search's rejected trials end early so.
  double Forward(const Eigen::Ref<const Eigen::VectorXd>& q_start,
                 const Eigen::Ref<const Eigen::MatrixXd>& attractors, bool need_gradient,
                 double abort_above = std::numeric_limits<double>::infinity());
  /// Whether Forward() hands the cost terms to the process's helper thread, which evaluates
  /// them beside the dynamics (default kWhenFree: not beside another rollout of the process
  /// on a machine of two cores, nor while other threads keep the cores busy). The results are
  /// the same to the bit; a movement's forward pass takes 0.55–0.9 of the time (planning_bench
  /// BM_ForwardPass). Movements of fewer than 16 steps run alone.
  void set_cost_helper(CostHelperUse use) { cost_helper_ = use; }
  /// Whether the last Forward() evaluated its costs on the helper.
  bool used_cost_helper() const { return used_cost_helper_; }
  /// Whether the last Forward() stopped early (abort_above).
  bool aborted() const { return aborted_; }
  /// Evaluates the step costs of term `i` again over the last Forward()'s steps (which must
  /// have run to the end) from the kinematics it kept, without the dynamics: the same motion
  /// seen by a term whose settings changed (e.g. the collision term's exact clearance).
  /// Updates term_values()[i]; @returns the new total.
  double RescanStepCosts(size_t i);
  /// dC/dx*_1..K (d × K) of the last Forward(need_gradient = true).
  void Backward(GradientMode mode, Eigen::MatrixXd* grad);

  /// Per-term values of the last Forward(), in the order of terms().
  const std::vector<double>& term_values() const { return term_values_; }
  /// q_0..q_T and x_0..x_T of the last Forward() (columns).
  const Eigen::MatrixXd& q_trajectory() const { return q_; }
  const Eigen::MatrixXd& x_trajectory() const { return x_; }

 private:
  const models::KinematicModel* model_;
  WholeBodyController controller_;
  AttractorOptions attractor_;
  std::vector<std::unique_ptr<CostTerm>> terms_;
  int T_ = 0;
  models::KinematicState state_;                // TaskState()'s
  std::vector<models::KinematicState> states_;  // per step, of the last forward pass
  models::TaskDerivativeWorkspace derivatives_;
  Eigen::MatrixXd q_, x_;                       // n × (T+1), d × (T+1)
  std::vector<ControllerWorkspace> steps_;      // linearization at q_t, t = 0..T
  Eigen::MatrixXd dCdq_;                        // ∂C/∂q_t, n × (T+1)
  std::vector<double> term_values_;
  Eigen::VectorXd r_;
  // Backward()'s buffers, sized once: ν (d × (T+1)), dC/dx (d × (T+3)), and per step.
  Eigen::MatrixXd nu_, dCdx_, G_;
  Eigen::VectorXd lambda_, lambdaN_, PlambdaN_, g_, contracted_;
  bool aborted_ = false;
  CostHelperUse cost_helper_ = CostHelperUse::kWhenFree;
  bool used_cost_helper_ = false;
};

}  // namespace fg::planning
