// The planner on the paper's scenario: from the straight-line initialization the optimizer
// removes collisions and joint-limit violations and converges; bad problems give statuses.

#include "fg/planning/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include <iostream>
#include <limits>
#include <thread>

#include "fg/models/scenario.h"

namespace fg::planning {
namespace {

std::shared_ptr<const models::Scenario> Basket(const char* placement = "near") {
  return std::make_shared<const models::Scenario>(models::MakePaperBasketScenario(placement));
}

TEST(PlannerTest, PaperScenarioConvergesCollisionFree) {
  const PlanningProblem problem = MakeHandleTargetProblem(Basket());
  PlannerOptions options;
  const PlanResult result = Plan(problem, options);
  std::cout << ToString(result.status) << ": " << result.message << "\n";
  for (size_t i = 0; i < result.term_names.size(); ++i) {
    std::cout << "  " << result.term_names[i] << " " << result.history.front().terms[i] << " -> "
              << result.term_values[i] << "\n";
  }
  std::cout << "  iterations " << result.iterations << ", plan time " << result.plan_time_ms
            << " ms, forward " << result.forward_ms << " ms, backward " << result.backward_ms
            << " ms\n";
  ASSERT_EQ(result.status, PlanStatus::kSuccess) << result.message;
  EXPECT_GE(result.min_clearance_m, 0.0);
  EXPECT_LT(result.target_error, 0.01);
  // The reported clearance is the true minimum over every pair and step (the final rollout
  // skips pairs only where they cannot beat it): against every pair's full distance.
  {
    const models::Scenario& s = *problem.scenario;
    models::KinematicState state(s.model);
    std::vector<models::PairDistance> distances;
    double brute = std::numeric_limits<double>::infinity();
    std::string brute_pair;
    for (int t = 0; t < result.q_trajectory.cols(); ++t) {
      state.Update(result.q_trajectory.col(t));
      s.collision->ComputeDistances(state, &distances);
      for (const models::PairDistance& d : distances) {
        if (d.distance_m < brute) {
          brute = d.distance_m;
          brute_pair = s.pairs[static_cast<size_t>(d.pair)].name;
        }
      }
    }
    EXPECT_NEAR(result.min_clearance_m, brute, 1e-12);
    EXPECT_EQ(result.min_clearance_pair, brute_pair);
  }
  // The initialization collides; the optimum does not (collision term index 1).
  EXPECT_GT(result.history.front().terms[1], 0.0);
  EXPECT_LT(result.term_values[1], 0.1 * result.history.front().terms[1]);
  EXPECT_LT(result.cost, 0.2 * result.history.front().total);
  EXPECT_EQ(result.attractors.cols(), options.attractor.num_attractors);
  EXPECT_EQ(result.attractors.rows(), 21);
  EXPECT_EQ(result.q_trajectory.cols(), options.attractor.num_steps() + 1);
  // The coarse stage came first, the fine one polished; the records say which was which and
  // how feasible each iteration's motion was: the initialization is not, the end is.
  EXPECT_GT(result.coarse_iterations, 0);
  EXPECT_LT(result.coarse_iterations, result.iterations);
  ASSERT_EQ(static_cast<int>(result.history.size()), result.iterations + 1);
  for (const IterationRecord& rec : result.history) {
    EXPECT_EQ(rec.coarse, rec.iteration <= result.coarse_iterations) << rec.iteration;
  }
  EXPECT_FALSE(result.history.front().feasible);
  EXPECT_LT(result.history.front().min_clearance_m, 0.0);
  EXPECT_GT(result.history.front().limit_excess, 0.1);
  EXPECT_TRUE(result.history.back().feasible);
  EXPECT_GT(result.coarse_forward_ms, 0.0);
  EXPECT_LT(result.coarse_forward_ms, result.forward_ms);
}

// The cost terms on a second core (PlannerOptions::cost_helper) change the plan's time, not
// the plan: the same iterations, cost and motion to the bit as on one core.
TEST(PlannerTest, TheCostHelperLeavesThePlanAsItIs) {
  const PlanningProblem problem = MakeHandleTargetProblem(Basket("far"));
  PlannerOptions options;
  options.max_iterations = 40;
  options.cost_helper = CostHelperUse::kAlways;  // (also while other tests keep the cores busy)
  const PlanResult two = Plan(problem, options);
  if (std::thread::hardware_concurrency() >= 2) {
    EXPECT_EQ(two.cost_helper_passes, two.forward_passes + two.coarse_forward_passes);
  }
  options.cost_helper = CostHelperUse::kNever;
  const PlanResult one = Plan(problem, options);
  EXPECT_EQ(one.cost_helper_passes, 0);
  EXPECT_EQ(two.iterations, one.iterations);
  EXPECT_EQ(two.cost, one.cost);
  EXPECT_TRUE(two.attractors == one.attractors);
  EXPECT_TRUE(two.q_trajectory == one.q_trajectory);
  EXPECT_EQ(two.min_clearance_m, one.min_clearance_m);
  std::cout << "one core " << one.plan_time_ms << " ms, costs beside the dynamics " << two.plan_time_ms << " ms\n";
}

// Fine only (coarse_factor 1) reaches a collision-free motion to the target as well.
TEST(PlannerTest, FineOnlyPlanSucceeds) {
  const PlanningProblem problem = MakeHandleTargetProblem(Basket());
  PlannerOptions options;
  options.coarse_factor = 1;
  const PlanResult result = Plan(problem, options);
  ASSERT_EQ(result.status, PlanStatus::kSuccess) << result.message;
  EXPECT_EQ(result.coarse_iterations, 0);
  for (const IterationRecord& rec : result.history) EXPECT_FALSE(rec.coarse);
  EXPECT_GE(result.min_clearance_m, 0.0);
}

// A warm start (PlanningProblem::initial_attractors): from a plan's own optimized attractors the
// optimization starts at that plan's motion, so it begins at (about) the plan's cost instead of
// the linear initialization's and converges in a fraction of the iterations, to no worse.
TEST(PlannerTest, WarmStartBeginsAtTheGivenAttractors) {
  const PlanningProblem problem = MakeHandleTargetProblem(Basket());
  const PlanResult cold = Plan(problem, PlannerOptions{});
  ASSERT_EQ(cold.status, PlanStatus::kSuccess) << cold.message;
  PlanningProblem warm_problem = problem;
  warm_problem.initial_attractors = cold.attractors;
  PlannerOptions fine_only;
  fine_only.coarse_factor = 1;  // the start is the fine rollout's optimum already
  const PlanResult warm = Plan(warm_problem, fine_only);
  std::cout << "cold: " << cold.iterations << " iterations, cost " << cold.cost << "; warm: " << warm.iterations
            << " iterations, cost " << warm.cost << " (from " << warm.history.front().total << ")\n";
  ASSERT_EQ(warm.status, PlanStatus::kSuccess) << warm.message;
  ASSERT_FALSE(warm.history.empty());
  EXPECT_NEAR(warm.history.front().total, cold.cost, 1e-9 * std::max(1.0, std::abs(cold.cost)));
  EXPECT_GT(cold.history.front().total, 10.0 * cold.cost);  // the linear start is far worse
  EXPECT_LE(warm.cost, cold.cost + 1e-12);
  EXPECT_LT(warm.iterations, cold.iterations / 2);
  // Attractors of another shape, or not finite, are refused, naming them.
  warm_problem.initial_attractors = cold.attractors.leftCols(cold.attractors.cols() - 1);
  PlanResult bad = Plan(warm_problem, PlannerOptions{});
  EXPECT_EQ(bad.status, PlanStatus::kInvalidInput);
  EXPECT_NE(bad.message.find("initial attractors"), std::string::npos) << bad.message;
  warm_problem.initial_attractors = cold.attractors;
  warm_problem.initial_attractors(0, 0) = std::nan("");
  EXPECT_EQ(Plan(warm_problem, PlannerOptions{}).status, PlanStatus::kInvalidInput);
}

TEST(PlannerTest, InvalidOptionsAreReported) {
  const PlanningProblem problem = MakeHandleTargetProblem(Basket());
  PlannerOptions options;
  options.attractor.num_attractors = 0;
  PlanResult r = Plan(problem, options);
  EXPECT_EQ(r.status, PlanStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("num_attractors"), std::string::npos) << r.message;
  options = PlannerOptions{};
  options.weights.collision = -1.0;
  r = Plan(problem, options);
  EXPECT_EQ(r.status, PlanStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("collision"), std::string::npos) << r.message;
  options = PlannerOptions{};
  options.time_budget_s = std::nan("");
  EXPECT_EQ(Plan(problem, options).status, PlanStatus::kInvalidOptions);
}

TEST(PlannerTest, InvalidInputIsReported) {
  PlanningProblem problem = MakeHandleTargetProblem(Basket());
  problem.q_start.resize(3);
  EXPECT_EQ(Plan(problem, PlannerOptions{}).status, PlanStatus::kInvalidInput);
  problem = MakeHandleTargetProblem(Basket());
  problem.q_start[0] = std::nan("");
  EXPECT_EQ(Plan(problem, PlannerOptions{}).status, PlanStatus::kInvalidInput);
  problem = MakeHandleTargetProblem(Basket());
  problem.target[0] = INFINITY;
  EXPECT_EQ(Plan(problem, PlannerOptions{}).status, PlanStatus::kInvalidInput);
  problem.scenario = nullptr;
  EXPECT_EQ(Plan(problem, PlannerOptions{}).status, PlanStatus::kInvalidInput);
}

TEST(PlannerTest, StartInCollisionIsReported) {
  PlanningProblem problem = MakeHandleTargetProblem(Basket());
  // Walk the robot into the table.
  problem.q_start[problem.scenario->model.DofIndex("base_x")] += 0.5;
  const PlanResult r = Plan(problem, PlannerOptions{});
  EXPECT_EQ(r.status, PlanStatus::kStartInCollision) << r.message;
  EXPECT_NE(r.message.find("penetrates pair"), std::string::npos) << r.message;
}

// A start a little beyond a joint's limit (as encoders report it; the service accepts 0.05)
// answers for moving farther, not for where it starts: the left arm's shoulder 0.04 rad over,
// the reach with the right arm succeeds (it was not_converged, "exceeds its limit by 0.04").
TEST(PlannerTest, AStartBeyondALimitIsNotTheMotionsExcess) {
  PlanningProblem problem = MakeHandleTargetProblem(Basket());
  const models::KinematicModel& m = problem.scenario->model;
  const int yaw = m.DofIndex("l_shoulder_yaw");
  problem.q_start[yaw] = m.dof(yaw).upper + 0.04;
  const PlanResult r = Plan(problem, PlannerOptions{});
  EXPECT_EQ(r.status, PlanStatus::kSuccess) << r.message;
  EXPECT_EQ(r.message.find("exceeds its limit"), std::string::npos) << r.message;
}

// One attractor and a pregrasp: no room for the pregrasp between (its split read a 0 / 0 and
// started the reference at the pregrasp): straight from the start to the goal.
TEST(PlannerTest, OneAttractorGoesStraightToTheGoal) {
  const PlanningProblem problem = MakeHandleTargetProblem(Basket());
  ASSERT_GT(problem.x_pregrasp.size(), 0);
  PlannerOptions options;
  options.attractor.num_attractors = 1;
  options.max_iterations = 3;
  const PlanResult r = Plan(problem, options);
  ASSERT_GT(r.q_trajectory.cols(), 1) << r.message;
  EXPECT_TRUE(r.attractors.allFinite());
  EXPECT_TRUE(r.q_trajectory.allFinite());
  EXPECT_LT((r.q_trajectory.col(0) - problem.q_start).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PlannerTest, TargetOutOfReachIsReported) {
  PlanningProblem problem = MakeHandleTargetProblem(Basket());
  problem.target[0] += 3.0;  // 3 m beyond the basket
  const PlanResult r = Plan(problem, PlannerOptions{});
  EXPECT_EQ(r.status, PlanStatus::kTargetOutOfReach) << r.message;
}

TEST(PlannerTest, TimeBudgetReturnsBestSoFar) {
  const PlanningProblem problem = MakeHandleTargetProblem(Basket());
  PlannerOptions options;
  options.time_budget_s = 0.05;
  const PlanResult r = Plan(problem, options);
  EXPECT_EQ(r.status, PlanStatus::kTimeout) << r.message;
  EXPECT_GE(r.iterations, 0);
  EXPECT_EQ(r.q_trajectory.cols(), options.attractor.num_steps() + 1);
  EXPECT_LE(r.cost, r.history.front().total);
  EXPECT_LT(r.plan_time_ms, 2000.0);
}

// A long movement (60 s, 6000 steps: ~0.1 s a rollout) keeps a short budget too: the line
// search tries no step past it and no fine stage starts past it (an iteration ran up to twenty
// rollouts unchecked). Printed: how far past the budget it answered.
TEST(PlannerTest, TimeBudgetHoldsForALongMovement) {
  const PlanningProblem problem = MakeHandleTargetProblem(Basket());
  PlannerOptions options;
  options.attractor.duration_s = 60.0;
  options.time_budget_s = 0.2;
  const PlanResult r = Plan(problem, options);
  EXPECT_EQ(r.status, PlanStatus::kTimeout) << r.message;
  std::printf("[ budget ] 0.2 s for a 60 s movement: answered after %.0f ms, %d iterations, %d + %d passes\n",
              r.plan_time_ms, r.iterations, r.coarse_forward_passes, r.forward_passes);
  // The set-up, the pass under way when the budget ran out and the final rollout: a few
  // rollouts past it, not tens.
  EXPECT_LT(r.plan_time_ms, 200.0 + 8 * std::max(1.0, r.forward_ms)) << r.forward_ms << " ms a fine pass";
}

TEST(PlannerTest, CancelStopsTheOptimization) {
  const PlanningProblem problem = MakeHandleTargetProblem(Basket());
  int calls = 0;
  const PlanResult r = Plan(problem, PlannerOptions{}, [&] { return ++calls > 2; });
  EXPECT_EQ(r.status, PlanStatus::kCancelled);
  EXPECT_LE(r.iterations, 3);
}

}  // namespace
}  // namespace fg::planning
