#pragma once
/// @file
/// The whole-body resolved-rate controller (paper A.2, after Liégeois):
///   q_{t+1} = q_t + J# (x_{t+1} − φ(q_t)) − α (I − J# J) W⁻¹ ∂H/∂qᵀ,
///   J# = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + λ I)⁻¹,
/// with H the joint-limit cost. The planner's rollout and the simulated robot run this same
/// step. ControllerWorkspace holds one step's intermediate results, which the exact backward
/// pass of the optimizer reuses.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fg/models/kinematics.h"
#include "fg/models/task.h"

namespace fg::planning {

struct ControllerOptions {
  double damping = 1e-3;        ///< λ of the damped pseudo-inverse [–], ≥ 0
  double null_space_gain = 0.02; ///< α of the joint-limit gradient in the null space, ≥ 0
  /// W⁻¹ per DoF (≥ 0; 0 locks a DoF out of the inverse kinematics, e.g. the fingers).
  /// Empty: 1 for every DoF.
  Eigen::VectorXd inverse_weights;
  bool IsValid(int num_dofs, std::string* why) const;
};

/// The joint-limit cost H(q) = Σ_i ((q_i − m_i) / (u_i − l_i))² over the limited DoF that
/// the controller moves (m_i the mid-range), its gradient and its (diagonal) Hessian.
class JointLimitPotential {
 public:
  JointLimitPotential() = default;
  JointLimitPotential(const models::KinematicModel& model, const Eigen::VectorXd& inverse_weights);
  double Value(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  void Gradient(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> g) const;
  /// Diagonal of the Hessian (constant).
  const Eigen::VectorXd& hessian_diagonal() const { return hessian_; }

 private:
  Eigen::VectorXd mid_, hessian_;  // hessian_ = 2 / range² where limited and moved, else 0
};

/// One step's intermediate results (sizes set by Resize()).
struct ControllerWorkspace {
  Eigen::VectorXd x;          ///< φ(q_t), task dim d
  Eigen::MatrixXd J;          ///< task Jacobian at q_t, d × n
  /// The lower Cholesky factor L of A = J W⁻¹ Jᵀ + λ I (d × d, the strict upper triangle
  /// unused). A pivot that is not positive leaves NaN, so a singular A shows as a diverged
  /// rollout rather than a wrong step.
  Eigen::MatrixXd L;
  Eigen::VectorXd inv_diag;   ///< 1 / L(i, i)
  Eigen::VectorXd e;          ///< x_{t+1} − φ(q_t), angles wrapped
  Eigen::VectorXd y;          ///< A⁻¹ (e + α J W⁻¹ ∂H)
  Eigen::VectorXd z;          ///< W⁻¹ ∂Hᵀ
  Eigen::VectorXd dq;         ///< q_{t+1} − q_t
  void Resize(int d, int n);
  /// v ← A⁻¹ v with the factor L.
  void SolveInPlace(Eigen::Ref<Eigen::VectorXd> v) const;
};

class WholeBodyController {
 public:
  WholeBodyController() = default;
  /// @throws InputError if the options are invalid for the model.
  WholeBodyController(const models::KinematicModel& model, const models::TaskVector& task,
                      ControllerOptions options);

  const models::TaskVector& task() const { return task_; }
  const ControllerOptions& options() const { return options_; }
  const Eigen::VectorXd& inverse_weights() const { return inverse_weights_; }
  const JointLimitPotential& joint_limits() const { return limits_; }

  /// Evaluates φ(q_t) and J(q_t) into `ws` from an updated kinematic state.
  void Linearize(const models::KinematicState& state, ControllerWorkspace* ws) const;
  /// (A.2) after Linearize(): q_next = q_t + Δq for the commanded task state x_next.
  void Step(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& x_next,
            ControllerWorkspace* ws, Eigen::Ref<Eigen::VectorXd> q_next) const;

 private:
  // J W⁻¹ Jᵀ summed over groups of DoFs that move the same task rows (their rows sorted):
  // the rows of a foot move with its leg and the base only, so most of J is structurally zero.
  struct DofGroup {
    std::vector<int> rows, dofs;
    std::vector<double> inverse_weights;
    bool contiguous;  // rows are one run
  };
  void FactorGain(ControllerWorkspace* ws) const;

  models::TaskVector task_;
  ControllerOptions options_;
  std::vector<DofGroup> groups_;
  int max_group_rows_ = 0, max_group_dofs_ = 0;
  Eigen::VectorXd inverse_weights_;
  JointLimitPotential limits_;
};

}  // namespace fg::planning
