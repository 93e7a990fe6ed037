#include "fg/planning/rollout.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include "fg/models/error.h"
#include "fg/models/task_derivatives.h"
#include "cost_helper.h"

namespace fg::planning {
namespace {

// Shorter rollouts evaluate their costs themselves: the helper's start would cost more than
// it saves.
constexpr int kMinPipelinedSteps = 16;

}  // namespace

const char* ToString(GradientMode mode) {
  switch (mode) {
    case GradientMode::kExact: return "exact";
    case GradientMode::kFirstOrder: return "first_order";
  }
  return "?";
}

Rollout::Rollout(const models::KinematicModel& model, WholeBodyController controller,
                 AttractorOptions attractor, std::vector<std::unique_ptr<CostTerm>> terms)
    : model_(&model),
      controller_(std::move(controller)),
      attractor_(attractor),
      terms_(std::move(terms)),
      T_(attractor.num_steps()),
      state_(model),
      derivatives_(model) {
  std::string why;
  FG_THROW_UNLESS(attractor_.IsValid(&why), "invalid attractor options: ", why);
  const int d = task_dim(), n = num_dofs();
  q_.resize(n, T_ + 1);
  x_.resize(d, T_ + 1);
  steps_.resize(T_ + 1);
  for (ControllerWorkspace& ws : steps_) ws.Resize(d, n);
  states_.assign(static_cast<size_t>(T_ + 1), models::KinematicState(model));
  dCdq_.resize(n, T_ + 1);
  term_values_.assign(terms_.size(), 0.0);
  r_.resize(d);
}

Eigen::VectorXd Rollout::TaskState(const Eigen::Ref<const Eigen::VectorXd>& q) {
  state_.Update(q);
  Eigen::VectorXd x(task_dim());
  controller_.task().Evaluate(state_, x, nullptr);
  return x;
}

double Rollout::Forward(const Eigen::Ref<const Eigen::VectorXd>& q_start,
                        const Eigen::Ref<const Eigen::MatrixXd>& attractors, bool need_gradient,
                        double abort_above) {
  FG_THROW_UNLESS(q_start.size() == num_dofs(), "start configuration has ", q_start.size(),
                  " entries for ", num_dofs(), " DoF");
  FG_THROW_UNLESS(attractors.rows() == task_dim() &&
                      attractors.cols() == attractor_.num_attractors + 1,
                  "attractors are ", attractors.rows(), " × ", attractors.cols(), ", expected ",
                  task_dim(), " × ", attractor_.num_attractors + 1);
  FG_THROW_UNLESS(attractors.allFinite(), "an attractor has a non-finite value");
  const double a = attractor_.a, b = attractor_.b, dt = attractor_.dt_s;
  for (auto& term : terms_) term->BeginRollout();
  std::fill(term_values_.begin(), term_values_.end(), 0.0);
  aborted_ = false;
  // The most the terms' running sums can still fall by; −∞ if a term cannot say (no abort).
  double remaining = 0.0;
  if (abort_above < std::numeric_limits<double>::infinity()) {
    for (const auto& term : terms_) remaining += std::min(0.0, term->MinimumRemaining());
  }
  const bool may_abort = std::isfinite(remaining) && abort_above < std::numeric_limits<double>::infinity();
  dCdq_.setZero();

  // The costs of step t's state, added to the terms' sums.
  StepContext ctx;
  ctx.num_steps = T_;
  ctx.dt_s = dt;
  ctx.need_gradient = need_gradient;
  auto step_costs = [&](int t) {
    ctx.t = t;
    ctx.state = &states_[static_cast<size_t>(t)];
    ctx.x = &steps_[t].x;
    ctx.J = &steps_[t].J;
    for (size_t i = 0; i < terms_.size(); ++i) {
      term_values_[i] += terms_[i]->StepCost(ctx, dCdq_.col(t));
    }
  };
  // The costs of the transition q_t → q_{t+1}; true if the sums show the total will be above
  // abort_above (sums of costs ≥ 0 only grow, rounding too: it cannot come back below).
  auto transition_costs = [&](int t) {
    for (size_t i = 0; i < terms_.size(); ++i) {
      term_values_[i] += terms_[i]->TransitionCost(t, T_, dt, q_.col(t), q_.col(t + 1),
                                                   need_gradient, dCdq_.col(t), dCdq_.col(t + 1));
    }
    if (!may_abort) return false;
    double so_far = remaining;
    for (const double v : term_values_) so_far += v;
    return so_far > abort_above;
  };
  // The dynamics from step t to t + 1: q_{t+1}; false if it diverged.
  auto dynamics = [&](int t) {
    // (A.3, A.4) x_{t+1} = x_t + a (r_{t+1} − x_t) + b (x_t − x_{t−1}),  x_{−1} = x_0
    Reference(attractors, t + 1, T_, r_);
    const auto x_prev = x_.col(t > 0 ? t - 1 : 0);
    x_.col(t + 1) = x_.col(t) + a * (r_ - x_.col(t)) + b * (x_.col(t) - x_prev);
    // (A.2)
    controller_.Step(q_.col(t), x_.col(t + 1), &steps_[t], q_.col(t + 1));
    return static_cast<bool>(q_.col(t + 1).allFinite());
  };
  // The kinematics at step t, which its costs and the next step's dynamics need.
  auto kinematics = [&](int t) {
    models::KinematicState& state = states_[static_cast<size_t>(t)];
    state.Update(q_.col(t));
    controller_.Linearize(state, &steps_[t]);
  };
  auto diverged = [](int t) {
    return InputError(::fg::internal::Concat("the rollout diverged at step ", t));
  };

  const internal::CostHelper::Chain chain;
  q_.col(0) = q_start;
  kinematics(0);
  x_.col(0) = steps_[0].x;
  internal::CostHelper* helper =
      cost_helper_ != CostHelperUse::kNever && T_ >= kMinPipelinedSteps
          ? internal::CostHelper::TryClaim(cost_helper_ == CostHelperUse::kWhenFree)
          : nullptr;
  used_cost_helper_ = helper != nullptr;
  if (helper == nullptr) {
    for (int t = 0;; ++t) {
      step_costs(t);
      if (t == T_) break;
      const bool finite = dynamics(t);
      const bool abort = transition_costs(t);
      if (!finite) throw diverged(t + 1);
      if (abort) {
        aborted_ = true;
        return std::numeric_limits<double>::infinity();
      }
      kinematics(t + 1);
    }
  } else {
    // Progress in half steps: 2t, step t's kinematics are ready (its state's costs can be
    // evaluated); 2t + 1, q_{t+1} is (its transition's can). The helper evaluates the costs in
    // the order above (the same sums, to the bit) as they become ready; the chain stops once
    // the helper has stopped early (an abort, or a term threw). What ends the pass is what
    // would have ended it first alone: the helper's findings come from no later half step
    // than the chain's.
    int abort_at = -1;  // the transition whose costs showed the total above abort_above
    auto costs = [&] {
      for (int t = 0;; ++t) {
        if (!helper->WaitFor(2 * t)) return;
        step_costs(t);
        if (t == T_) return;
        if (!helper->WaitFor(2 * t + 1)) return;
        if (transition_costs(t)) {
          abort_at = t;
          return;
        }
      }
    };
    helper->Start(costs);
    int diverged_at = -1;  // the step whose q is not finite
    std::exception_ptr chain_failure;
    try {
      helper->Publish(0);
      for (int t = 0; t < T_ && !helper->StoppedEarly(); ++t) {
        const bool finite = dynamics(t);
        // (A q_{t+1} not finite too: alone, its transition's costs come before the divergence.)
        helper->Publish(2 * t + 1);
        if (!finite) {
          diverged_at = t + 1;
          break;
        }
        kinematics(t + 1);
        helper->Publish(2 * t + 2);
      }
    } catch (...) {
      chain_failure = std::current_exception();
    }
    helper->Join();  // rethrows what a term threw
    // Alone, a transition's divergence is reported before its abort.
    if (abort_at >= 0 && (diverged_at < 0 || abort_at < diverged_at - 1)) {
      aborted_ = true;
      return std::numeric_limits<double>::infinity();
    }
    if (diverged_at >= 0) throw diverged(diverged_at);
    if (chain_failure) std::rethrow_exception(chain_failure);
  }
  double total = 0.0;
  for (const double v : term_values_) total += v;
  return total;
}

double Rollout::RescanStepCosts(size_t i) {
  FG_DEMAND(i < terms_.size() && !aborted_);
  CostTerm& term = *terms_[i];
  term.BeginRollout();
  StepContext ctx;
  ctx.num_steps = T_;
  ctx.dt_s = attractor_.dt_s;
  ctx.need_gradient = false;
  double value = 0.0;
  for (int t = 0; t <= T_; ++t) {
    ctx.t = t;
    ctx.state = &states_[static_cast<size_t>(t)];
    ctx.x = &steps_[t].x;
    ctx.J = &steps_[t].J;
    value += term.StepCost(ctx, dCdq_.col(t));  // no gradient is added without need_gradient
  }
  term_values_[i] = value;
  double total = 0.0;
  for (const double v : term_values_) total += v;
  return total;
}

void Rollout::Backward(GradientMode mode, Eigen::MatrixXd* grad) {
  const int d = task_dim(), n = num_dofs(), K = attractor_.num_attractors;
  const double a = attractor_.a, b = attractor_.b;
  const double alpha = controller_.options().null_space_gain;
  const Eigen::VectorXd& P = controller_.inverse_weights();
  const Eigen::VectorXd& Hdiag = controller_.joint_limits().hessian_diagonal();
  Eigen::MatrixXd& nu = nu_;  // ν_t = ∂C/∂x_{t+1} through q_{t+1}
  nu.setZero(d, T_ + 1);
  Eigen::VectorXd &lambda = lambda_, &lambdaN = lambdaN_, &PlambdaN = PlambdaN_, &g = g_, &contracted = contracted_;
  lambda = dCdq_.col(T_);  // dC/dq_{t+1}
  lambdaN.resize(n);
  PlambdaN.resize(n);
  g.resize(n);
  contracted.resize(n);
  Eigen::MatrixXd& G = G_;
  G.resize(d, n);
  for (int t = T_ - 1; t >= 0; --t) {
    ControllerWorkspace& ws = steps_[t];
    // (A.12) ∂q_{t+1}/∂x_{t+1} = J#:  ν = J#ᵀ λ = A⁻¹ J W⁻¹ λ
    auto nu_t = nu.col(t);
    PlambdaN = P.cwiseProduct(lambda);  // (W⁻¹ λ here; W⁻¹ λ_N below)
    nu_t.noalias() = ws.J * PlambdaN;
    ws.SolveInPlace(nu_t);
    // (A.11)ᵀ λ: (I − J#J)ᵀλ − α ∂²H W⁻¹ (I − J#J)ᵀλ + [∂J# terms]
    lambdaN = lambda;
    lambdaN.noalias() -= ws.J.transpose() * nu_t;
    PlambdaN = P.cwiseProduct(lambdaN);
    g = lambdaN - alpha * Hdiag.cwiseProduct(PlambdaN);
    if (mode == GradientMode::kExact) {
      // ∇_q ⟨G, J(q)⟩ with G = y (W⁻¹ λ_N)ᵀ − ν Δqᵀ collects every ∂J/∂q term of (A.11).
      G.noalias() = ws.y * PlambdaN.transpose();
      G.noalias() -= nu_t * ws.dq.transpose();
      // The forward pass's kinematics at q_t, kept per step.
      models::ContractedJacobianGradient(controller_.task(), states_[static_cast<size_t>(t)], G,
                                         contracted, &derivatives_);
      g += contracted;
    }
    lambda = dCdq_.col(t) + g;  // (A.6)
  }
  // (A.7) dC/dx_t = ν_{t−1} + (1 − a + b) dC/dx_{t+1} − b dC/dx_{t+2}, t = T..1
  Eigen::MatrixXd& dCdx = dCdx_;
  dCdx.setZero(d, T_ + 3);
  for (int t = T_; t >= 1; --t) {
    dCdx.col(t) = nu.col(t - 1) + (1.0 - a + b) * dCdx.col(t + 1) - b * dCdx.col(t + 2);
  }
  // (A.8, A.9) dC/dr_t = a dC/dx_t;  dC/dx*_l = Σ_t ∂r_t/∂x*_l dC/dr_t
  grad->setZero(d, K);
  for (int t = 1; t <= T_; ++t) {
    const ReferenceWeights w = ReferenceAt(t, T_, K);
    if (w.k >= 1) grad->col(w.k - 1) += (a * w.w0) * dCdx.col(t);
    const int k1 = std::min(w.k + 1, K);
    if (k1 >= 1 && w.w1 != 0.0) grad->col(k1 - 1) += (a * w.w1) * dCdx.col(t);
  }
}

}  // namespace fg::planning
