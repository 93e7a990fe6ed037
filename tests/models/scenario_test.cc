// The named scenarios: every arm7 scenario and placement builds, starts collision-free with its
// object within the arm's reach, and watches its hand, arm and obstacle; names and placements
// are listed, and unknown ones are refused with the known ones named.

#include "fg/models/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "fg/models/error.h"
#include "fg/models/kinematics.h"

namespace fg::models {
namespace {

const char* const kArm7Scenarios[] = {"arm7-mug", "arm7-box", "arm7-cylinder"};

TEST(ScenarioTest, NamesAndPlacementsAreListed) {
  const std::vector<std::string> names = ScenarioNames();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "paper-basket");  // the default stays first
  for (const char* name : kArm7Scenarios) {
    EXPECT_EQ(std::count(names.begin(), names.end(), name), 1) << name;
    const std::vector<std::string> placements = ScenarioPlacements(name);
    EXPECT_EQ(placements, Arm7Placements());
    for (const char* p : {"near", "far", "left", "near-obstacle", "far-obstacle", "left-obstacle"}) {
      EXPECT_EQ(std::count(placements.begin(), placements.end(), p), 1) << name << " " << p;
    }
  }
  EXPECT_EQ(ScenarioPlacements("paper-basket"), PaperBasketPlacements());
  EXPECT_THROW(ScenarioPlacements("arm7-teapot"), InputError);
}

TEST(ScenarioTest, UnknownNamesAndPlacementsNameTheKnownOnes) {
  try {
    MakeScenario("arm7-teapot", "near");
    FAIL() << "no error for an unknown scenario";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("arm7-mug"), std::string::npos) << e.what();
  }
  try {
    MakeScenario("arm7-mug", "under-the-table");
    FAIL() << "no error for an unknown placement";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("near-obstacle"), std::string::npos) << e.what();
  }
  EXPECT_THROW(MakeArm7Scenario("teapot", "near"), InputError);
  EXPECT_THROW(MakeScenario("paper-basket", "near-obstacle"), InputError);
}

// Every arm7 scenario and placement: the start collision-free (every pair beyond zero, the
// hand's pairs beyond their threshold), the object on the table within the arm's reach of the
// hand's grasp centre, the pairs there, the hand and the camera named.
TEST(ScenarioTest, Arm7ScenariosStartFreeWithTheObjectInReach) {
  std::set<std::string> object_poses;
  for (const char* name : kArm7Scenarios) {
    for (const std::string& placement : ScenarioPlacements(name)) {
      SCOPED_TRACE(std::string(name) + " " + placement);
      const Scenario s = MakeScenario(name, placement);
      const KinematicModel& m = s.model;
      EXPECT_EQ(s.name, name);
      EXPECT_EQ(s.placement, placement);
      EXPECT_EQ(s.task.dim(), 5);
      EXPECT_EQ(m.num_dofs(), 8);  // 7 joints and the coupled finger DoF
      ASSERT_EQ(s.finger_dofs.size(), 1u);
      EXPECT_EQ(s.inverse_weights[s.finger_dofs[0]], 0.0);
      EXPECT_EQ(s.q_start.size(), m.num_dofs());
      EXPECT_EQ(m.body(s.hand).name, "palm");
      EXPECT_EQ(s.grasp_hand.palm_body, "hand");
      EXPECT_GT(m.FindBody(s.grasp_hand.root_link), 0);
      EXPECT_GT(m.FindBody("camera"), 0);
      EXPECT_FALSE(s.robot_urdfs.empty());
      ASSERT_NE(s.collision, nullptr);
      const bool obstacle = placement.find("-obstacle") != std::string::npos;
      EXPECT_EQ(m.FindBody("obstacle") > 0, obstacle);
      EXPECT_GE(s.pairs.size(), 15u);
      EXPECT_LE(s.pairs.size(), 30u);
      int obstacle_pairs = 0;
      for (const CollisionPair& p : s.pairs) obstacle_pairs += m.body(p.body_b).name == "obstacle";
      EXPECT_EQ(obstacle_pairs > 0, obstacle);

      KinematicState state(m);
      state.Update(s.q_start);
      std::vector<PairDistance> d;
      s.collision->ComputeDistances(state, &d);
      ASSERT_EQ(d.size(), s.pairs.size());
      for (size_t i = 0; i < d.size(); ++i) {
        EXPECT_GT(d[i].distance_m, s.pairs[i].threshold_m) << s.pairs[i].name;
      }
      // On the table top, within reach: the reference grasp's centre is nearer to the shoulder
      // (joint2) than the arm's reach from there to the grasp centre (0.945 m to the flange
      // plus 9 cm to the grasp centre), with room to spare for the approach.
      const Eigen::Isometry3d& X_WO = state.X_WB(s.object);
      EXPECT_NEAR(X_WO.translation().z(), 0.60, 1e-9);
      const Eigen::Vector3d p_WG = X_WO * s.reference_grasp.p_O;
      const Eigen::Vector3d p_shoulder = state.X_WB(m.BodyIndex("link2")).translation();
      EXPECT_LT((p_WG - p_shoulder).norm(), 0.9);
      EXPECT_NEAR(s.reference_grasp.approach_W.norm(), 1.0, 1e-9);
      EXPECT_NEAR(s.reference_grasp.approach_W.dot(s.reference_grasp.axis_W), 0.0, 1e-9);
      if (!obstacle) {
        char key[64];
        std::snprintf(key, sizeof(key), "%.3f %.3f", X_WO.translation().x(), X_WO.translation().y());
        object_poses.insert(std::string(name) + key);
      }
    }
  }
  EXPECT_EQ(object_poses.size(), 9u);  // three distinct placements per object
}

// The obstacle stands on the table between the hand's start and the object, in the way of the
// straight reach to the reference grasp: the straight line from the hand's grasp centre at the
// start to the pregrasp (6 cm back along the approach), or the hand's axis behind the grasp
// centre at the grasp (palm and wrist, 25 cm back), passes within the palm's radius (6 cm) of
// it. It stands on the table top.
TEST(ScenarioTest, ObstacleStandsBetweenHandAndObject) {
  for (const char* name : kArm7Scenarios) {
    for (const char* placement : {"near-obstacle", "far-obstacle", "left-obstacle"}) {
      SCOPED_TRACE(std::string(name) + " " + placement);
      const Scenario s = MakeScenario(name, placement);
      KinematicState state(s.model);
      state.Update(s.q_start);
      const Eigen::Vector3d p_WG = state.X_WB(s.object) * s.reference_grasp.p_O;
      const Eigen::Vector3d& approach_W = s.reference_grasp.approach_W;
      const int obstacle = s.model.BodyIndex("obstacle");
      const Shape& box = s.model.body(obstacle).collision.at(0);
      const Eigen::Isometry3d X_WS = state.X_WB(obstacle) * box.X_BS;
      const Eigen::Vector3d p_WS = state.X_WB(s.hand) * Eigen::Vector3d(0.0, 0.0, 0.04);
      const Eigen::Vector3d p_WP = p_WG - 0.06 * approach_W;
      auto near = [&](const Eigen::Vector3d& p_W) {
        return ((X_WS.inverse() * p_W).cwiseAbs() - 0.5 * box.box_size).maxCoeff() < 0.06;
      };
      bool blocked = false;
      for (int i = 0; i <= 100 && !blocked; ++i) {
        blocked = near(p_WG - (0.04 + 0.0021 * i) * approach_W) || near(p_WS + (i / 100.0) * (p_WP - p_WS));
      }
      EXPECT_TRUE(blocked);
      // Standing on the table top: every corner of its footprint over the table.
      const int table = s.model.BodyIndex("table");
      const Shape& top = s.model.body(table).collision.at(0);
      const Eigen::Isometry3d X_WT = state.X_WB(table) * top.X_BS;
      EXPECT_NEAR((X_WS * Eigen::Vector3d(0.0, 0.0, -0.5 * box.box_size.z())).z(), 0.60, 1e-9);
      for (const double sx : {-0.5, 0.5}) {
        for (const double sy : {-0.5, 0.5}) {
          const Eigen::Vector3d p_T =
              X_WT.inverse() * (X_WS * Eigen::Vector3d(sx * box.box_size.x(), sy * box.box_size.y(), 0.0));
          EXPECT_LT(std::abs(p_T.x()), 0.5 * top.box_size.x());
          EXPECT_LT(std::abs(p_T.y()), 0.5 * top.box_size.y());
        }
      }
    }
  }
}

}  // namespace
}  // namespace fg::models
