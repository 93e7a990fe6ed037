#include "fg/models/kinematics.h"

#include <cmath>

#include "fg/models/error.h"

namespace fg::models {
namespace {

// R · Rot(axis, θ), with a shortcut for the principal axes most joints use.
void RotateAbout(const Eigen::Vector3d& axis, double angle, Eigen::Matrix3d* R) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix3d& M = *R;
  if (axis == Eigen::Vector3d::UnitX()) {
    const Eigen::Vector3d c1 = M.col(1), c2 = M.col(2);
    M.col(1) = c * c1 + s * c2;
    M.col(2) = c * c2 - s * c1;
  } else if (axis == Eigen::Vector3d::UnitY()) {
    const Eigen::Vector3d c0 = M.col(0), c2 = M.col(2);
    M.col(0) = c * c0 - s * c2;
    M.col(2) = s * c0 + c * c2;
  } else if (axis == Eigen::Vector3d::UnitZ()) {
    const Eigen::Vector3d c0 = M.col(0), c1 = M.col(1);
    M.col(0) = c * c0 + s * c1;
    M.col(1) = c * c1 - s * c0;
  } else {
    M = M * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  }
}

}  // namespace

KinematicState::KinematicState(const KinematicModel& model)
    : model_(&model),
      q_(Eigen::VectorXd::Zero(model.num_dofs())),
      X_WB_(model.num_bodies(), Eigen::Isometry3d::Identity()),
      axis_W_(model.num_bodies(), Eigen::Vector3d::UnitZ()),
      subtree_mass_(model.num_bodies(), 0.0),
      subtree_moment_W_(model.num_bodies(), Eigen::Vector3d::Zero()) {
  Update(q_);
}

void KinematicState::Update(const Eigen::Ref<const Eigen::VectorXd>& q) {
  const KinematicModel& model = *model_;
  FG_THROW_UNLESS(q.size() == model.num_dofs(), "configuration has ", q.size(),
                  " entries, the model has ", model.num_dofs(), " degrees of freedom");
  FG_THROW_UNLESS(q.allFinite(), "configuration has a non-finite entry");
  q_ = q;
  const int n = model.num_bodies();
  X_WB_[0].setIdentity();
  for (int b = 1; b < n; ++b) {
    const Body& body = model.body(b);
    const Eigen::Isometry3d& X_WP = X_WB_[body.parent];
    Eigen::Isometry3d& X_WB = X_WB_[b];
    // X_WB = X_WP · X_PJ · Motion(θ)
    Eigen::Matrix3d R_WB;
    R_WB.noalias() = X_WP.linear() * body.X_PJ.linear();
    Eigen::Vector3d p_WB = X_WP.translation();
    p_WB.noalias() += X_WP.linear() * body.X_PJ.translation();
    if (body.dof >= 0) {
      const double theta = body.multiplier * q_[body.dof] + body.offset;
      if (body.joint_type == JointType::kPrismatic) {
        p_WB.noalias() += R_WB * (body.axis_J * theta);
      } else {
        RotateAbout(body.axis_J, theta, &R_WB);
      }
      axis_W_[b].noalias() = R_WB * body.axis_J;
    }
    X_WB.linear() = R_WB;
    X_WB.translation() = p_WB;
  }
  // Subtree masses and first moments, leaves first, for the COM and its Jacobian.
  for (int b = 0; b < n; ++b) {
    subtree_mass_[b] = model.com_mass(b);
    subtree_moment_W_[b] = model.com_mass(b) * (X_WB_[b] * model.body(b).com_B);
  }
  for (int b = n - 1; b >= 1; --b) {
    const int p = model.body(b).parent;
    subtree_mass_[p] += subtree_mass_[b];
    subtree_moment_W_[p] += subtree_moment_W_[b];
  }
  com_W_ = subtree_mass_[0] > 0.0 ? Eigen::Vector3d(subtree_moment_W_[0] / subtree_mass_[0])
                                  : Eigen::Vector3d::Zero();
}

void KinematicState::PointJacobian(int b, const Eigen::Vector3d& p_W,
                                   Eigen::Ref<Eigen::MatrixXd> Jv) const {
  FG_DEMAND(Jv.rows() == 3 && Jv.cols() == model_->num_dofs());
  Jv.setZero();
  for (const int s : model_->body(b).support) {
    const Body& body = model_->body(s);
    if (body.joint_type == JointType::kPrismatic) {
      Jv.block<3, 1>(0, body.dof) += body.multiplier * axis_W_[s];
    } else {
      Jv.block<3, 1>(0, body.dof) += body.multiplier * axis_W_[s].cross(p_W - X_WB_[s].translation());
    }
  }
}

void KinematicState::AngularJacobian(int b, Eigen::Ref<Eigen::MatrixXd> Jw) const {
  FG_DEMAND(Jw.rows() == 3 && Jw.cols() == model_->num_dofs());
  Jw.setZero();
  for (const int s : model_->body(b).support) {
    const Body& body = model_->body(s);
    if (body.joint_type != JointType::kPrismatic) {
      Jw.col(body.dof) += body.multiplier * axis_W_[s];
    }
  }
}

void KinematicState::FrameJacobian(int b, const Eigen::Vector3d& p_W,
                                   Eigen::Ref<Eigen::MatrixXd> J) const {
  FG_DEMAND(J.rows() == 6 && J.cols() == model_->num_dofs());
  J.setZero();
  for (const int s : model_->body(b).support) {
    const Body& body = model_->body(s);
    if (body.joint_type == JointType::kPrismatic) {
      J.col(body.dof).head<3>() += body.multiplier * axis_W_[s];
    } else {
      J.col(body.dof).head<3>() +=
          body.multiplier * axis_W_[s].cross(p_W - X_WB_[s].translation());
      J.col(body.dof).tail<3>() += body.multiplier * axis_W_[s];
    }
  }
}

void KinematicState::CenterOfMassJacobian(Eigen::Ref<Eigen::MatrixXd> J) const {
  FG_DEMAND(J.rows() == 3 && J.cols() == model_->num_dofs());
  J.setZero();
  const double total = subtree_mass_[0];
  if (total <= 0.0) return;
  const double inv_total = 1.0 / total;
  const int n = model_->num_bodies();
  for (int s = 1; s < n; ++s) {
    const Body& body = model_->body(s);
    if (body.dof < 0 || subtree_mass_[s] == 0.0) continue;
    const double w = body.multiplier * inv_total;
    if (body.joint_type == JointType::kPrismatic) {
      J.block<3, 1>(0, body.dof) += (w * subtree_mass_[s]) * axis_W_[s];
    } else {
      // ∂c/∂θ = (m_sub / M) · axis × (c_sub − o) = axis × (h_sub − m_sub o) / M
      J.block<3, 1>(0, body.dof) += w * axis_W_[s].cross(subtree_moment_W_[s] -
                                              subtree_mass_[s] * X_WB_[s].translation());
    }
  }
}

}  // namespace fg::models
