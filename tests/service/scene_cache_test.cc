// The service's scene cache (its source compiled in: it is part of the service, not of a
// library): a scene with its object moved is built once and shared; the fixed goal's grasp
// turns with a turned object.

#include "scene_cache.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fg/models/kinematics.h"
#include "fg/planning/planner.h"

namespace fg::service {
namespace {

// The basket turned 40° about the vertical where it stands: the reference grasp's axis turns
// with it (along the top bar still) and its approach stays the robot's, across the axis; the
// fixed goal's plan reaches the bar (it aimed across it: the axis stayed the world's). Turned
// a quarter (the bar toward the robot), the approach is from above.
TEST(SceneCacheTest, TheFixedGraspTurnsWithATurnedObject) {
  const double kTurn = 40.0 * M_PI / 180.0;
  SceneCache cache;
  const SceneCache::Entry plain = cache.Get("paper-basket", "near", {});
  const models::Scenario& s = *plain.scenario;
  models::KinematicState state(s.model);
  state.Update(s.q_start);
  const Eigen::Isometry3d X_WO = state.X_WB(s.object);
  ObjectPlacement turned;
  turned.name = s.model.body(s.object).name;
  turned.X_WO = X_WO;
  turned.X_WO.linear() = Eigen::AngleAxisd(kTurn, Eigen::Vector3d::UnitZ()).toRotationMatrix() * X_WO.linear();
  const SceneCache::Entry entry = cache.Get("paper-basket", "near", {turned});
  EXPECT_FALSE(entry.hit);
  EXPECT_TRUE(cache.Get("paper-basket", "near", {turned}).hit);
  const models::ReferenceGrasp& before = s.reference_grasp;
  const models::ReferenceGrasp& after = entry.scenario->reference_grasp;
  const Eigen::Vector3d expected_axis = Eigen::AngleAxisd(kTurn, Eigen::Vector3d::UnitZ()) * before.axis_W;
  EXPECT_LT((after.axis_W - expected_axis).norm(), 1e-9) << after.axis_W.transpose();
  EXPECT_NEAR(after.approach_W.norm(), 1.0, 1e-9);
  EXPECT_NEAR(after.approach_W.dot(after.axis_W), 0.0, 1e-9);
  EXPECT_GT(after.approach_W.dot(before.approach_W), 0.5) << "the approach is still from the robot's side";
  EXPECT_EQ(after.p_O, before.p_O);

  const planning::PlanResult r =
      planning::Plan(planning::MakeHandleTargetProblem(entry.scenario), planning::PlannerOptions{});
  EXPECT_EQ(r.status, planning::PlanStatus::kSuccess) << r.message;

  ObjectPlacement quarter = turned;
  quarter.X_WO.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() * X_WO.linear();
  const models::ReferenceGrasp& toward = cache.Get("paper-basket", "near", {quarter}).scenario->reference_grasp;
  EXPECT_LT((toward.approach_W + Eigen::Vector3d::UnitZ()).norm(), 1e-9) << toward.approach_W.transpose();
}

// The arm7's reference grasp is at a point before the object's face: it turns whole with the
// object (its approach still onto that face; the projection made for the basket's bar pointed
// it away from the object beyond a quarter turn).
TEST(SceneCacheTest, AnOffAxisGraspTurnsWholeWithItsObject) {
  SceneCache cache;
  const std::shared_ptr<const models::Scenario> plain = cache.Get("arm7-box", "near", {}).scenario;
  models::KinematicState state(plain->model);
  state.Update(plain->q_start);
  const Eigen::Isometry3d X_WO = state.X_WB(plain->object);
  for (const double degrees : {40.0, 120.0, 180.0}) {
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    ObjectPlacement turned{plain->model.body(plain->object).name, X_WO};
    turned.X_WO.linear() = turn * X_WO.linear();
    const models::ReferenceGrasp& g = cache.Get("arm7-box", "near", {turned}).scenario->reference_grasp;
    EXPECT_LT((g.approach_W - turn * plain->reference_grasp.approach_W).norm(), 1e-9) << degrees << "°";
    EXPECT_LT((g.axis_W - turn * plain->reference_grasp.axis_W).norm(), 1e-9) << degrees << "°";
    // Onto the object: from the grasp point along the approach toward the object's origin.
    const Eigen::Vector3d p_WG = turned.X_WO * g.p_O;
    EXPECT_GT(g.approach_W.dot(turned.X_WO.translation() - p_WG), 0.0) << degrees << "°";
  }
}

}  // namespace
}  // namespace fg::service
