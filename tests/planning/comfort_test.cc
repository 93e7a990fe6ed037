// End-state comfort (III-B): reachable goals are solved and rated, unreachable ones say why,
// and the most comfortable reachable goal is chosen.

#include "fg/planning/comfort.h"

#include <gtest/gtest.h>

#include "fg/models/error.h"

namespace fg::planning {
namespace {

// The handle's top bar, 10 cm below it, and 1.5 m away (out of reach).
std::vector<GoalCandidate> ThreeGoals(const PlanningProblem& problem) {
  GoalCandidate bar{"top bar", problem.target};
  GoalCandidate lower = bar;
  lower.name = "10 cm lower";
  lower.target[2] -= 0.10;
  GoalCandidate far = bar;
  far.name = "1.5 m away";
  far.target[0] += 1.5;
  return {bar, lower, far};
}

TEST(ComfortTest, RatesReachableAndUnreachableGoals) {
  auto scenario = std::make_shared<const models::Scenario>(models::MakePaperBasketScenario("near"));
  const PlanningProblem problem = MakeHandleTargetProblem(scenario);
  const std::vector<ComfortResult> r = EvaluateEndStateComfort(problem, ThreeGoals(problem), PlannerOptions{});
  ASSERT_EQ(r.size(), 3u);
  for (const auto& c : r) {
    std::cout << c.name << ": reachable " << c.reachable << ", comfort " << c.comfort << ", residual "
              << c.residual << " after " << c.iterations << " steps " << c.why << "\n";
  }
  EXPECT_TRUE(r[0].reachable) << r[0].why;
  EXPECT_LT(r[0].residual, 5e-3);
  EXPECT_GT(r[0].comfort, 0.0);
  EXPECT_FALSE(r[2].reachable);
  EXPECT_FALSE(r[2].why.empty());
  const int best = MostComfortable(r);
  ASSERT_GE(best, 0);
  EXPECT_TRUE(r[best].reachable);
  for (const auto& c : r) {
    if (c.reachable) {
      EXPECT_LE(r[best].comfort, c.comfort);
    }
  }
  // The goal posture realizes the goal: its task state has the target rows at the target.
  for (size_t i = 0; i < problem.target_rows.size(); ++i) {
    EXPECT_NEAR(r[0].x_goal[problem.target_rows[i]], problem.target[i], 0.05);
  }
}

// A goal out of reach is given up on once its residual stops falling fast enough to reach the
// tolerance in the steps left (IkOptions::stall_window), long before the step limit; the
// reachable goals come out the same to the bit as without giving up.
TEST(ComfortTest, UnreachableGoalsAreGivenUpEarly) {
  auto scenario = std::make_shared<const models::Scenario>(models::MakePaperBasketScenario("near"));
  const PlanningProblem problem = MakeHandleTargetProblem(scenario);
  const std::vector<GoalCandidate> goals = ThreeGoals(problem);
  IkOptions patient;
  patient.stall_window = 0;
  const std::vector<ComfortResult> all = EvaluateEndStateComfort(problem, goals, PlannerOptions{}, patient);
  const std::vector<ComfortResult> r = EvaluateEndStateComfort(problem, goals, PlannerOptions{});
  ASSERT_EQ(r.size(), 3u);
  std::cout << "out of reach: " << all[2].iterations << " steps without giving up, " << r[2].iterations
            << " with: " << r[2].why << "\n";
  EXPECT_EQ(all[2].iterations, IkOptions{}.max_iterations);
  EXPECT_FALSE(r[2].reachable);
  EXPECT_LT(r[2].iterations, IkOptions{}.max_iterations / 4);
  EXPECT_NE(r[2].why.find("stopped falling"), std::string::npos) << r[2].why;
  for (size_t i = 0; i < r.size(); ++i) {
    if (!all[i].reachable) continue;
    EXPECT_TRUE(r[i].reachable) << r[i].name << ": " << r[i].why;
    EXPECT_EQ(r[i].iterations, all[i].iterations) << r[i].name;
    EXPECT_EQ(r[i].q_goal, all[i].q_goal) << r[i].name;
    EXPECT_EQ(r[i].comfort, all[i].comfort) << r[i].name;
  }
  IkOptions bad;
  bad.stall_window = -1;
  EXPECT_THROW(EvaluateEndStateComfort(problem, {goals[0]}, PlannerOptions{}, bad), InputError);
}

TEST(ComfortTest, RejectsMisSizedCandidates) {
  auto scenario = std::make_shared<const models::Scenario>(models::MakePaperBasketScenario("near"));
  const PlanningProblem problem = MakeHandleTargetProblem(scenario);
  EXPECT_THROW(EvaluateEndStateComfort(problem, {{"bad", Eigen::VectorXd::Zero(2)}}, PlannerOptions{}),
               InputError);
  IkOptions ik;
  ik.gain = 0.0;
  EXPECT_THROW(EvaluateEndStateComfort(problem, {}, PlannerOptions{}, ik), InputError);
  ik = IkOptions{};
  ik.threads = -1;
  EXPECT_THROW(EvaluateEndStateComfort(problem, {}, PlannerOptions{}, ik), InputError);
  // Mis-sized among good ones, on several threads: refused the same, before any is solved.
  ik.threads = 2;
  GoalCandidate bar{"top bar", problem.target};
  EXPECT_THROW(EvaluateEndStateComfort(problem, {bar, {"bad", Eigen::VectorXd::Zero(2)}, bar}, PlannerOptions{}, ik),
               InputError);
}

// The candidates solved on several threads: the same results, in the same order, to the bit.
TEST(ComfortTest, ThreadsDoNotChangeTheResults) {
  auto scenario = std::make_shared<const models::Scenario>(models::MakePaperBasketScenario("near"));
  const PlanningProblem problem = MakeHandleTargetProblem(scenario);
  std::vector<GoalCandidate> candidates;
  for (int i = 0; i < 7; ++i) {
    GoalCandidate c{"shifted " + std::to_string(i), problem.target};
    c.target[1] += 0.02 * (i - 3);
    c.target[2] -= 0.01 * i;
    candidates.push_back(c);
  }
  IkOptions one;
  one.threads = 1;
  IkOptions every;
  every.threads = 0;
  IkOptions three;
  three.threads = 3;
  const std::vector<ComfortResult> a = EvaluateEndStateComfort(problem, candidates, PlannerOptions{}, one);
  for (const IkOptions& ik : {every, three}) {
    const std::vector<ComfortResult> b = EvaluateEndStateComfort(problem, candidates, PlannerOptions{}, ik);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].name, b[i].name);
      EXPECT_EQ(a[i].reachable, b[i].reachable);
      EXPECT_EQ(a[i].comfort, b[i].comfort);
      EXPECT_EQ(a[i].residual, b[i].residual);
      EXPECT_EQ(a[i].iterations, b[i].iterations);
      EXPECT_EQ(a[i].q_goal, b[i].q_goal);
      EXPECT_EQ(a[i].min_clearance_m, b[i].min_clearance_m);
      EXPECT_EQ(a[i].min_clearance_pair, b[i].min_clearance_pair);
    }
  }
}

}  // namespace
}  // namespace fg::planning
