#pragma once
/// @file
/// Task elements (paper §III): functions x(q) of the configuration with their Jacobians
/// J = ∂x/∂q, each absolute (world frame) or relative to a reference body,
/// x_rel = x_ef − x_base expressed in the base frame. A TaskVector stacks elements.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "fg/models/kinematics.h"

namespace fg::models {

enum class TaskType {
  kPosition,      ///< any subset of x y z of a point on the effector [m]
  kAxisPolar,     ///< an effector axis as two polar angles (φ azimuth, θ inclination) [rad]
  kOrientation,   ///< full orientation as roll, pitch, yaw, R = Rz(yaw) Ry(pitch) Rx(roll) [rad]
  kCenterOfMass,  ///< any subset of x y z of the whole model's centre of mass [m]
  kGaze,          ///< direction to a target point seen from the effector (a camera) [rad]
  kJoints,        ///< a list of coordinates, joint space [rad] or [m]
};
const char* ToString(TaskType type);

/// An angle wrapped into (−π, π] [rad].
double WrapAngle(double angle_rad);

/// One task element. Build it with the factories; `reference` = 0 (the world) for absolute.
struct TaskElement {
  TaskType type = TaskType::kPosition;
  std::string name;
  int effector = 0;   ///< body index (for kGaze the camera)
  int reference = 0;  ///< body the element is expressed in; 0 = world
  Eigen::Vector3d point_E = Eigen::Vector3d::Zero();  ///< kPosition: the point in the effector
  Eigen::Vector3d axis_E = Eigen::Vector3d::UnitZ();  ///< kAxisPolar: the axis; kGaze: view axis
  Eigen::Vector3d target_R = Eigen::Vector3d::Zero(); ///< kGaze: the target in the reference
  std::array<bool, 3> mask = {true, true, true};      ///< kPosition, kCenterOfMass components
  std::vector<int> dofs;                              ///< kJoints

  int dim() const;
  /// Names of the components, e.g. "r_hand.x", for reports and wire layouts.
  std::vector<std::string> ComponentNames() const;
  /// True for components that are angles (differences are wrapped into (−π, π]).
  std::vector<bool> AngularComponents() const;

  static TaskElement Position(std::string name, int effector, int reference = 0,
                              const Eigen::Vector3d& point_E = Eigen::Vector3d::Zero(),
                              std::array<bool, 3> mask = {true, true, true});
  static TaskElement AxisPolar(std::string name, int effector, const Eigen::Vector3d& axis_E,
                               int reference = 0);
  static TaskElement Orientation(std::string name, int effector, int reference = 0);
  static TaskElement CenterOfMass(std::string name, std::array<bool, 3> mask = {true, true, true},
                                  int reference = 0);
  /// Gaze of the camera body `effector` (view axis `axis_E`, usually +z of an optical frame)
  /// toward `target_R` in body `reference`. x = (atan2(d_x, d_z), atan2(d_y, d_z)) of the
  /// direction d to the target in the camera frame: zero when looking straight at it.
  static TaskElement Gaze(std::string name, int effector, int reference,
                          const Eigen::Vector3d& target_R);
  static TaskElement Joints(std::string name, std::vector<int> dofs);
};

/// A stack of task elements: x = [x_1; …; x_m], J = [J_1; …; J_m].
class TaskVector {
 public:
  TaskVector() = default;
  /// @throws InputError if an element refers to a body or DoF the model does not have, has
  /// no components, or (kAxisPolar, kGaze) has a zero axis.
  TaskVector(const KinematicModel& model, std::vector<TaskElement> elements);

  int dim() const { return dim_; }
  int num_dofs() const { return num_dofs_; }
  const std::vector<TaskElement>& elements() const { return elements_; }
  /// Row offset of element i in x and J.
  int offset(int i) const { return offsets_[i]; }
  int FindElement(const std::string& name) const;
  std::vector<std::string> ComponentNames() const;

  /// The DoFs row i of J may depend on, for any q: the joints that move the row's effector
  /// or reference body (every massive joint for the centre of mass), sorted. The entries of
  /// J outside them are zero at every configuration.
  const std::vector<int>& row_dofs(int i) const { return row_dofs_[i]; }

  /// x(q) and, if J is non-null, J(q) (dim × num_dofs) from an updated KinematicState.
  void Evaluate(const KinematicState& state, Eigen::Ref<Eigen::VectorXd> x,
                Eigen::MatrixXd* J) const;
  /// a − b with angular components wrapped into (−π, π].
  Eigen::VectorXd Difference(const Eigen::Ref<const Eigen::VectorXd>& a,
                             const Eigen::Ref<const Eigen::VectorXd>& b) const;
  /// In-place form of Difference for hot loops.
  void Difference(const Eigen::Ref<const Eigen::VectorXd>& a,
                  const Eigen::Ref<const Eigen::VectorXd>& b,
                  Eigen::Ref<Eigen::VectorXd> out) const;

 private:
  std::vector<TaskElement> elements_;
  std::vector<int> offsets_;
  std::vector<int> angular_;  // row indices of angular components
  std::vector<std::vector<int>> row_dofs_;
  int dim_ = 0;
  int num_dofs_ = 0;
};

/// Evaluate() keeps its scratch Jacobians on the stack (no allocation, thread-safe); models
/// may have at most this many degrees of freedom.
inline constexpr int kMaxTaskDofs = 256;

}  // namespace fg::models
