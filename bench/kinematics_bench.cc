// Kinematics benchmarks: FK + stacked 21-D task Jacobian of the paper's humanoid scenario, and
// FK + tip Jacobian of arm7 next to Orocos KDL (ChainFkSolverPos_recursive +
// ChainJntToJacSolver) on the same chain from the same URDF.
//
//   build/bench/kinematics_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>

#include "fg/models/kinematics.h"
#include "fg/models/scenario.h"
#include "fg/models/urdf_loader.h"

namespace {

using fg::models::KinematicModel;
using fg::models::KinematicState;

std::vector<Eigen::VectorXd> Configurations(const KinematicModel& model, int count) {
  std::mt19937 rng(7);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd q(model.num_dofs());
    for (int j = 0; j < model.num_dofs(); ++j) {
      const auto& d = model.dof(j);
      const double lo = d.limited ? d.lower : -0.5, hi = d.limited ? d.upper : 0.5;
      q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    qs.push_back(q);
  }
  return qs;
}

void BM_HumanoidFkAndTask21Jacobian(benchmark::State& bench) {
  const fg::models::Scenario scenario = fg::models::MakePaperBasketScenario("near");
  KinematicState state(scenario.model);
  const auto qs = Configurations(scenario.model, 64);
  Eigen::VectorXd x(scenario.task.dim());
  Eigen::MatrixXd J(scenario.task.dim(), scenario.model.num_dofs());
  size_t i = 0;
  for (auto _ : bench) {
    state.Update(qs[i++ % qs.size()]);
    scenario.task.Evaluate(state, x, &J);
    benchmark::DoNotOptimize(J.data());
  }
  bench.counters["task_dim"] = scenario.task.dim();
  bench.counters["dofs"] = scenario.model.num_dofs();
  bench.counters["bodies"] = scenario.model.num_bodies();
}
BENCHMARK(BM_HumanoidFkAndTask21Jacobian);

void BM_Arm7FkAndTipJacobian_Ours(benchmark::State& bench) {
  const KinematicModel model = fg::models::LoadUrdf(fg::models::ModelPath("arm7"));
  KinematicState state(model);
  const int palm = model.BodyIndex("palm");
  const auto qs = Configurations(model, 64);
  Eigen::MatrixXd J(6, model.num_dofs());
  size_t i = 0;
  for (auto _ : bench) {
    state.Update(qs[i++ % qs.size()]);
    state.FrameJacobian(palm, state.X_WB(palm).translation(), J);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_Arm7FkAndTipJacobian_Ours);

void BM_Arm7FkAndTipJacobian_Kdl(benchmark::State& bench) {
  const std::string path = fg::models::ModelPath("arm7");
  const KinematicModel model = fg::models::LoadUrdf(path);
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(path, tree)) {
    bench.SkipWithError("kdl_parser failed");
    return;
  }
  KDL::Chain chain;
  tree.getChain("base_link", "palm", chain);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  std::vector<KDL::JntArray> qs;
  for (const Eigen::VectorXd& q : Configurations(model, 64)) {
    KDL::JntArray qk(chain.getNrOfJoints());
    for (unsigned j = 0; j < chain.getNrOfJoints(); ++j) qk(j) = q[j];
    qs.push_back(qk);
  }
  KDL::Frame frame;
  KDL::Jacobian J(chain.getNrOfJoints());
  size_t i = 0;
  for (auto _ : bench) {
    const KDL::JntArray& q = qs[i++ % qs.size()];
    fk.JntToCart(q, frame);
    jac.JntToJac(q, J);
    benchmark::DoNotOptimize(J.data.data());
    benchmark::DoNotOptimize(&frame);
  }
}
BENCHMARK(BM_Arm7FkAndTipJacobian_Kdl);

}  // namespace

BENCHMARK_MAIN();
