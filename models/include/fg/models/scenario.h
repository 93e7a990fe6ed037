#pragma once
/// @file
/// Named reference problems: a robot, the objects around it, the controlled task vector and
/// the collision pairs. `paper-basket` is the paper's scenario (DESIGN.md §5): the humanoid,
/// a table and a basket with a U-shaped handle at one of three placements.

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "fg/models/collision.h"
#include "fg/models/kinematic_model.h"
#include "fg/models/task.h"

namespace fg::models {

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
};

/// Placements the paper-basket scenario knows.
std::vector<std::string> PaperBasketPlacements();

/// The paper's humanoid, table and basket. `placement` is "near", "far" or "left".
/// @throws InputError for an unknown placement, listing the known ones.
Scenario MakePaperBasketScenario(const std::string& placement = "near");

/// Names MakeScenario() accepts.
std::vector<std::string> ScenarioNames();
/// A scenario by name ("paper-basket"). @throws InputError for an unknown name or placement.
Scenario MakeScenario(const std::string& name, const std::string& placement = "near");

}  // namespace fg::models
