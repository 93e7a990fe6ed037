#pragma once
/// @file
/// Robots given by a description file instead of a named scenario: the URDF, the hand it
/// grasps with, the start posture, where its camera is, and which of its links keep what
/// clearance from the object, the table and themselves. With a perceived scene (the object's
/// primitive and the table from a point cloud) it makes a Scenario like the named ones: the
/// 5-D hand task relative to the object, the collision pairs, the grasp hand for task maps.
///
/// The file is JSON (an example: deploy/robots/arm7.json):
///
///     { "name": "arm7",
///       "urdf": "../../models/urdf/arm7.urdf",           // relative to the file
///       "floating_base": false,                           // true: not yet (feet, balance)
///       "hand": { "root_link": "hand", "palm_link": "palm",
///                 "finger_joint": "finger_1_proximal_joint", "palm_contact_link": "hand",
///                 "grasp_centre_m": [0, 0, 0.04], "grasp_axis": [0, 1, 0] },
///       "start": { "joint2": -0.3, "joint4": 0.9 },          // rad or m; the rest neutral
///       "camera": { "parent": "world", "xyz": [..], "rpy": [..] },
///       "collision": { "object": [["hand", 0.002], ...],     // link, clearance [m]
///                      "table":  [["hand", 0.01], ...],
///                      "self":   [["hand", "link3", 0.03], ...] } }

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "fg/models/kinematic_model.h"
#include "fg/models/scenario.h"

namespace fg::models {

struct LinkClearance {
  std::string link;
  double clearance_m = 0.0;
};

struct SelfPair {
  std::string link_a, link_b;
  double clearance_m = 0.0;
};

struct RobotDescription {
  std::string name;        ///< names the robot in requests and its hand in task maps
  std::string file;        ///< where it was loaded from ("" if built in code)
  /// 64-bit FNV-1a of the description file's and its URDF's bytes, hex ("" if built in code):
  /// whether two processes loaded the same robot.
  std::string digest;
  std::string urdf;        ///< the robot's URDF (absolute, or relative to the working directory)
  std::string hand_root_link;     ///< the hand's subtree (the grasp sampler's free hand)
  std::string palm_link;          ///< the palm frame, +z the approach axis
  std::string finger_joint;       ///< the coupled joint that closes the fingers
  std::string palm_contact_link;  ///< the link whose shape makes palm contact
  Eigen::Vector3d grasp_centre_P = Eigen::Vector3d::Zero();  ///< in the palm frame [m]
  Eigen::Vector3d grasp_axis_P = Eigen::Vector3d::UnitY();   ///< unit: the axis the fingers curl around
  std::vector<std::pair<std::string, double>> start;        ///< joint → value; the rest neutral
  std::string camera_parent = "world";                      ///< the link the camera is fixed to
  Eigen::Isometry3d X_PC = Eigen::Isometry3d::Identity();   ///< the camera's optical frame in it
  std::vector<LinkClearance> object_links, table_links;
  std::vector<SelfPair> self_pairs;
};

/// Reads a description file. @throws InputError naming the file and what is wrong with it
/// (unreadable, not JSON, a missing or mistyped field, an unknown key, a URDF that does not
/// load, a link or joint the URDF does not have).
RobotDescription LoadRobotDescription(const std::string& path);

/// The scene around the robot as perceived: the object (its collision shapes in its own frame
/// O, and its pose) and, if found, the table (a shape of the world body).
struct PerceivedScene {
  std::vector<Shape> object_shapes;  ///< in O, non-empty
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  bool has_table = false;
  Shape table;                       ///< X_BS in the world
  std::string object_signature;      ///< e.g. "box:60x100x160@10mm"
};

/// The robot alone with its camera (a body "camera"), at the world origin.
/// @throws InputError as LoadRobotDescription.
KinematicModel MakeRobotModel(const RobotDescription& robot);

/// The description's start posture in `model` (a model made from it), within the limits.
/// @throws InputError for a start joint the model does not have.
Eigen::VectorXd RobotStart(const RobotDescription& robot, const KinematicModel& model);

/// The robot in the perceived scene: the robot, a "table" body, the object as body "object"
/// and the frame its grasp axis is measured in ("object_axis_frame", turned so that the polar
/// angles' pole lies away from side and top grasps, as for arm7), the camera; the 5-D hand
/// task (hand_position relative to the object, hand_axis), the description's collision pairs
/// (table pairs only with a table), inverse weights 1 (0 for the finger joint).
/// Scenario::name is "perceived", placement the object's signature.
/// @throws InputError as MakeRobotModel, or for a scene without object shapes.
Scenario MakeRobotScenario(const RobotDescription& robot, const PerceivedScene& scene);

}  // namespace fg::models
