#pragma once
/// @file
/// Second-order task kinematics: derivatives of a TaskVector's Jacobian J(q) = ∂x/∂q, for the
/// exact backward pass of the optimizer (paper Table I, (A.11): ∂_q J^# needs ∂_q J).
///
/// Both functions are analytic. They propagate body velocities along a direction from the root
/// (forward) or body wrenches toward the root (reverse), using ȧ_s = ω_s × a_s for the world
/// joint axes, the velocities of the lever-arm points, the rate of the reference frame, and the
/// second derivatives of the atan2 / polar / roll-pitch-yaw maps. Stateless: all scratch lives
/// in a TaskDerivativeWorkspace, one per thread; with a workspace neither call allocates.

#include <Eigen/Core>
#include <vector>

#include "fg/models/kinematic_model.h"
#include "fg/models/kinematics.h"
#include "fg/models/task.h"

namespace fg::models {

/// Scratch buffers for TaskJacobianDerivative() and ContractedJacobianGradient(), sized once for
/// a model. Its contents between calls are unspecified; callers only construct and pass it.
struct TaskDerivativeWorkspace {
  /// Sizes every buffer for `model` (any model with the same numbers of bodies and DoF works).
  explicit TaskDerivativeWorkspace(const KinematicModel& model);

  int num_bodies = 0;
  int num_dofs = 0;
  // Per body, world frame, indexed by body.
  std::vector<Eigen::Vector3d> w_W;               // forward: angular velocity along v
  std::vector<Eigen::Vector3d> v_W;               // forward: velocity of the body origin
  std::vector<Eigen::Vector3d> f_W;               // reverse: applied force
  std::vector<Eigen::Vector3d> n_W;               // reverse: applied moment about the world origin
  std::vector<Eigen::Vector3d> com_W;             // centre of mass of the body alone [m]
  std::vector<double> subtree_mass;               // [kg]
  std::vector<Eigen::Vector3d> subtree_moment_W;  // Σ m c over the subtree [kg m]
  std::vector<Eigen::Vector3d> subtree_rate_W;    // forward: its rate along the direction
  std::vector<Eigen::Vector3d> com_force_W;       // reverse: force per kg on the subtree
  // 3 × num_dofs scratch Jacobians.
  Eigen::Matrix3Xd Z, Z_dot, Y, Y_dot;
};

/// dJ = Σ_k (∂J/∂q_k) v_k: the rate of change of the task Jacobian along the direction v.
/// @param task   the task vector (dim × num_dofs Jacobian).
/// @param state  forward kinematics updated at q (its model is the task's model).
/// @param v      direction in configuration space, size num_dofs.
/// @param dJ     output, resized to dim × num_dofs if needed; rows in the task's order, each in
///               the units of J per unit of v (angular rows in rad, relative rows in the
///               reference body's frame, as J).
/// @param workspace scratch sized for the model.
/// @throws InputError if v's size or the model does not match the task or the workspace.
void TaskJacobianDerivative(const TaskVector& task, const KinematicState& state,
                            const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::MatrixXd* dJ,
                            TaskDerivativeWorkspace* workspace);

/// As above with a temporary workspace (allocates; use the workspace form in hot loops).
void TaskJacobianDerivative(const TaskVector& task, const KinematicState& state,
                            const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::MatrixXd* dJ);

/// g_k = Σ_ij G_ij ∂J_ij/∂q_k: the gradient of ⟨G, J(q)⟩ for a fixed G, computed in one reverse
/// sweep (cost about that of one J, independent of the number of task rows).
/// @param task   the task vector.
/// @param state  forward kinematics updated at q.
/// @param G      weights, dim × num_dofs (the adjoint's coefficient of J).
/// @param g      output, size num_dofs.
/// @param workspace scratch sized for the model.
/// @throws InputError if G's or g's size or the model does not match the task or the
/// workspace.
void ContractedJacobianGradient(const TaskVector& task, const KinematicState& state,
                                const Eigen::Ref<const Eigen::MatrixXd>& G,
                                Eigen::Ref<Eigen::VectorXd> g, TaskDerivativeWorkspace* workspace);

/// As above with a temporary workspace (allocates; use the workspace form in hot loops).
void ContractedJacobianGradient(const TaskVector& task, const KinematicState& state,
                                const Eigen::Ref<const Eigen::MatrixXd>& G,
                                Eigen::Ref<Eigen::VectorXd> g);

}  // namespace fg::models
