#include "fg/planning/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
  L.resize(d, d);
  inv_diag.resize(d);
  e.resize(d);
  y.resize(d);
  z.resize(n);
  dq.resize(n);
}

void ControllerWorkspace::SolveInPlace(Eigen::Ref<Eigen::VectorXd> v) const {
  const int d = static_cast<int>(L.rows());
  FG_DEMAND(v.size() == d);
  double* w = v.data();
  const double* inv = inv_diag.data();
  for (int j = 0; j < d; ++j) {  // L u = v, column by column
    const double* Lj = L.data() + static_cast<ptrdiff_t>(j) * d;
    w[j] *= inv[j];
    const double u = w[j];
    for (int i = j + 1; i < d; ++i) w[i] -= u * Lj[i];
  }
  for (int i = d - 1; i >= 0; --i) {  // Lᵀ v = u, row by row of L
    w[i] *= inv[i];
    const double u = w[i];
    const double* Li = L.data() + i;
    for (int k = 0; k < i; ++k) w[k] -= u * Li[static_cast<ptrdiff_t>(k) * d];
  }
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
  // Group the moved DoFs by the task rows they move.
  const int n = model.num_dofs();
  std::vector<std::vector<int>> rows_of(static_cast<size_t>(n));
  for (int i = 0; i < task_.dim(); ++i) {
    for (const int k : task_.row_dofs(i)) rows_of[static_cast<size_t>(k)].push_back(i);
  }
  for (int k = 0; k < n; ++k) {
    const std::vector<int>& rows = rows_of[static_cast<size_t>(k)];
    if (rows.empty() || !(inverse_weights_[k] > 0.0)) continue;
    auto it = std::find_if(groups_.begin(), groups_.end(),
                           [&](const DofGroup& g) { return g.rows == rows; });
    if (it == groups_.end()) it = groups_.insert(groups_.end(), DofGroup{rows, {}, {}, false});
    it->dofs.push_back(k);
    it->inverse_weights.push_back(inverse_weights_[k]);
  }
  for (DofGroup& g : groups_) {
    g.contiguous = g.rows.back() - g.rows.front() + 1 == static_cast<int>(g.rows.size());
    max_group_rows_ = std::max(max_group_rows_, static_cast<int>(g.rows.size()));
    max_group_dofs_ = std::max(max_group_dofs_, static_cast<int>(g.dofs.size()));
  }
}

void WholeBodyController::FactorGain(ControllerWorkspace* ws) const {
  const int d = task_.dim();
  double* L = ws->L.data();  // column-major, the lower triangle
  for (int j = 0; j < d; ++j) {
    double* Lj = L + static_cast<ptrdiff_t>(j) * d;
    Lj[j] = options_.damping;
    std::fill(Lj + j + 1, Lj + d, 0.0);
  }
  // A = J W⁻¹ Jᵀ + λ I, group by group: with G = J[rows, dofs] gathered, the lower triangle
  // of A[rows, rows] gains T = Σ_k W⁻¹_k G(:, k) G(:, k)ᵀ.
  thread_local std::vector<double> scratch;
  const size_t need = static_cast<size_t>(max_group_rows_) * (max_group_rows_ + max_group_dofs_);
  if (scratch.size() < need) scratch.resize(need);
  double* G = scratch.data();
  double* T = G + static_cast<ptrdiff_t>(max_group_rows_) * max_group_dofs_;
  const double* J = ws->J.data();
  for (const DofGroup& g : groups_) {
    const int m = static_cast<int>(g.rows.size()), c = static_cast<int>(g.dofs.size());
    for (int k = 0; k < c; ++k) {
      const double* Jk = J + static_cast<ptrdiff_t>(g.dofs[k]) * d;
      double* Gk = G + k * m;
      for (int i = 0; i < m; ++i) Gk[i] = Jk[g.rows[i]];
    }
    std::fill(T, T + m * m, 0.0);
    for (int k = 0; k < c; ++k) {
      const double* Gk = G + k * m;
      for (int j = 0; j < m; ++j) {
        const double a = g.inverse_weights[k] * Gk[j];
        double* Tj = T + j * m;
        for (int i = j; i < m; ++i) Tj[i] += a * Gk[i];
      }
    }
    for (int j = 0; j < m; ++j) {
      double* Lj = L + static_cast<ptrdiff_t>(g.rows[j]) * d;
      const double* Tj = T + j * m;
      if (g.contiguous) {
        double* out = Lj + g.rows[0];
        for (int i = j; i < m; ++i) out[i] += Tj[i];
      } else {
        for (int i = j; i < m; ++i) Lj[g.rows[i]] += Tj[i];
      }
    }
  }
  // Cholesky, column by column (outer-product form); a pivot ≤ 0 leaves NaN.
  double* inv_diag = ws->inv_diag.data();
  for (int j = 0; j < d; ++j) {
    double* Lj = L + static_cast<ptrdiff_t>(j) * d;
    const double pivot = Lj[j];
    const double r = pivot > 0.0 ? std::sqrt(pivot) : std::numeric_limits<double>::quiet_NaN();
    Lj[j] = r;
    const double inv = 1.0 / r;
    inv_diag[j] = inv;
    for (int i = j + 1; i < d; ++i) Lj[i] *= inv;
    for (int k = j + 1; k < d; ++k) {
      double* Lk = L + static_cast<ptrdiff_t>(k) * d;
      const double a = Lj[k];
      for (int i = k; i < d; ++i) Lk[i] -= a * Lj[i];
    }
  }
}

void WholeBodyController::Linearize(const models::KinematicState& state,
                                    ControllerWorkspace* ws) const {
  if (ws->x.size() != task_.dim()) ws->Resize(task_.dim(), task_.num_dofs());
  task_.Evaluate(state, ws->x, &ws->J);
}

void WholeBodyController::Step(const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& x_next,
                               ControllerWorkspace* ws, Eigen::Ref<Eigen::VectorXd> q_next) const {
  // J# = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + λ I)⁻¹
  FactorGain(ws);
  task_.Difference(x_next, ws->x, ws->e);
  // Null-space joint-limit avoidance: −α (I − J# J) W⁻¹ ∂Hᵀ = −α (z − W⁻¹Jᵀ A⁻¹ J z), z = W⁻¹∂Hᵀ.
  limits_.Gradient(q, ws->z);
  ws->z.array() *= inverse_weights_.array();
  // y = A⁻¹ (e + α J z);  Δq = W⁻¹ Jᵀ y − α z   (A.2)
  ws->y = ws->e;
  ws->y.noalias() += options_.null_space_gain * (ws->J * ws->z);
  ws->SolveInPlace(ws->y);
  ws->dq.noalias() = ws->J.transpose() * ws->y;
  ws->dq = inverse_weights_.cwiseProduct(ws->dq) - options_.null_space_gain * ws->z;
  q_next = q + ws->dq;
}

}  // namespace fg::planning
