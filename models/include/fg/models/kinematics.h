#pragma once
/// @file
/// Forward kinematics and geometric Jacobians over a KinematicModel. KinematicState is the
/// mutable workspace (one per thread); all buffers are sized at construction, so Update() and
/// the Jacobian calls do not allocate.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "fg/models/kinematic_model.h"

namespace fg::models {

class KinematicState {
 public:
  /// Keeps a reference to `model`, which must outlive the state.
  explicit KinematicState(const KinematicModel& model);

  const KinematicModel& model() const { return *model_; }

  /// Forward kinematics of every body for the configuration q (size num_dofs()), and the
  /// centre of mass. @throws InputError if q has the wrong size or a non-finite entry.
  void Update(const Eigen::Ref<const Eigen::VectorXd>& q);

  const Eigen::VectorXd& q() const { return q_; }
  /// Pose of body b in the world.
  const Eigen::Isometry3d& X_WB(int b) const { return X_WB_[b]; }
  /// Joint axis of body b in the world (meaningful where the joint moves).
  const Eigen::Vector3d& axis_W(int b) const { return axis_W_[b]; }
  /// Centre of mass of the moving bodies in the world [m] (see KinematicModel::com_mass).
  const Eigen::Vector3d& com_W() const { return com_W_; }

  /// Linear velocity Jacobian (3 × num_dofs) of the point p_W, moving with body b.
  void PointJacobian(int b, const Eigen::Vector3d& p_W, Eigen::Ref<Eigen::MatrixXd> Jv) const;
  /// Angular velocity Jacobian (3 × num_dofs) of body b, world frame.
  void AngularJacobian(int b, Eigen::Ref<Eigen::MatrixXd> Jw) const;
  /// Geometric Jacobian (6 × num_dofs): rows 0–2 linear velocity of the point p_W on body b,
  /// rows 3–5 angular velocity, both in the world frame.
  void FrameJacobian(int b, const Eigen::Vector3d& p_W, Eigen::Ref<Eigen::MatrixXd> J) const;
  /// Jacobian (3 × num_dofs) of com_W().
  void CenterOfMassJacobian(Eigen::Ref<Eigen::MatrixXd> J) const;

 private:
  const KinematicModel* model_;
  Eigen::VectorXd q_;
  std::vector<Eigen::Isometry3d> X_WB_;
  std::vector<Eigen::Vector3d> axis_W_;
  std::vector<double> subtree_mass_;
  std::vector<Eigen::Vector3d> subtree_moment_W_;  // Σ m_i c_i over the subtree [kg m]
  Eigen::Vector3d com_W_ = Eigen::Vector3d::Zero();
};

}  // namespace fg::models
