// Planner benchmarks on the paper's scenario (21-D task, K = 12, 3 s at 10 ms, ~30 collision
// pairs): the whole plan, one forward pass (rollout + costs, with and without gradient
// bookkeeping), one backward pass in each gradient mode, and the collision queries alone.
//
//   build/bench/planning_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include "fg/models/scenario.h"
#include "fg/models/urdf_loader.h"
#include "fg/models/kinematics.h"
#include "fg/planning/grasp_planner.h"
#include "fg/planning/grasp_quality.h"
#include "fg/planning/grasp_sampler.h"
#include "fg/planning/planner.h"
#include "fg/planning/rollout.h"

namespace {

using namespace fg;

std::shared_ptr<const models::Scenario> Scenario() {
  static auto s = std::make_shared<const models::Scenario>(models::MakePaperBasketScenario("near"));
  return s;
}

// The benchmark's loop over Plan(problem, options); @returns the last plan.
planning::PlanResult TimedPlans(benchmark::State& bench, const planning::PlanningProblem& problem,
                                const planning::PlannerOptions& options) {
  planning::PlanResult result;
  for (auto _ : bench) {
    result = planning::Plan(problem, options);
    benchmark::DoNotOptimize(static_cast<const planning::PlanResult&>(result));
  }
  return result;
}

void BM_PlanPaperBasket(benchmark::State& bench) {
  const planning::PlanningProblem problem = planning::MakeHandleTargetProblem(Scenario());
  planning::PlannerOptions options;
  options.optimizer = static_cast<planning::OptimizerType>(bench.range(0));
  options.gradient = static_cast<planning::GradientMode>(bench.range(1));
  options.coarse_factor = static_cast<int>(bench.range(2));
  if (bench.range(3) >= 0) options.polish_gradient = static_cast<planning::GradientMode>(bench.range(3));
  const planning::PlanResult result = TimedPlans(bench, problem, options);
  bench.counters["iterations"] = result.iterations;
  bench.counters["cost"] = result.cost;
  bench.counters["success"] = result.status == planning::PlanStatus::kSuccess;
  bench.counters["forward_ms"] = result.forward_ms;
  bench.counters["backward_ms"] = result.backward_ms;
  bench.counters["coarse_iterations"] = result.coarse_iterations;
  bench.counters["coarse_forward_ms"] = result.coarse_forward_ms;
  bench.counters["coarse_backward_ms"] = result.coarse_backward_ms;
  // The passes each stage ran (line-search trials included): the work, independent of the
  // machine's speed.
  bench.counters["forward_passes"] = result.forward_passes;
  bench.counters["backward_passes"] = result.backward_passes;
  bench.counters["coarse_forward_passes"] = result.coarse_forward_passes;
  bench.counters["coarse_backward_passes"] = result.coarse_backward_passes;
  bench.counters["min_clearance_mm"] = result.min_clearance_m * 1e3;
  // Set-up: checks, rollouts built, the initial attractors' cost and gradient (record 0).
  bench.counters["setup_ms"] = result.history.empty() ? 0.0 : result.history.front().time_ms;
  bench.SetLabel(std::string(planning::ToString(options.optimizer)) + "/" +
                 planning::ToString(options.gradient) + "/coarse " + std::to_string(options.coarse_factor) +
                 (options.coarse_factor > 1 ? std::string("/polish ") + planning::ToString(options.polish_gradient) : ""));
}
// Arguments: optimizer (0 RPROP, 1 L-BFGS), gradient (0 exact, 1 first order), coarse factor,
// the polish's gradient (0 exact, 1 first order, −1 the default).
BENCHMARK(BM_PlanPaperBasket)
    ->Args({0, 0, 1, -1})
    ->Args({0, 0, 2, -1})
    ->Args({0, 0, 4, -1})
    ->Args({0, 1, 1, -1})
    ->Args({1, 0, 1, -1})
    ->Args({1, 0, 4, 0})
    ->Args({1, 0, 4, -1})
    ->Args({1, 1, 1, -1})
    ->Unit(benchmark::kMillisecond);

// The default plan on one core and with the cost terms on a second (PlannerOptions::
// cost_helper): the same plan, the time. Argument: the helper used.
void BM_PlanPaperBasketCores(benchmark::State& bench) {
  const planning::PlanningProblem problem = planning::MakeHandleTargetProblem(Scenario());
  planning::PlannerOptions options;
  options.cost_helper = bench.range(0) != 0 ? planning::CostHelperUse::kAlways : planning::CostHelperUse::kNever;
  const planning::PlanResult result = TimedPlans(bench, problem, options);
  bench.counters["cost"] = result.cost;
  bench.counters["iterations"] = result.iterations;
  bench.counters["cost_helper_passes"] = result.cost_helper_passes;
  bench.SetLabel(bench.range(0) != 0 ? "costs beside the dynamics (two cores)" : "one core");
}
BENCHMARK(BM_PlanPaperBasketCores)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The trivial plan of dds_bench (one attractor, two control steps, one iteration): what
// Plan() costs besides the optimization itself, the service's per-request overhead.
void TrivialPlans(benchmark::State& bench, std::shared_ptr<const models::Scenario> scenario) {
  const planning::PlanningProblem problem = planning::MakeHandleTargetProblem(std::move(scenario));
  planning::PlannerOptions options;
  options.max_iterations = 1;
  options.attractor.num_attractors = 1;
  options.attractor.duration_s = 0.02;
  const planning::PlanResult result = TimedPlans(bench, problem, options);
  bench.counters["forward_ms"] = result.forward_ms;
  bench.counters["backward_ms"] = result.backward_ms;
}
void BM_PlanTrivial(benchmark::State& bench) { TrivialPlans(bench, Scenario()); }
BENCHMARK(BM_PlanTrivial)->Unit(benchmark::kMicrosecond);
// The same on the arm7 (7 arm DoF and a hand, its scene near the mug).
void BM_PlanTrivialArm7(benchmark::State& bench) {
  static const auto arm7 = std::make_shared<const models::Scenario>(models::MakeScenario("arm7-mug", "near"));
  TrivialPlans(bench, arm7);
}
BENCHMARK(BM_PlanTrivialArm7)->Unit(benchmark::kMicrosecond);

// Note: benchmark 1.7.1's DoNotOptimize(double&) (an in-out asm operand) hands back a clobbered
// value with GCC 12 (the plan's cost read 0 after the loop); results are passed by const
// reference (an input operand) here.

// A rollout with the same terms as the planner's, for pass-level timings.
struct Passes {
  planning::PlanningProblem problem = planning::MakeHandleTargetProblem(Scenario());
  std::unique_ptr<planning::Rollout> rollout;
  Eigen::MatrixXd attractors;
  explicit Passes(bool collisions = true) {
    const auto& s = *problem.scenario;
    planning::PlannerOptions o;
    o.controller.inverse_weights = Eigen::VectorXd::Ones(s.model.num_dofs());
    for (const int f : s.finger_dofs) o.controller.inverse_weights[f] = 0.0;
    std::vector<std::unique_ptr<planning::CostTerm>> terms;
    terms.push_back(std::make_unique<planning::TargetCost>(s.task, problem.target_rows, problem.target,
                                                           problem.target_row_weights, 1e3));
    if (collisions) {
      terms.push_back(std::make_unique<planning::CollisionCost>(
          s.model, std::make_shared<const models::CollisionModel>(s.model, s.pairs), 1e3));
    }
    terms.push_back(std::make_unique<planning::JointLimitCost>(s.model, 0.05, 1.0));
    terms.push_back(std::make_unique<planning::TrajectoryLengthCost>(1.0));
    terms.push_back(std::make_unique<planning::FinalVelocityCost>(1.0));
    rollout = std::make_unique<planning::Rollout>(
        s.model, planning::WholeBodyController(s.model, s.task, o.controller), o.attractor,
        std::move(terms));
    const Eigen::VectorXd x0 = rollout->TaskState(problem.q_start);
    Eigen::VectorXd goal = x0;
    for (size_t i = 0; i < problem.target_rows.size(); ++i) goal[problem.target_rows[i]] = problem.target[i];
    attractors = planning::LinearAttractors(x0, goal, o.attractor.num_attractors);
  }
  // The attractors the default planner converges to (x*_0 stays the start task state).
  void AtOptimum() {
    const planning::PlanResult r = planning::Plan(problem, planning::PlannerOptions{});
    attractors.rightCols(r.attractors.cols()) = r.attractors;
  }
};

// Arguments: gradient bookkeeping, collision term, at the optimum (else the linear
// initialization, which collides), the cost terms beside the dynamics on a second core.
void BM_ForwardPass(benchmark::State& bench) {
  Passes p(bench.range(1) != 0);
  if (bench.range(2) != 0) p.AtOptimum();
  const bool gradient = bench.range(0) != 0;
  p.rollout->set_cost_helper(bench.range(3) != 0 ? planning::CostHelperUse::kAlways : planning::CostHelperUse::kNever);
  for (auto _ : bench) benchmark::DoNotOptimize(p.rollout->Forward(p.problem.q_start, p.attractors, gradient));
  bench.SetLabel(std::string(gradient ? "with" : "without") + " gradient bookkeeping, " +
                 (bench.range(1) ? "with" : "without") + " collision term, " +
                 (bench.range(2) ? "at the optimum" : "at the linear initialization") +
                 (bench.range(3) ? ", costs on a second core" : ", one core"));
}
BENCHMARK(BM_ForwardPass)
    ->Args({0, 1, 0, 0})
    ->Args({1, 1, 0, 0})
    ->Args({1, 1, 0, 1})
    ->Args({1, 0, 0, 0})
    ->Args({1, 1, 1, 0})
    ->Args({1, 1, 1, 1})
    ->Args({1, 0, 1, 0})
    ->Unit(benchmark::kMillisecond);

void BM_BackwardPass(benchmark::State& bench) {
  Passes p;
  p.rollout->Forward(p.problem.q_start, p.attractors, true);
  const auto mode = static_cast<planning::GradientMode>(bench.range(0));
  Eigen::MatrixXd grad;
  for (auto _ : bench) {
    p.rollout->Backward(mode, &grad);
    benchmark::DoNotOptimize(grad.data());
  }
  bench.SetLabel(planning::ToString(mode));
}
BENCHMARK(BM_BackwardPass)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_CollisionDistancesOneStep(benchmark::State& bench) {
  const auto& s = *Scenario();
  const models::CollisionModel collision(s.model, s.pairs);
  models::KinematicState state(s.model);
  state.Update(s.q_start);
  std::vector<models::PairDistance> out;
  for (auto _ : bench) {
    collision.ComputeDistances(state, &out);
    benchmark::DoNotOptimize(out.data());
  }
  bench.counters["pairs"] = collision.num_pairs();
}
BENCHMARK(BM_CollisionDistancesOneStep)->Unit(benchmark::kMicrosecond);

// Task-map acquisition (II-A): 1000 valid grasps of the humanoid's hand on the basket's
// handle bars, on every core.
void BM_SampleGraspsBasket1000(benchmark::State& bench) {
  planning::GraspSamplerOptions o;
  o.num_samples = 1000;
  o.sample_bodies = {"handle_top", "handle_left", "handle_right"};
  o.threads = static_cast<int>(bench.range(0));
  planning::GraspSamplingResult r;
  for (auto _ : bench) {
    r = planning::SampleGrasps(planning::HumanoidRightHand(), models::ModelPath("basket"), o);
    benchmark::DoNotOptimize(r.samples.data());
  }
  int closure = 0;
  for (const auto& s : r.samples) closure += s.quality.force_closure();
  bench.counters["valid"] = static_cast<double>(r.samples.size());
  bench.counters["attempts"] = r.attempts;
  bench.counters["valid_ratio"] = static_cast<double>(r.samples.size()) / std::max(1, r.attempts);
  bench.counters["force_closure"] = closure;
}
BENCHMARK(BM_SampleGraspsBasket1000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The grasp check PlanGrasp runs on a final posture (TaskMapPlanOptions::grasp_check, the soft
// pads: torsional friction 5 mm): the humanoid's hand closed at a palm pose on the basket and
// the force closure of its contacts. Over the first 16 of 64 sampled grasps' palm poses, in turn;
// BM_GraspQualityOfCheck the force-closure part alone (the 6-D wrench hull, qhull) on their
// contacts: most of the check (measured 14.9 of 16.5 ms, 58 wrenches, 1314 facets).
struct CheckPoses {
  std::unique_ptr<planning::GraspEvaluator> evaluator;
  std::vector<Eigen::Isometry3d> X_OP;
  std::vector<std::vector<planning::GraspContact>> contacts;
};
CheckPoses MakeCheckPoses(const models::Scenario& s, const planning::HandSpec& hand,
                          const std::string& object, std::vector<std::string> sample_bodies) {
  CheckPoses p;
  models::KinematicState state(s.model);
  state.Update(s.q_start);
  const planning::GraspSamplerOptions check = planning::TaskMapPlanOptions::SoftPadCheck();
  p.evaluator = std::make_unique<planning::GraspEvaluator>(
      hand, planning::GraspEvaluator::ObjectParts(state, s.object), check);
  planning::GraspSamplerOptions o = check;
  o.num_samples = 64;
  o.sample_bodies = std::move(sample_bodies);
  const planning::GraspSamplingResult r = planning::SampleGrasps(hand, models::ModelPath(object), o);
  for (size_t i = 0; i < r.samples.size() && p.X_OP.size() < 16; ++i) {
    p.X_OP.push_back(r.samples[i].X_OP);
    p.contacts.push_back(r.samples[i].contacts);
  }
  return p;
}
const CheckPoses& GraspCheckPoses() {
  static const CheckPoses poses = MakeCheckPoses(*Scenario(), planning::HumanoidRightHand(), "basket",
                                                 {"handle_top", "handle_left", "handle_right"});
  return poses;
}
// The arm7's three-fingered hand on the mug (its scene near), as PlanGrasp checks it there.
const CheckPoses& Arm7MugCheckPoses() {
  static const CheckPoses poses =
      MakeCheckPoses(models::MakeScenario("arm7-mug", "near"), planning::Arm7Hand(), "mug", {});
  return poses;
}

void GraspChecks(benchmark::State& bench, const CheckPoses& p) {
  size_t i = 0;
  int closure = 0, checks = 0;
  for (auto _ : bench) {
    planning::GraspSample grasp;
    const std::string why = p.evaluator->Evaluate(p.X_OP[i++ % p.X_OP.size()], &grasp);
    closure += why.empty() && grasp.quality.force_closure();
    ++checks;
  }
  bench.counters["force_closure_ratio"] = static_cast<double>(closure) / std::max(1, checks);
}
void BM_GraspCheck(benchmark::State& bench) { GraspChecks(bench, GraspCheckPoses()); }
BENCHMARK(BM_GraspCheck)->Unit(benchmark::kMillisecond);
void BM_GraspCheckArm7Mug(benchmark::State& bench) { GraspChecks(bench, Arm7MugCheckPoses()); }
BENCHMARK(BM_GraspCheckArm7Mug)->Unit(benchmark::kMillisecond);

// The same poses closed without scoring (GraspEvaluator::Contacts: the planner's goal check).
void GraspContacts(benchmark::State& bench, const CheckPoses& p) {
  size_t i = 0;
  double contacts = 0;
  for (auto _ : bench) {
    planning::GraspSample grasp;
    if (p.evaluator->Contacts(p.X_OP[i++ % p.X_OP.size()], &grasp).empty()) contacts += grasp.contacts.size();
  }
  bench.counters["contacts"] = benchmark::Counter(contacts, benchmark::Counter::kAvgIterations);
}
void BM_GraspContactsOfCheck(benchmark::State& bench) { GraspContacts(bench, GraspCheckPoses()); }
BENCHMARK(BM_GraspContactsOfCheck)->Unit(benchmark::kMillisecond);
void BM_GraspContactsOfCheckArm7Mug(benchmark::State& bench) { GraspContacts(bench, Arm7MugCheckPoses()); }
BENCHMARK(BM_GraspContactsOfCheckArm7Mug)->Unit(benchmark::kMillisecond);

void GraspQualities(benchmark::State& bench, const CheckPoses& p) {
  const planning::GraspQualityOptions options = planning::TaskMapPlanOptions::SoftPadCheck().quality;
  size_t i = 0;
  double wrenches = 0, facets = 0, joggled = 0;
  for (auto _ : bench) {
    const planning::GraspQuality q = planning::EvaluateGraspQuality(p.contacts[i++ % p.contacts.size()], options);
    wrenches += q.num_wrenches;
    facets += q.num_facets;
    joggled += q.joggled;
  }
  bench.counters["joggled"] = benchmark::Counter(joggled, benchmark::Counter::kAvgIterations);
  bench.counters["wrenches"] = benchmark::Counter(wrenches, benchmark::Counter::kAvgIterations);
  bench.counters["facets"] = benchmark::Counter(facets, benchmark::Counter::kAvgIterations);
}
void BM_GraspQualityOfCheck(benchmark::State& bench) { GraspQualities(bench, GraspCheckPoses()); }
BENCHMARK(BM_GraspQualityOfCheck)->Unit(benchmark::kMillisecond);
void BM_GraspQualityOfCheckArm7Mug(benchmark::State& bench) { GraspQualities(bench, Arm7MugCheckPoses()); }
BENCHMARK(BM_GraspQualityOfCheckArm7Mug)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
