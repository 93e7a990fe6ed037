// The whole-body controller's step (A.2) against the dense formula it implements:
// Δq = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + λ I)⁻¹ (e + α J z) − α z, z = W⁻¹ ∂Hᵀ. The controller sums
// J W⁻¹ Jᵀ over the DoF groups that move the same task rows and factors it itself.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "fg/models/scenario.h"
#include "fg/planning/controller.h"

namespace fg::planning {
namespace {

TEST(ControllerTest, StepEqualsTheDenseDampedPseudoInverse) {
  const models::Scenario s = models::MakePaperBasketScenario("near");
  const models::KinematicModel& m = s.model;
  const int n = m.num_dofs(), d = s.task.dim();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> weight(0.5, 2.0), unit(-1.0, 1.0);
  ControllerOptions options;
  options.inverse_weights.resize(n);
  for (int k = 0; k < n; ++k) options.inverse_weights[k] = weight(rng);
  for (const int f : s.finger_dofs) options.inverse_weights[f] = 0.0;  // locked out, as planned
  const WholeBodyController controller(m, s.task, options);
  models::KinematicState state(m);
  ControllerWorkspace ws;
  ws.Resize(d, n);
  double worst_dq = 0.0, worst_factor = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = s.q_start;
    for (int k = 0; k < n; ++k) q[k] += 0.2 * unit(rng);
    state.Update(q);
    controller.Linearize(state, &ws);
    Eigen::VectorXd x_next = ws.x;
    for (int i = 0; i < d; ++i) x_next[i] += 0.01 * unit(rng);
    Eigen::VectorXd q_next(n);
    controller.Step(q, x_next, &ws, q_next);

    const Eigen::VectorXd& w = controller.inverse_weights();
    const Eigen::MatrixXd A = ws.J * w.asDiagonal() * ws.J.transpose() +
                              options.damping * Eigen::MatrixXd::Identity(d, d);
    const Eigen::LLT<Eigen::MatrixXd> llt(A);
    ASSERT_EQ(llt.info(), Eigen::Success);
    const Eigen::VectorXd y = llt.solve(ws.e + options.null_space_gain * (ws.J * ws.z));
    const Eigen::VectorXd dq = w.asDiagonal() * (ws.J.transpose() * y) - options.null_space_gain * ws.z;
    worst_dq = std::max(worst_dq, (dq - ws.dq).cwiseAbs().maxCoeff() / dq.cwiseAbs().maxCoeff());
    EXPECT_LT((q_next - (q + dq)).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + dq.cwiseAbs().maxCoeff()));
    // The factor: L Lᵀ = A, and the solve with it is A⁻¹.
    const Eigen::MatrixXd L = ws.L.triangularView<Eigen::Lower>();
    worst_factor = std::max(worst_factor, (L * L.transpose() - A).cwiseAbs().maxCoeff() / A.cwiseAbs().maxCoeff());
    Eigen::VectorXd v = Eigen::VectorXd::NullaryExpr(d, [&] { return unit(rng); });
    const Eigen::VectorXd expected = llt.solve(v);
    ws.SolveInPlace(v);
    EXPECT_LT((v - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff());
  }
  std::cout << "relative error: step " << worst_dq << ", factor " << worst_factor << "\n";
  EXPECT_LT(worst_dq, 1e-9);
  EXPECT_LT(worst_factor, 1e-12);
}

// The rows a DoF group is summed over must hold every non-zero of J: at random postures each
// row's Jacobian is zero outside TaskVector::row_dofs, and the structure is there to use (the
// paper task's rows depend on fewer than all DoFs on average).
TEST(ControllerTest, TaskRowsDependOnlyOnTheirRowDofs) {
  const models::Scenario s = models::MakePaperBasketScenario("near");
  const models::KinematicModel& m = s.model;
  const int n = m.num_dofs(), d = s.task.dim();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  models::KinematicState state(m);
  Eigen::VectorXd x(d);
  Eigen::MatrixXd J;
  double mean_dofs = 0.0;
  for (int i = 0; i < d; ++i) mean_dofs += static_cast<double>(s.task.row_dofs(i).size()) / d;
  std::cout << "task rows depend on " << mean_dofs << " of " << n << " DoFs on average\n";
  EXPECT_LT(mean_dofs, 0.75 * n);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = s.q_start;
    for (int k = 0; k < n; ++k) q[k] += 0.5 * unit(rng);
    state.Update(q);
    s.task.Evaluate(state, x, &J);
    for (int i = 0; i < d; ++i) {
      std::vector<bool> in(static_cast<size_t>(n), false);
      for (const int k : s.task.row_dofs(i)) in[static_cast<size_t>(k)] = true;
      for (int k = 0; k < n; ++k) {
        if (!in[static_cast<size_t>(k)]) {
          EXPECT_EQ(J(i, k), 0.0) << "row " << i << ", DoF " << m.dof(k).name;
        }
      }
    }
  }
}

}  // namespace
}  // namespace fg::planning
