#pragma once
/// @file
/// Attractor dynamics on the task vector (paper Table I, A.3–A.5): a sequence of K
/// task-space attractor points x*_1..x*_K, linearly interpolated into a reference r_t, which
/// a damped second-order system x_t follows. The simulated robot runs the same dynamics.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace fg::planning {

struct AttractorOptions {
  int num_attractors = 12;   ///< K, ≥ 1
  double duration_s = 3.0;   ///< movement time T·dt [s], > 0
  double dt_s = 0.01;        ///< control step [s], > 0
  /// Velocity retention b of (A.4), in [0, 1). With a = (1 − √b)² the system is critically
  /// damped (a double pole at √b per step): 0.7225 gives a time constant of ≈ 6 steps.
  double b = 0.7225;
  /// Attraction gain a of (A.4), in (0, 1]. The default is critical damping for the default b.
  double a = (1.0 - std::sqrt(0.7225)) * (1.0 - std::sqrt(0.7225));

  int num_steps() const { return static_cast<int>(std::lround(duration_s / dt_s)); }
  bool IsValid(std::string* why) const;
};

/// (A.5) reference between attractors. `attractors` is d × (K+1): column 0 the start task
/// state x*_0 (fixed), columns 1..K the attractors. For step t of T:
/// k = ⌊tK/T⌋, τ = (t − kT/K)/(T/K), r_t = (1−τ) x*_k + τ x*_{k+1} (x*_{K+1} := x*_K).
void Reference(const Eigen::Ref<const Eigen::MatrixXd>& attractors, int t, int num_steps,
               Eigen::Ref<Eigen::VectorXd> r);

/// The interpolation weights of (A.5): r_t = w0 · x*_k + w1 · x*_{k+1}.
struct ReferenceWeights {
  int k;
  double w0, w1;
};
ReferenceWeights ReferenceAt(int t, int num_steps, int num_attractors);

/// The same movement at a step `factor` times longer: dt·factor, and gains a, b whose poles are
/// the fine poles to the power `factor`, so that the attractor dynamics (A.4) sampled every
/// factor-th step obey the same recursion (exactly, for a reference held constant over those
/// steps, given the same two starting samples; a rollout starts at rest, so its first coarse
/// steps run somewhat ahead of the fine samples: 0.228 / 0.467 against 0.165 / 0.401 of a unit
/// step for the default gains at factor 4).
/// A coarse rollout of these options costs about 1/factor of the fine one. Strongly
/// oscillating gains may need a > 1 at the coarse step: the result is then not IsValid().
/// @pre factor ≥ 1 and `fine` valid (FG_DEMAND).
AttractorOptions Coarsened(const AttractorOptions& fine, int factor);

/// Linear initialization (III-B): attractors evenly spaced from x_start to x_goal
/// (d × (K+1), column 0 = x_start, column K = x_goal).
Eigen::MatrixXd LinearAttractors(const Eigen::Ref<const Eigen::VectorXd>& x_start,
                                 const Eigen::Ref<const Eigen::VectorXd>& x_goal,
                                 int num_attractors);

/// The same attractor dynamics (A.4) on coordinates that are not driven through the inverse
/// kinematics, e.g. the coupled finger DoF closing to a power grasp (paper §III: "the same
/// attractor dynamics are applied to other controllers ... such as closing the fingers").
class JointAttractor {
 public:
  /// `dofs` index the configuration; gains a, b as in AttractorOptions.
  JointAttractor(std::vector<int> dofs, double a, double b);
  /// Restarts from the coordinates' current values in q (at rest).
  void Reset(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// Sets the goal, one value per DoF (e.g. the fully closed finger angle).
  void SetGoal(const Eigen::Ref<const Eigen::VectorXd>& goal);
  /// One step: x_{t+1} = x_t + a (goal − x_t) + b (x_t − x_{t−1}), written into q.
  void Step(Eigen::Ref<Eigen::VectorXd> q);
  /// Holds the coordinates where they are now (e.g. fingers stopped by contact).
  void Hold(const Eigen::Ref<const Eigen::VectorXd>& q);
  const std::vector<int>& dofs() const { return dofs_; }
  const Eigen::VectorXd& state() const { return x_; }

 private:
  std::vector<int> dofs_;
  double a_, b_;
  Eigen::VectorXd x_, x_prev_, goal_;
};

}  // namespace fg::planning
