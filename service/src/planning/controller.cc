#include "fg/planning/controller.h"

#include <cmath>

#include "fg/models/error.h"

namespace fg::planning {

bool ControllerOptions::IsValid(int num_dofs, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(damping >= 0.0) || !std::isfinite(damping)) {
    return fail("controller damping must be ≥ 0, got " + std::to_string(damping));
  }
  if (!(null_space_gain >= 0.0) || !std::isfinite(null_space_gain)) {
    return fail("null_space_gain must be ≥ 0, got " + std::to_string(null_space_gain));
  }
  if (inverse_weights.size() != 0) {
    if (inverse_weights.size() != num_dofs) {
      return fail("inverse_weights has " + std::to_string(inverse_weights.size()) +
                  " entries for " + std::to_string(num_dofs) + " DoF");
    }
    if (!inverse_weights.allFinite() || inverse_weights.minCoeff() < 0.0) {
      return fail("inverse_weights must be finite and ≥ 0");
    }
    if (inverse_weights.maxCoeff() <= 0.0) return fail("inverse_weights lock every DoF");
  }
  if (damping == 0.0 && inverse_weights.size() != 0 && inverse_weights.maxCoeff() <= 0.0) {
    return fail("no damping and no moving DoF");
  }
  return true;
}

JointLimitPotential::JointLimitPotential(const models::KinematicModel& model,
                                         const Eigen::VectorXd& inverse_weights) {
  const int n = model.num_dofs();
  mid_ = Eigen::VectorXd::Zero(n);
  hessian_ = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    const models::Dof& d = model.dof(i);
    const double range = d.upper - d.lower;
    if (!d.limited || range <= 0.0 || inverse_weights[i] <= 0.0) continue;
    mid_[i] = 0.5 * (d.lower + d.upper);
    hessian_[i] = 2.0 / (range * range);
  }
}

double JointLimitPotential::Value(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  return 0.5 * ((q - mid_).array().square() * hessian_.array()).sum();
}

void JointLimitPotential::Gradient(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   Eigen::Ref<Eigen::VectorXd> g) const {
  g = hessian_.cwiseProduct(q - mid_);
}

void ControllerWorkspace::Resize(int d, int n) {
  x.resize(d);
  J.resize(d, n);
  PJt.resize(n, d);
  A.resize(d, d);
  llt = Eigen::LLT<Eigen::MatrixXd>(d);
  e.resize(d);
  y.resize(d);
  z.resize(n);
  dq.resize(n);
}

WholeBodyController::WholeBodyController(const models::KinematicModel& model,
                                         const models::TaskVector& task, ControllerOptions options)
    : task_(task), options_(std::move(options)) {
  std::string why;
  FG_THROW_UNLESS(options_.IsValid(model.num_dofs(), &why), "invalid controller options: ", why);
  FG_THROW_UNLESS(task_.num_dofs() == model.num_dofs(), "the task vector is built for ",
                  task_.num_dofs(), " DoF, the model has ", model.num_dofs());
  inverse_weights_ = options_.inverse_weights.size() == 0
                         ? Eigen::VectorXd::Ones(model.num_dofs())
                         : options_.inverse_weights;
  limits_ = JointLimitPotential(model, inverse_weights_);
}

void WholeBodyController::Linearize(const models::KinematicState& state,
                                    ControllerWorkspace* ws) const {
  if (ws->x.size() != task_.dim()) ws->Resize(task_.dim(), task_.num_dofs());
  task_.Evaluate(state, ws->x, &ws->J);
}

void WholeBodyController::Step(const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& x_next,
                               ControllerWorkspace* ws, Eigen::Ref<Eigen::VectorXd> q_next) const {
  const int d = task_.dim();
  // J# = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + λ I)⁻¹
  ws->PJt.noalias() = inverse_weights_.asDiagonal() * ws->J.transpose();
  // Symmetric: only the lower triangle is formed, the one the Cholesky factor reads.
  ws->A.triangularView<Eigen::Lower>() = ws->J * ws->PJt;
  ws->A.diagonal().array() += options_.damping;
  ws->llt.compute(ws->A);
  task_.Difference(x_next, ws->x, ws->e);
  // Null-space joint-limit avoidance: −α (I − J# J) W⁻¹ ∂Hᵀ = −α (z − W⁻¹Jᵀ A⁻¹ J z), z = W⁻¹∂Hᵀ.
  limits_.Gradient(q, ws->z);
  ws->z.array() *= inverse_weights_.array();
  // y = A⁻¹ (e + α J z);  Δq = W⁻¹ Jᵀ y − α z   (A.2)
  ws->y = ws->e;
  ws->y.noalias() += options_.null_space_gain * (ws->J * ws->z);
  ws->llt.solveInPlace(ws->y);
  ws->dq.noalias() = ws->PJt * ws->y;
  ws->dq.noalias() -= options_.null_space_gain * ws->z;
  q_next = q + ws->dq;
  (void)d;
}

}  // namespace fg::planning
