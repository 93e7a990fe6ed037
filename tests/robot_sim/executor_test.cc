// The robot-sim's Executor without DDS: it runs a plan through the very rollout the planner
// optimized (the same joint trajectory, step for step), counts collisions, rejects bad orders
// without moving, and grasps what the planner's check of the final posture predicts.

#include "executor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "fg/planning/grasp_planner.h"
#include "fg/planning/planner.h"
#include "fg/planning/task_map_builder.h"

namespace fg::robot_sim {
namespace {

std::shared_ptr<const models::Scenario> Near() {
  static const auto s = std::make_shared<const models::Scenario>(models::MakeScenario("paper-basket", "near"));
  return s;
}

// The reference problem planned a few iterations, as an order.
ExecuteOrder PlannedOrder(planning::PlanResult* plan) {
  planning::PlannerOptions options;
  options.max_iterations = 5;
  *plan = planning::Plan(planning::MakeHandleTargetProblem(Near()), options);
  ExecuteOrder o;
  o.request_id = "test";
  o.task_layout = plan->task_layout;
  o.num_attractors = static_cast<int>(plan->attractors.cols());
  o.dt_s = plan->dt_s;
  o.duration_s = plan->dt_s * (plan->q_trajectory.cols() - 1);
  o.attractors.assign(plan->attractors.data(), plan->attractors.data() + plan->attractors.size());
  return o;
}

TEST(ExecutorTest, ReachFollowsThePlannersRolloutStepForStep) {
  planning::PlanResult plan;
  const ExecuteOrder order = PlannedOrder(&plan);
  ASSERT_GT(plan.q_trajectory.cols(), 2) << plan.message;
  ExecutorOptions options;
  options.sensor_armed_from = 1.0;  // the reach runs to its end
  Executor executor(Near(), options);
  const int T = static_cast<int>(plan.q_trajectory.cols()) - 1;
  int t = 0;
  double worst = 0.0;
  executor.Execute(order, Near()->q_start, [&](const Eigen::VectorXd& q, const Eigen::VectorXd&) {
    ++t;
    if (t <= T) worst = std::max(worst, (q - plan.q_trajectory.col(t)).cwiseAbs().maxCoeff());
    return true;
  });
  ASSERT_GE(t, T) << "the execution stopped before the end of the reach";
  EXPECT_LT(worst, 1e-9) << "the executed q_t differ from the planner's rollout by " << worst;
}

TEST(ExecutorTest, AReachIntoTheTableIsCountedAsCollisionsAndFails) {
  planning::PlanResult plan;
  ExecuteOrder order = PlannedOrder(&plan);
  // Every attractor's hand position 40 cm lower, in the basket's frame (z up): into the table.
  const int z = Near()->task.offset(Near()->task.FindElement("hand_position")) + 2;
  const int d = static_cast<int>(order.task_layout.size());
  for (int k = 0; k < order.num_attractors; ++k) order.attractors[k * d + z] -= 0.40;
  Executor executor(Near());
  const ExecutionOutcome out =
      executor.Execute(order, Near()->q_start, [](const Eigen::VectorXd&, const Eigen::VectorXd&) { return true; });
  EXPECT_FALSE(out.success) << out.message;
  EXPECT_FALSE(out.grasped) << out.message;
  EXPECT_GT(out.collisions, 0) << out.message;
  EXPECT_LT(out.min_clearance_m, 0.0) << out.min_clearance_pair;
  EXPECT_GT(out.max_penetration_m, 0.0);
  EXPECT_GT(out.steps, 0);
}

TEST(ExecutorTest, InvalidOrdersAreRejectedWithoutMoving) {
  planning::PlanResult plan;
  const ExecuteOrder good = PlannedOrder(&plan);
  Executor executor(Near());
  EXPECT_EQ(executor.robot(), "humanoid");
  EXPECT_EQ(executor.Validate(good, Near()->q_start), "");
  ExecuteOrder bad = good;
  bad.attractors[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(executor.Validate(bad, Near()->q_start).find("attractor value 7"), std::string::npos);
  bad = good;
  bad.num_attractors = 0;
  EXPECT_NE(executor.Validate(bad, Near()->q_start).find("num_attractors 0"), std::string::npos);
  bad = good;
  bad.request_id.clear();
  EXPECT_EQ(executor.Validate(bad, Near()->q_start), "request_id is empty");
  bad = good;
  bad.task_layout[0] = "elbow.x";
  EXPECT_NE(executor.Validate(bad, Near()->q_start).find("\"elbow.x\""), std::string::npos);
  bad = good;
  bad.dt_s = 1e-9;  // 3e9 steps: refused, not run
  EXPECT_NE(executor.Validate(bad, Near()->q_start).find("steps, more than 60000"), std::string::npos);
  bad = good;
  // A reach within the cap, but the approach, grasp and lift after it at that step would run
  // some 3 million steps more (minutes of a blocked robot): refused too.
  bad.dt_s = 1e-6;
  bad.duration_s = 0.05;
  EXPECT_NE(executor.Validate(bad, Near()->q_start).find("with the approach, grasp and lift after the reach"),
            std::string::npos)
      << executor.Validate(bad, Near()->q_start);
  bad.dt_s = 1e-19;  // (the step count overflows a long: it was accepted)
  bad.duration_s = 1e-19;
  EXPECT_NE(executor.Validate(bad, Near()->q_start).find("steps with the approach"), std::string::npos)
      << executor.Validate(bad, Near()->q_start);
  bad = good;
  bad.target_object = "handle_top";  // known: accepted
  EXPECT_EQ(executor.Validate(bad, Near()->q_start), "");

  int steps = 0;
  bad.dt_s = -0.01;
  const ExecutionOutcome out = executor.Execute(bad, Near()->q_start, [&](const Eigen::VectorXd&, const Eigen::VectorXd&) {
    ++steps;
    return true;
  });
  EXPECT_FALSE(out.success);
  EXPECT_NE(out.message.find("dt_s"), std::string::npos) << out.message;
  EXPECT_EQ(steps, 0);
  EXPECT_EQ(out.final_q, Near()->q_start);
  // No step, no clearance measured: not 0 (which reads as touching).
  EXPECT_FALSE(std::isfinite(out.min_clearance_m)) << out.min_clearance_m;
}

TEST(ExecutorTest, AbortingStopsTheExecution) {
  planning::PlanResult plan;
  const ExecuteOrder order = PlannedOrder(&plan);
  Executor executor(Near());
  int steps = 0;
  const ExecutionOutcome out = executor.Execute(order, Near()->q_start, [&](const Eigen::VectorXd&, const Eigen::VectorXd&) {
    return ++steps < 10;
  });
  EXPECT_EQ(steps, 10);
  EXPECT_EQ(out.steps, 10);
  EXPECT_FALSE(out.success);
  EXPECT_NE(out.message.find("stopped"), std::string::npos) << out.message;
}

// The planner's check of a final posture's grasp predicts what the robot grasps when it executes
// the plan (its sensor, final approach and adaptive closing, in the whole robot's collision
// model): force closure or not alike, ε within 0.03, at near and far, for motions whose final
// roll is pulled to the map's (orientation weight 10, they hold) and hardly (3, they close
// beside the bar at the corner without closure). Repairs and fallbacks off: one motion each.
// Not at left: there the hand ends at the handle's corner, where the two disagree for some
// final postures (a planner with other rounding ended where the check found 4 contacts without
// closure and the robot closed 5 with ε 0.23; holding the arm's null space still during the
// closing did not change that) — an open problem, not a property to assert.
TEST(ExecutorTest, TheRobotGraspsWhatThePlannersCheckPredicts) {
  planning::TaskMapBuildOptions build;
  build.sampler.num_samples = 1000;
  const auto map = std::make_shared<const planning::TaskMap>(
      planning::BuildTaskMap(planning::HumanoidRightHand(), planning::ModelObjectTaskMapSpec("basket"), build));
  int holding = 0, not_holding = 0;
  // The fixture: with the coarse stage at 4 × dt and no detour term two of the four final
  // postures do not hold (at the defaults one or none), so both outcomes are compared.
  planning::PlannerOptions planner;
  planner.coarse_factor = 4;
  planner.weights.detour = 0.0;
  for (const char* placement : {"near", "far"}) {
    const auto scenario = std::make_shared<const models::Scenario>(models::MakeScenario("paper-basket", placement));
    for (const double weight : {3.0, 10.0}) {
      SCOPED_TRACE(std::string(placement) + ", orientation weight " + std::to_string(weight));
      planning::TaskMapPlanOptions o;
      o.orientation_weight = weight;
      o.roll_repair_weight = 0.0;
      o.max_fallbacks = 0;
      const planning::GraspPlanResult r =
          planning::PlanGrasp(planning::MakeTaskMapProblem(scenario), map, o, planner);
      ASSERT_GT(r.plan.q_trajectory.cols(), 0) << r.plan.message;
      ASSERT_TRUE(r.final_grasp.checked);
      ExecuteOrder order;
      order.request_id = "check";
      order.task_layout = r.plan.task_layout;
      order.num_attractors = static_cast<int>(r.plan.attractors.cols());
      order.dt_s = r.plan.dt_s;
      order.duration_s = r.plan.dt_s * (r.plan.q_trajectory.cols() - 1);
      order.attractors.assign(r.plan.attractors.data(), r.plan.attractors.data() + r.plan.attractors.size());
      Executor executor(scenario);
      ASSERT_EQ(executor.Validate(order, scenario->q_start), "");
      const ExecutionOutcome e =
          executor.Execute(order, scenario->q_start, [](const Eigen::VectorXd&, const Eigen::VectorXd&) { return true; });
      EXPECT_EQ(e.force_closure, r.final_grasp.force_closure)
          << "check: " << r.final_grasp.message << "; robot: " << e.message;
      EXPECT_NEAR(e.epsilon, -r.final_grasp.quality, 0.03) << "check: " << r.final_grasp.message << "; robot: " << e.message;
      EXPECT_EQ(e.grasped, r.final_grasp.force_closure) << e.message;
      if (r.final_grasp.force_closure && holding == 0) {
        // Without a lift asked for, the closure alone: said so, not "grasped and lifted".
        ExecutorOptions no_lift;
        no_lift.lift_m = 0.0;
        const ExecutionOutcome held = Executor(scenario, no_lift).Execute(
            order, scenario->q_start, [](const Eigen::VectorXd&, const Eigen::VectorXd&) { return true; });
        EXPECT_TRUE(held.grasped && held.success) << held.message;
        EXPECT_NEAR(held.lifted_m, 0.0, 2e-3) << held.message;
        EXPECT_EQ(held.message.find("lifted"), std::string::npos) << held.message;
        EXPECT_NE(held.message.find("no lift asked for"), std::string::npos) << held.message;
      }
      {
        // Addressed to the top bar alone, the hand still closes on the whole basket: a finger
        // stops at the corner's side bar as at the top bar, and its contacts there count (these
        // grasps touch handle_right too; the fingers closed through it unchecked before).
        ExecuteOrder top = order;
        top.target_object = "handle_top";
        const ExecutionOutcome t =
            executor.Execute(top, scenario->q_start, [](const Eigen::VectorXd&, const Eigen::VectorXd&) { return true; });
        EXPECT_EQ(t.contact_pairs, e.contact_pairs) << "whole basket: " << e.message << "; top bar: " << t.message;
        EXPECT_EQ(t.epsilon, e.epsilon);
        EXPECT_EQ(t.grasped, e.grasped);
      }
      (r.final_grasp.force_closure ? holding : not_holding) += 1;
    }
  }
  // Both outcomes were compared.
  EXPECT_GE(holding, 2);
  EXPECT_GE(not_holding, 2);
}

}  // namespace
}  // namespace fg::robot_sim
