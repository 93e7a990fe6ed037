#pragma once
/// @file
/// Named reference problems: a robot, the objects around it, the controlled task vector and
/// the collision pairs. `paper-basket` is the paper's scenario (DESIGN.md §5): the humanoid,
/// a table and a basket with a U-shaped handle at one of three placements. `arm7-mug`,
/// `arm7-box` and `arm7-cylinder`: the fixed-base 7-DoF arm with its three-finger hand beside a
/// table with the object on it, at several placements, each also with a box obstacle between
/// the hand's start and the object (`<placement>-obstacle`).

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "fg/models/collision.h"
#include "fg/models/kinematic_model.h"
#include "fg/models/task.h"

namespace fg::models {

/// The hand a scenario grasps with, as the grasp sampler takes it out of the robot's URDF
/// (planning turns it into a HandSpec).
struct ScenarioHand {
  std::string name;        ///< names the hand in task maps, e.g. "humanoid_right_hand"
  std::string urdf;        ///< the robot's URDF file the hand is part of
  std::string root_link;   ///< the link the hand's subtree hangs from (the sampler's free hand)
  std::string palm_link;   ///< the palm frame, +z the approach axis (Scenario::hand)
  std::string finger_dof;  ///< the coupled DoF that closes the fingers
  std::string palm_body;   ///< the body whose collision shape makes palm contact
};

/// The scenario's reference grasp: the fixed target of a plan without a task map.
struct ReferenceGrasp {
  Eigen::Vector3d p_O = Eigen::Vector3d::Zero();  ///< the grasp centre in the object frame [m]
  /// The direction the palm moves in onto the grasp, unit, world frame (the palm's +z there).
  Eigen::Vector3d approach_W = Eigen::Vector3d::UnitX();
  /// The hand task's grasp axis at the grasp, unit, world frame (the roll about it is free).
  Eigen::Vector3d axis_W = -Eigen::Vector3d::UnitY();
};

struct Scenario {
  std::string name;
  std::string placement;      ///< e.g. "near", "far", "left"
  KinematicModel model;       ///< robot (floating base for the humanoid) + objects
  TaskVector task;            ///< the controlled task vector (21-D for paper-basket)
  std::vector<CollisionPair> pairs;
  /// The collision model of `model` and `pairs`, built once and shared (immutable); planners
  /// use it instead of building their own for every request.
  std::shared_ptr<const CollisionModel> collision;
  Eigen::VectorXd q_start;    ///< the robot's initial posture
  int hand = -1;              ///< the grasping hand's palm frame (approach axis +z)
  int object = -1;            ///< root body of the object to grasp
  std::vector<int> object_bodies;  ///< every body of the object (e.g. basket and handle bars)
  std::vector<int> finger_dofs;    ///< coordinates of the coupled finger DoF (not IK-driven)
  /// The controller's W⁻¹ per DoF: how readily each DoF moves (0 for the fingers, less for the
  /// floating base and the legs than for the arm).
  Eigen::VectorXd inverse_weights;
  std::vector<std::string> robot_urdfs;  ///< URDF files that make up the model
  ScenarioHand grasp_hand;               ///< the hand `hand` belongs to, for grasp sampling
  ReferenceGrasp reference_grasp;        ///< the fixed target (planning::MakeHandleTargetProblem)
};

/// The world-fixed frame a grasp axis's polar angles are measured in for a reach from the
/// robot's base toward p_W at yaw `reach_yaw` (the reach frame R: x along it, z up): its pole
/// (and the singular antipole) is R's diagonal (1, 1, −1), 55° from the horizontal axes of side
/// grasps across the reach and from the vertical; the azimuth, 0 along (1, −1, 0) of R, has its
/// cut away from those axes too. A body named `name` at p_W.
Body GraspAxisFrame(const std::string& name, const Eigen::Vector3d& p_W, double reach_yaw);

/// Placements the paper-basket scenario knows.
std::vector<std::string> PaperBasketPlacements();

/// The paper's humanoid, table and basket. `placement` is "near", "far" or "left".
/// @throws InputError for an unknown placement, listing the known ones.
Scenario MakePaperBasketScenario(const std::string& placement = "near");

/// Placements an arm7 scenario knows: near, far, left (turned by a yaw at far and left), each also as
/// "<placement>-obstacle" with a box standing between the hand's start and the object.
std::vector<std::string> Arm7Placements();

/// The 7-DoF arm beside a table with `object` ("mug", "box" or "cylinder") on it.
/// @throws InputError for an unknown object or placement, listing the known ones.
Scenario MakeArm7Scenario(const std::string& object, const std::string& placement = "near");

/// Names MakeScenario() accepts: "paper-basket" (the default), "arm7-mug", "arm7-box",
/// "arm7-cylinder".
std::vector<std::string> ScenarioNames();
/// The robot scenario `name` has ("humanoid", "arm7": its URDF's name, RobotState::robot).
/// @throws InputError for an unknown name.
std::string ScenarioRobot(const std::string& name);
/// The placements scenario `name` knows. @throws InputError for an unknown name.
std::vector<std::string> ScenarioPlacements(const std::string& name);
/// A scenario by name. @throws InputError for an unknown name or placement.
Scenario MakeScenario(const std::string& name, const std::string& placement = "near");

}  // namespace fg::models
