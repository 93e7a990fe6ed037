#include "fg/planning/attractor.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "fg/models/error.h"

namespace fg::planning {

bool AttractorOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (num_attractors < 1) return fail("num_attractors must be ≥ 1, got " + std::to_string(num_attractors));
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return fail("dt_s must be > 0, got " + std::to_string(dt_s));
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
    return fail("duration_s must be > 0, got " + std::to_string(duration_s));
  }
  if (num_steps() < num_attractors) {
    return fail("the movement has " + std::to_string(num_steps()) + " steps, fewer than the " +
                std::to_string(num_attractors) + " attractors");
  }
  if (num_steps() > 100000) return fail("the movement has more than 100000 steps");
  if (!(b >= 0.0 && b < 1.0)) return fail("b must be in [0, 1), got " + std::to_string(b));
  if (!(a > 0.0 && a <= 1.0)) return fail("a must be in (0, 1], got " + std::to_string(a));
  // Stability of x_{t+1} = (1 − a + b) x_t − b x_{t−1} + a r: both poles inside the unit circle.
  if (!(1.0 - a + b < 1.0 + b)) return fail("a and b give unstable attractor dynamics");
  return true;
}

ReferenceWeights ReferenceAt(int t, int num_steps, int num_attractors) {
  // (A.5) k = ⌊tK/T⌋, τ = (t − kT/K)/(T/K)
  const int k = std::min(static_cast<int>((static_cast<long>(t) * num_attractors) / num_steps),
                         num_attractors);
  const double segment = static_cast<double>(num_steps) / num_attractors;
  const double tau = k >= num_attractors ? 0.0 : (t - k * segment) / segment;
  return {k, 1.0 - tau, tau};
}

void Reference(const Eigen::Ref<const Eigen::MatrixXd>& attractors, int t, int num_steps,
               Eigen::Ref<Eigen::VectorXd> r) {
  const int K = static_cast<int>(attractors.cols()) - 1;
  const ReferenceWeights w = ReferenceAt(t, num_steps, K);
  const int k1 = std::min(w.k + 1, K);
  r.noalias() = w.w0 * attractors.col(w.k) + w.w1 * attractors.col(k1);
}

AttractorOptions Coarsened(const AttractorOptions& fine, int factor) {
  FG_DEMAND(factor >= 1 && fine.IsValid(nullptr));
  // x_{t+1} = s x_t − b x_{t−1} + a r with s = 1 − a + b has poles z₁, z₂: z² − s z + b = 0.
  // Every factor-th sample obeys the same recursion with poles z₁^f, z₂^f:
  // b' = (z₁ z₂)^f = b^f, s' = z₁^f + z₂^f, and a' = 1 + b' − s' (unit gain at rest).
  const double s = 1.0 - fine.a + fine.b;
  const std::complex<double> root = std::sqrt(std::complex<double>(s * s - 4.0 * fine.b));
  const std::complex<double> z1 = 0.5 * (s + root), z2 = 0.5 * (s - root);
  AttractorOptions coarse = fine;
  coarse.dt_s = fine.dt_s * factor;
  coarse.b = std::pow(fine.b, factor);
  coarse.a = 1.0 + coarse.b - (std::pow(z1, factor) + std::pow(z2, factor)).real();
  return coarse;
}

Eigen::MatrixXd LinearAttractors(const Eigen::Ref<const Eigen::VectorXd>& x_start,
                                 const Eigen::Ref<const Eigen::VectorXd>& x_goal,
                                 int num_attractors) {
  FG_THROW_UNLESS(x_start.size() == x_goal.size(), "start and goal task states differ in size: ",
                  x_start.size(), " and ", x_goal.size());
  Eigen::MatrixXd X(x_start.size(), num_attractors + 1);
  for (int k = 0; k <= num_attractors; ++k) {
    const double s = static_cast<double>(k) / num_attractors;
    X.col(k) = (1.0 - s) * x_start + s * x_goal;
  }
  return X;
}

JointAttractor::JointAttractor(std::vector<int> dofs, double a, double b)
    : dofs_(std::move(dofs)), a_(a), b_(b) {
  FG_THROW_UNLESS(a_ > 0.0 && a_ <= 1.0 && b_ >= 0.0 && b_ < 1.0, "joint attractor gains a = ", a_,
                  ", b = ", b_, " outside a ∈ (0, 1], b ∈ [0, 1)");
  const int n = static_cast<int>(dofs_.size());
  x_ = x_prev_ = goal_ = Eigen::VectorXd::Zero(n);
}

void JointAttractor::Reset(const Eigen::Ref<const Eigen::VectorXd>& q) {
  for (size_t i = 0; i < dofs_.size(); ++i) {
    FG_THROW_UNLESS(dofs_[i] >= 0 && dofs_[i] < q.size(), "joint attractor DoF ", dofs_[i],
                    " outside a configuration of ", q.size());
    x_[i] = q[dofs_[i]];
  }
  x_prev_ = x_;
  goal_ = x_;
}

void JointAttractor::SetGoal(const Eigen::Ref<const Eigen::VectorXd>& goal) {
  FG_THROW_UNLESS(goal.size() == x_.size(), "joint attractor goal has ", goal.size(),
                  " values for ", x_.size(), " DoF");
  FG_THROW_UNLESS(goal.allFinite(), "joint attractor goal is not finite");
  goal_ = goal;
}

void JointAttractor::Step(Eigen::Ref<Eigen::VectorXd> q) {
  // (A.4) on the joint coordinates
  const Eigen::VectorXd next = x_ + a_ * (goal_ - x_) + b_ * (x_ - x_prev_);
  x_prev_ = x_;
  x_ = next;
  for (size_t i = 0; i < dofs_.size(); ++i) q[dofs_[i]] = x_[i];
}

void JointAttractor::Hold(const Eigen::Ref<const Eigen::VectorXd>& q) {
  for (size_t i = 0; i < dofs_.size(); ++i) x_[i] = q[dofs_[i]];
  x_prev_ = x_;
  goal_ = x_;
}

}  // namespace fg::planning
