#pragma once
/// @file
/// The immutable kinematic tree: bodies connected by joints, the coordinates (DoF) that drive
/// them, masses and collision shapes. Built once by a ModelBuilder (usually through the URDF
/// loader), then shared read-only across threads; per-thread state lives in KinematicState.

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace fg::models {

/// The pose with translation p (x, y, z) [m] and fixed-axis roll, pitch, yaw [rad] as in URDF:
/// R = Rz(yaw) · Ry(pitch) · Rx(roll).
Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };

/// Returns "fixed", "revolute", "continuous" or "prismatic".
const char* ToString(JointType type);

/// A triangle soup in the frame of the shape that holds it. Shared and never modified.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< indices into vertices, counter-clockwise outward
  std::string source;                      ///< the file it came from, for messages
};

enum class ShapeType { kSphere, kBox, kCapsule, kCylinder, kMesh };
const char* ToString(ShapeType type);

/// A collision primitive fixed to a body. Capsules and cylinders lie along the shape's z axis,
/// centred on its origin; `length` is the segment (capsule) or height (cylinder).
struct Shape {
  ShapeType type = ShapeType::kSphere;
  double radius = 0.0;                                   ///< [m] sphere, capsule, cylinder
  double length = 0.0;                                   ///< [m] capsule segment, cylinder height
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();    ///< [m] full edge lengths of a box
  std::shared_ptr<const TriangleMesh> mesh;              ///< for kMesh, already scaled
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();  ///< shape frame S in body frame B
  std::string name;

  static Shape Sphere(double radius, const Eigen::Isometry3d& X_BS = Eigen::Isometry3d::Identity());
  static Shape Box(const Eigen::Vector3d& size,
                   const Eigen::Isometry3d& X_BS = Eigen::Isometry3d::Identity());
  static Shape Capsule(double radius, double length,
                       const Eigen::Isometry3d& X_BS = Eigen::Isometry3d::Identity());
  static Shape Cylinder(double radius, double length,
                        const Eigen::Isometry3d& X_BS = Eigen::Isometry3d::Identity());
};

/// One body of the tree and the joint that connects it to its parent. The joint frame J is the
/// body frame B (URDF convention): X_PB(θ) = X_PJ · Motion(axis, θ).
struct Body {
  std::string name;
  int parent = -1;  ///< parent body index; -1 only for the world (body 0)
  std::string joint_name;
  JointType joint_type = JointType::kFixed;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< joint frame in the parent at θ = 0
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();       ///< unit joint axis in the joint frame
  int dof = -1;             ///< coordinate that drives the joint; -1 for a fixed joint
  double multiplier = 1.0;  ///< θ = multiplier · q[dof] + offset (mimic joints)
  double offset = 0.0;      ///< [rad] or [m]
  double mass = 0.0;        ///< [kg]
  Eigen::Vector3d com_B = Eigen::Vector3d::Zero();        ///< centre of mass in B [m]
  Eigen::Matrix3d inertia_B = Eigen::Matrix3d::Zero();    ///< about the COM, B axes [kg m²]
  std::vector<Shape> collision;
  /// Bodies on the path from the world to this body (this one included) whose joint moves,
  /// root first. Filled by ModelBuilder::Build().
  std::vector<int> support;
};

/// A body fixed to `parent` at X_PB by a joint named name + "_joint", with these shapes.
Body MakeFixedBody(std::string name, int parent, const Eigen::Isometry3d& X_PB, std::vector<Shape> collision = {});

/// One generalized coordinate. Mimic joints share the coordinate of the joint they mimic.
struct Dof {
  std::string name;      ///< the name of the joint it drives (the mimicked one)
  int body = -1;         ///< the body of that joint
  bool limited = true;   ///< false for continuous joints and the floating base
  double lower = 0.0;    ///< [rad] or [m]
  double upper = 0.0;    ///< [rad] or [m]
  double velocity = 0.0; ///< limit [rad/s] or [m/s], 0 if none given
  double effort = 0.0;   ///< limit [N m] or [N], 0 if none given
};

class ModelBuilder;

/// The kinematic tree. Body 0 is the world. Bodies are stored parents-first.
class KinematicModel {
 public:
  int num_bodies() const { return static_cast<int>(bodies_.size()); }
  int num_dofs() const { return static_cast<int>(dofs_.size()); }
  const Body& body(int index) const { return bodies_[index]; }
  const Dof& dof(int index) const { return dofs_[index]; }
  const std::vector<Body>& bodies() const { return bodies_; }
  const std::vector<Dof>& dofs() const { return dofs_; }

  /// Index of the named body, or -1.
  int FindBody(std::string_view name) const;
  /// Index of the named body. @throws InputError naming the body if there is none.
  int BodyIndex(std::string_view name) const;
  /// Index of the named coordinate, or -1.
  int FindDof(std::string_view name) const;
  /// Index of the named coordinate. @throws InputError naming it if there is none.
  int DofIndex(std::string_view name) const;

  double total_mass() const { return total_mass_; }
  /// The mass body b contributes to the centre of mass: its own if a joint moves it, 0 for
  /// bodies fixed to the world (objects of a scene, a fixed robot base), so the centre of mass
  /// of a floating-base robot in a scene is the robot's own.
  double com_mass(int b) const { return com_mass_[b]; }
  /// Lower and upper limits per DoF; ±infinity where a DoF is not limited.
  const Eigen::VectorXd& lower_limits() const { return lower_; }
  const Eigen::VectorXd& upper_limits() const { return upper_; }
  /// The zero configuration clamped into the limits.
  Eigen::VectorXd NeutralConfiguration() const;
  /// Number of joints driven through <mimic> by another joint's coordinate.
  int num_mimic_joints() const;
  /// Number of shapes over all bodies.
  int num_shapes() const;

  /// A copy of this model in which the fixed joint of `body` has the pose X_PJ (e.g. an object
  /// moved to another place on the table). @throws InputError if the joint is not fixed.
  KinematicModel WithFixedJointPose(std::string_view body, const Eigen::Isometry3d& X_PJ) const;

 private:
  friend class ModelBuilder;
  void Finalize();
  void CheckBound() const;

  std::vector<Body> bodies_;
  std::vector<Dof> dofs_;
  std::unordered_map<std::string, int> body_index_;
  std::unordered_map<std::string, int> dof_index_;
  Eigen::VectorXd lower_, upper_;
  std::vector<double> com_mass_;
  double total_mass_ = 0.0;
};

/// Assembles a KinematicModel body by body. The world (body 0) exists from the start.
class ModelBuilder {
 public:
  ModelBuilder();

  /// Marks Body::dof of a moving joint whose coordinate is bound later with BindMimic().
  static constexpr int kDeferredDof = -2;

  /// Adds a body whose parent is already present. If `body.joint_type` is not fixed and
  /// `body.dof` is -1, a new coordinate is created from `dof` (its name and limits); with
  /// kDeferredDof none is, until BindMimic().
  /// @returns the body index. @throws InputError for a duplicate name or a missing parent.
  int AddBody(Body body, const Dof& dof = Dof{});
  /// Adds six bodies with one DoF each — x, y, z (prismatic) then yaw, pitch, roll (revolute
  /// about z, y, x) — below `parent`, named `prefix` + "base_x" ... "base_roll".
  /// @returns the index of the last of them, to which a floating root is attached.
  int AddFloatingBase(int parent, const std::string& prefix,
                      const Eigen::Isometry3d& X_PJ = Eigen::Isometry3d::Identity());

  /// Drives the joint of `body` by coordinate `dof`: θ = multiplier · q[dof] + offset.
  void BindMimic(int body, int dof, double multiplier, double offset);

  int FindBody(std::string_view name) const;
  int FindDof(std::string_view name) const;
  const Body& body(int index) const { return model_.bodies_[index]; }
  int num_bodies() const { return model_.num_bodies(); }

  /// Finishes the model: support paths, limits, total mass.
  /// @throws InputError if a joint's coordinate was deferred and never bound.
  KinematicModel Build() &&;
  KinematicModel Build() const&;

 private:
  KinematicModel model_;
};

}  // namespace fg::models
