#pragma once
/// @file
/// Attractor dynamics on the task vector (paper Table I, A.3–A.5): a sequence of K
/// task-space attractor points x*_1..x*_K, linearly interpolated into a reference r_t, which
/// a damped second-order system x_t follows. The simulated robot runs the same dynamics.

#include <Eigen/Core>
#include <cmath>
#include <string>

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

/// Linear initialization (III-B): attractors evenly spaced from x_start to x_goal
/// (d × (K+1), column 0 = x_start, column K = x_goal).
Eigen::MatrixXd LinearAttractors(const Eigen::Ref<const Eigen::VectorXd>& x_start,
                                 const Eigen::Ref<const Eigen::VectorXd>& x_goal,
                                 int num_attractors);

}  // namespace fg::planning
