#pragma once
/// @file
/// Cost terms of (A.1): C = Σ_t g(q_t) + Σ_t h(q_t, q_{t+1}). Each term has its own weight and
/// reports its own value, so a caller sees which term dominates. The task-map terms plug into
/// the same interface.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fg/models/collision.h"
#include "fg/models/kinematics.h"
#include "fg/models/task.h"

namespace fg::planning {

/// What a step cost sees at step t: the configuration's kinematics, φ(q_t) and J(q_t).
struct StepContext {
  int t = 0;                                  ///< step index, 0..T
  int num_steps = 0;                          ///< T
  double dt_s = 0.01;
  const models::KinematicState* state = nullptr;  ///< FK of q_t
  const Eigen::VectorXd* x = nullptr;         ///< φ(q_t) of the controlled task vector
  const Eigen::MatrixXd* J = nullptr;         ///< its Jacobian
  bool need_gradient = true;
};

class CostTerm {
 public:
  virtual ~CostTerm() = default;
  virtual std::string name() const = 0;

  /// Called before each rollout (e.g. a nearest-neighbour query once per iteration).
  virtual void BeginRollout() {}
  /// g(q_t), weighted. If ctx.need_gradient, adds ∂g/∂q_t into grad (size n).
  virtual double StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) {
    (void)ctx;
    (void)grad;
    return 0.0;
  }
  /// h(q_t, q_{t+1}), weighted, for t = 0..T−1; adds its partials into grad_t, grad_next.
  virtual double TransitionCost(int t, int num_steps, double dt_s,
                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Ref<const Eigen::VectorXd>& q_next, bool need_gradient,
                                Eigen::Ref<Eigen::VectorXd> grad, Eigen::Ref<Eigen::VectorXd> grad_next) {
    (void)t, (void)num_steps, (void)dt_s, (void)q, (void)q_next, (void)need_gradient;
    (void)grad, (void)grad_next;
    return 0.0;
  }
  /// A copy for another worker thread (terms keep per-rollout scratch).
  virtual std::unique_ptr<CostTerm> Clone() const = 0;
  /// A bound on how far the term's running sum can still fall over the rest of a rollout (0 for a
  /// term whose every step and transition adds ≥ 0; −∞, the default, if unknown): with every
  /// term's, a partial rollout's cost so far bounds its total from below (Rollout::Forward's
  /// abort_above).
  virtual double MinimumRemaining() const { return -std::numeric_limits<double>::infinity(); }
};

/// g at the final step: weight · ‖(x_sel(q_T) − target)‖² over chosen rows of the controlled
/// task vector (angles wrapped) — "distance of the final task state to a target".
class TargetCost : public CostTerm {
 public:
  /// `rows` index the task vector; `target` has one entry per row.
  TargetCost(const models::TaskVector& task, std::vector<int> rows, Eigen::VectorXd target,
             Eigen::VectorXd row_weights, double weight);
  std::string name() const override { return "target"; }
  double StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) override;
  std::unique_ptr<CostTerm> Clone() const override;
  double MinimumRemaining() const override { return weight_ >= 0.0 ? 0.0 : -std::numeric_limits<double>::infinity(); }
  /// The unweighted residual per row at the last evaluated final step.
  const Eigen::VectorXd& residual() const { return residual_; }

 private:
  std::vector<int> rows_;
  std::vector<bool> angular_;
  Eigen::VectorXd target_, row_weights_, residual_;
  double weight_;
};

/// g at every step: Σ_pairs weight · dt · ((θ − d)/θ)² below each pair's threshold θ.
/// A broad phase skips pairs whose bounding spheres are farther apart than θ (they cost
/// nothing); with exact_clearance() on, it skips only pairs that are also no closer than the
/// smallest distance so far, so that min_distance() is the true minimum signed distance over
/// the rollout, else a lower bound where pairs were skipped.
class CollisionCost : public CostTerm {
 public:
  /// `model` gives the shapes for the broad phase; it is the model `collision` was built from.
  CollisionCost(const models::KinematicModel& model,
                std::shared_ptr<const models::CollisionModel> collision, double weight);
  std::string name() const override { return "collision"; }
  void BeginRollout() override;
  double StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) override;
  std::unique_ptr<CostTerm> Clone() const override;
  double MinimumRemaining() const override { return weight_ >= 0.0 ? 0.0 : -std::numeric_limits<double>::infinity(); }
  void set_exact_clearance(bool exact) { exact_clearance_ = exact; }
  double min_distance() const { return min_distance_; }
  const std::string& min_pair() const { return min_pair_; }
  /// Pair distance queries made in the last rollout, and pairs the broad phase skipped.
  int queries() const { return queries_; }
  int skipped() const { return skipped_; }

 private:
  struct Bound {
    Eigen::Vector3d center_B = Eigen::Vector3d::Zero();
    double radius = std::numeric_limits<double>::infinity();  // ∞: never skipped
  };
  std::shared_ptr<const models::CollisionModel> collision_;
  models::CollisionState state_;
  std::vector<Bound> bounds_;  // per body
  double weight_;
  bool exact_clearance_ = false;
  Eigen::RowVectorXd pair_grad_;
  double min_distance_ = 0.0;
  std::string min_pair_;
  int queries_ = 0, skipped_ = 0;
};

/// g at every step: joint-limit proximity, weight · Σ_i ((q_i − (u_i − m_i)) / m_i)² where a
/// limited DoF comes within the margin m_i = margin_fraction · range of a limit (both sides).
/// DoF with moved[i] ≤ 0 (locked out of the controller, e.g. the fingers) are not watched.
class JointLimitCost : public CostTerm {
 public:
  JointLimitCost(const models::KinematicModel& model, double margin_fraction, double weight,
                 const Eigen::VectorXd& moved = {});
  std::string name() const override { return "joint_limits"; }
  double StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) override;
  std::unique_ptr<CostTerm> Clone() const override;
  double MinimumRemaining() const override { return weight_ >= 0.0 ? 0.0 : -std::numeric_limits<double>::infinity(); }

 private:
  Eigen::VectorXd lower_, upper_, margin_;
  double weight_;
};

/// h: trajectory length in joint space, weight · Σ_t ‖q_{t+1} − q_t‖² / dt (squared, so smooth).
class TrajectoryLengthCost : public CostTerm {
 public:
  explicit TrajectoryLengthCost(double weight, Eigen::VectorXd dof_weights = {});
  std::string name() const override { return "length"; }
  double TransitionCost(int t, int num_steps, double dt_s, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& q_next, bool need_gradient,
                        Eigen::Ref<Eigen::VectorXd> grad, Eigen::Ref<Eigen::VectorXd> grad_next) override;
  std::unique_ptr<CostTerm> Clone() const override;
  double MinimumRemaining() const override { return weight_ >= 0.0 ? 0.0 : -std::numeric_limits<double>::infinity(); }

 private:
  double weight_;
  Eigen::VectorXd dof_weights_;
  Eigen::VectorXd dq_, Mdq_;  // per transition, sized once
};

/// h: the motion's detour in joint space, weight · (Σ_t ‖q_{t+1} − q_t‖ − ‖q_T − q_0‖), the
/// path's length beyond the straight line from the start to where it ends (norms smoothed by
/// ε: ‖v‖ ≈ √(‖v‖² + ε²)). Unlike the length term it does not pull the final posture towards
/// the start: it straightens the way there. Transition t adds the growth of the detour so far,
/// √(‖Δq_t‖² + ε²) − (s_{t+1} − s_t) with s_t = √(‖q_t − q_0‖² + ε²), which the triangle
/// inequality keeps ≥ 0 (so partial sums bound the total from below). DoF with
/// dof_weights[i] ≤ 0 (e.g. the fingers) do not count; an empty dof_weights counts all.
class DetourCost : public CostTerm {
 public:
  explicit DetourCost(double weight, const Eigen::VectorXd& dof_weights = {}, double epsilon = 1e-4);
  std::string name() const override { return "detour"; }
  double TransitionCost(int t, int num_steps, double dt_s, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& q_next, bool need_gradient,
                        Eigen::Ref<Eigen::VectorXd> grad, Eigen::Ref<Eigen::VectorXd> grad_next) override;
  std::unique_ptr<CostTerm> Clone() const override;
  double MinimumRemaining() const override { return weight_ >= 0.0 ? 0.0 : -std::numeric_limits<double>::infinity(); }

 private:
  double weight_, epsilon_;
  Eigen::VectorXd mask_;                 // 1 for a counted DoF, 0 otherwise; empty: all
  Eigen::VectorXd q0_, dq_, from_start_;  // q_0 of the rollout; per transition, sized once
};

/// h at the end: velocity at the last step, weight · ‖(q_T − q_{T−1}) / dt‖².
class FinalVelocityCost : public CostTerm {
 public:
  explicit FinalVelocityCost(double weight);
  std::string name() const override { return "final_velocity"; }
  double TransitionCost(int t, int num_steps, double dt_s, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& q_next, bool need_gradient,
                        Eigen::Ref<Eigen::VectorXd> grad, Eigen::Ref<Eigen::VectorXd> grad_next) override;
  std::unique_ptr<CostTerm> Clone() const override;
  double MinimumRemaining() const override { return weight_ >= 0.0 ? 0.0 : -std::numeric_limits<double>::infinity(); }

 private:
  double weight_;
  Eigen::VectorXd v_;  // sized once
};

}  // namespace fg::planning
