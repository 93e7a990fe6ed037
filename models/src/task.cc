#include "fg/models/task.h"

#include <cmath>
#include <utility>

#include "fg/models/error.h"

namespace fg::models {
namespace {

using Matrix3X = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxTaskDofs>;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Orthonormal u, v with u × v = w for a unit w: the camera's image axes for a view axis w.
void ImageAxes(const Eigen::Vector3d& w, Eigen::Vector3d* u, Eigen::Vector3d* v) {
  Eigen::Vector3d e = Eigen::Vector3d::UnitX();
  if (std::abs(w.x()) > std::abs(w.y()) || std::abs(w.x()) > std::abs(w.z())) {
    e = std::abs(w.y()) < std::abs(w.z()) ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  }
  *u = (e - e.dot(w) * w).normalized();
  *v = w.cross(*u);
}

const char* kXyz[3] = {"x", "y", "z"};

}  // namespace

double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);  // into [−π, π]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

const char* ToString(TaskType type) {
  switch (type) {
    case TaskType::kPosition: return "position";
    case TaskType::kAxisPolar: return "axis_polar";
    case TaskType::kOrientation: return "orientation";
    case TaskType::kCenterOfMass: return "center_of_mass";
    case TaskType::kGaze: return "gaze";
    case TaskType::kJoints: return "joints";
  }
  return "?";
}

int TaskElement::dim() const {
  switch (type) {
    case TaskType::kPosition:
    case TaskType::kCenterOfMass:
      return int{mask[0]} + int{mask[1]} + int{mask[2]};
    case TaskType::kAxisPolar:
    case TaskType::kGaze:
      return 2;
    case TaskType::kOrientation:
      return 3;
    case TaskType::kJoints:
      return static_cast<int>(dofs.size());
  }
  return 0;
}

std::vector<std::string> TaskElement::ComponentNames() const {
  std::vector<std::string> names;
  switch (type) {
    case TaskType::kPosition:
    case TaskType::kCenterOfMass:
      for (int i = 0; i < 3; ++i) {
        if (mask[i]) names.push_back(name + "." + kXyz[i]);
      }
      break;
    case TaskType::kAxisPolar:
      names = {name + ".phi", name + ".theta"};
      break;
    case TaskType::kGaze:
      names = {name + ".u", name + ".v"};
      break;
    case TaskType::kOrientation:
      names = {name + ".roll", name + ".pitch", name + ".yaw"};
      break;
    case TaskType::kJoints:
      for (size_t i = 0; i < dofs.size(); ++i) names.push_back(name + "." + std::to_string(i));
      break;
  }
  return names;
}

std::vector<bool> TaskElement::AngularComponents() const {
  switch (type) {
    case TaskType::kAxisPolar:
    case TaskType::kGaze:
    case TaskType::kOrientation:
      return std::vector<bool>(dim(), true);
    default:
      return std::vector<bool>(dim(), false);
  }
}

TaskElement TaskElement::Position(std::string name, int effector, int reference,
                                  const Eigen::Vector3d& point_E, std::array<bool, 3> mask) {
  TaskElement e;
  e.type = TaskType::kPosition;
  e.name = std::move(name);
  e.effector = effector;
  e.reference = reference;
  e.point_E = point_E;
  e.mask = mask;
  return e;
}

TaskElement TaskElement::AxisPolar(std::string name, int effector, const Eigen::Vector3d& axis_E,
                                   int reference) {
  TaskElement e;
  e.type = TaskType::kAxisPolar;
  e.name = std::move(name);
  e.effector = effector;
  e.reference = reference;
  e.axis_E = axis_E;
  return e;
}

TaskElement TaskElement::Orientation(std::string name, int effector, int reference) {
  TaskElement e;
  e.type = TaskType::kOrientation;
  e.name = std::move(name);
  e.effector = effector;
  e.reference = reference;
  return e;
}

TaskElement TaskElement::CenterOfMass(std::string name, std::array<bool, 3> mask, int reference) {
  TaskElement e;
  e.type = TaskType::kCenterOfMass;
  e.name = std::move(name);
  e.reference = reference;
  e.mask = mask;
  return e;
}

TaskElement TaskElement::Gaze(std::string name, int effector, int reference,
                              const Eigen::Vector3d& target_R) {
  TaskElement e;
  e.type = TaskType::kGaze;
  e.name = std::move(name);
  e.effector = effector;
  e.reference = reference;
  e.target_R = target_R;
  return e;
}

TaskElement TaskElement::Joints(std::string name, std::vector<int> dofs) {
  TaskElement e;
  e.type = TaskType::kJoints;
  e.name = std::move(name);
  e.dofs = std::move(dofs);
  return e;
}

namespace {

// The DoFs an element's rows may depend on (kJoints: each row its own, see the caller).
std::vector<int> ElementDofs(const KinematicModel& model, const TaskElement& e) {
  std::vector<bool> uses(static_cast<size_t>(model.num_dofs()), false);
  auto add_support = [&](int b) {
    for (const int s : model.body(b).support) uses[static_cast<size_t>(model.body(s).dof)] = true;
  };
  add_support(e.reference);
  if (e.type == TaskType::kCenterOfMass) {
    // A joint moves the centre of mass if its subtree carries mass.
    std::vector<double> subtree(static_cast<size_t>(model.num_bodies()), 0.0);
    for (int b = model.num_bodies() - 1; b >= 1; --b) {
      subtree[static_cast<size_t>(b)] += model.com_mass(b);
      subtree[static_cast<size_t>(model.body(b).parent)] += subtree[static_cast<size_t>(b)];
      if (model.body(b).dof >= 0 && subtree[static_cast<size_t>(b)] > 0.0) {
        uses[static_cast<size_t>(model.body(b).dof)] = true;
      }
    }
  } else if (e.type != TaskType::kJoints) {
    add_support(e.effector);
  }
  std::vector<int> dofs;
  for (int i = 0; i < model.num_dofs(); ++i) {
    if (uses[static_cast<size_t>(i)]) dofs.push_back(i);
  }
  return dofs;
}

}  // namespace

TaskVector::TaskVector(const KinematicModel& model, std::vector<TaskElement> elements)
    : elements_(std::move(elements)), num_dofs_(model.num_dofs()) {
  FG_THROW_UNLESS(num_dofs_ <= kMaxTaskDofs, "the model has ", num_dofs_,
                  " degrees of freedom; task vectors support at most ", kMaxTaskDofs);
  for (TaskElement& e : elements_) {
    FG_THROW_UNLESS(e.effector >= 0 && e.effector < model.num_bodies(), "task element '", e.name,
                    "' refers to effector body ", e.effector, " of ", model.num_bodies());
    FG_THROW_UNLESS(e.reference >= 0 && e.reference < model.num_bodies(), "task element '",
                    e.name, "' refers to reference body ", e.reference, " of ",
                    model.num_bodies());
    FG_THROW_UNLESS(e.dim() > 0, "task element '", e.name, "' has no components");
    for (const int d : e.dofs) {
      FG_THROW_UNLESS(d >= 0 && d < model.num_dofs(), "task element '", e.name,
                      "' refers to degree of freedom ", d, " of ", model.num_dofs());
    }
    if (e.type == TaskType::kAxisPolar || e.type == TaskType::kGaze) {
      const double n = e.axis_E.norm();
      FG_THROW_UNLESS(n > 1e-9 && std::isfinite(n), "task element '", e.name,
                      "' has a zero axis");
      e.axis_E /= n;
    }
    offsets_.push_back(dim_);
    const std::vector<int> dofs = ElementDofs(model, e);
    for (int i = 0; i < e.dim(); ++i) {
      row_dofs_.push_back(e.type == TaskType::kJoints ? std::vector<int>{e.dofs[i]} : dofs);
    }
    const std::vector<bool> angular = e.AngularComponents();
    for (int i = 0; i < e.dim(); ++i) {
      if (angular[i]) angular_.push_back(dim_ + i);
    }
    dim_ += e.dim();
  }
}

int TaskVector::FindElement(const std::string& name) const {
  for (size_t i = 0; i < elements_.size(); ++i) {
    if (elements_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<std::string> TaskVector::ComponentNames() const {
  std::vector<std::string> names;
  for (const TaskElement& e : elements_) {
    for (std::string& n : e.ComponentNames()) names.push_back(std::move(n));
  }
  return names;
}

void TaskVector::Difference(const Eigen::Ref<const Eigen::VectorXd>& a,
                            const Eigen::Ref<const Eigen::VectorXd>& b,
                            Eigen::Ref<Eigen::VectorXd> out) const {
  FG_DEMAND(a.size() == dim_ && b.size() == dim_ && out.size() == dim_);
  out = a - b;
  for (const int i : angular_) out[i] = WrapAngle(out[i]);
}

Eigen::VectorXd TaskVector::Difference(const Eigen::Ref<const Eigen::VectorXd>& a,
                                       const Eigen::Ref<const Eigen::VectorXd>& b) const {
  Eigen::VectorXd out(dim_);
  Difference(a, b, out);
  return out;
}

void TaskVector::Evaluate(const KinematicState& state, Eigen::Ref<Eigen::VectorXd> x,
                          Eigen::MatrixXd* J) const {
  FG_THROW_UNLESS(state.model().num_dofs() == num_dofs_, "task vector built for ", num_dofs_,
                  " degrees of freedom evaluated on a model with ", state.model().num_dofs());
  FG_DEMAND(x.size() == dim_);
  const int n = num_dofs_;
  if (J != nullptr) {
    if (J->rows() != dim_ || J->cols() != n) J->resize(dim_, n);
    J->setZero();
  }
  Matrix3X Ja(3, n), Jb(3, n);
  for (size_t i = 0; i < elements_.size(); ++i) {
    const TaskElement& e = elements_[i];
    const int row = offsets_[i];
    const Eigen::Isometry3d& X_WR = state.X_WB(e.reference);
    const Eigen::Matrix3d R_RW = X_WR.linear().transpose();
    const bool relative = e.reference != 0;
    switch (e.type) {
      case TaskType::kPosition:
      case TaskType::kCenterOfMass: {
        Eigen::Vector3d p_W;
        if (e.type == TaskType::kPosition) {
          p_W = state.X_WB(e.effector) * e.point_E;
          if (J) state.PointJacobian(e.effector, p_W, Ja);
        } else {
          p_W = state.com_W();
          if (J) state.CenterOfMassJacobian(Ja);
        }
        // x = R_WRᵀ (p − o_R); ẋ = R_WRᵀ (ṗ − v_R(p)), v_R(p) the velocity of p fixed in R.
        const Eigen::Vector3d p_R = R_RW * (p_W - X_WR.translation());
        if (J && relative) {
          state.PointJacobian(e.reference, p_W, Jb);
          Ja -= Jb;
        }
        int k = 0;
        for (int c = 0; c < 3; ++c) {
          if (!e.mask[c]) continue;
          x[row + k] = p_R[c];
          if (J) J->row(row + k).noalias() = R_RW.row(c) * Ja;
          ++k;
        }
        break;
      }
      case TaskType::kAxisPolar: {
        const Eigen::Vector3d a_W = state.X_WB(e.effector).linear() * e.axis_E;
        const Eigen::Vector3d a = R_RW * a_W;
        const double rho2 = a.x() * a.x() + a.y() * a.y();
        const double rho = std::sqrt(rho2);
        x[row] = std::atan2(a.y(), a.x());  // φ
        x[row + 1] = std::atan2(rho, a.z());  // θ
        if (J) {
          // ȧ = −R_WRᵀ [a_W]× (ω_E − ω_R)
          state.AngularJacobian(e.effector, Ja);
          if (relative) {
            state.AngularJacobian(e.reference, Jb);
            Ja -= Jb;
          }
          const Eigen::Matrix3d M = -R_RW * Skew(a_W);
          Jb.noalias() = M * Ja;  // ∂a/∂q
          const double r2 = std::max(rho2, 1e-24);
          const double r = std::max(rho, 1e-12);
          const Eigen::RowVector3d dphi(-a.y() / r2, a.x() / r2, 0.0);
          const double den = rho2 + a.z() * a.z();
          const Eigen::RowVector3d dtheta(a.z() * a.x() / (r * den), a.z() * a.y() / (r * den),
                                          -rho / den);
          J->row(row).noalias() = dphi * Jb;
          J->row(row + 1).noalias() = dtheta * Jb;
        }
        break;
      }
      case TaskType::kOrientation: {
        const Eigen::Matrix3d Rr = R_RW * state.X_WB(e.effector).linear();
        const double roll = std::atan2(Rr(2, 1), Rr(2, 2));
        const double pitch = std::atan2(-Rr(2, 0), std::hypot(Rr(2, 1), Rr(2, 2)));
        const double yaw = std::atan2(Rr(1, 0), Rr(0, 0));
        x[row] = roll;
        x[row + 1] = pitch;
        x[row + 2] = yaw;
        if (J) {
          state.AngularJacobian(e.effector, Ja);
          if (relative) {
            state.AngularJacobian(e.reference, Jb);
            Ja -= Jb;
          }
          Jb.noalias() = R_RW * Ja;  // ω of the relative rotation, reference frame
          // ω = E [ṙ ṗ ẏ]ᵀ, E = [cy cp, −sy, 0; sy cp, cy, 0; −sp, 0, 1]; inverted row by row.
          const double cy = std::cos(yaw), sy = std::sin(yaw);
          const double cp = std::cos(pitch), sp = std::sin(pitch);
          const double icp = 1.0 / (std::abs(cp) > 1e-12 ? cp : 1e-12);
          const Eigen::RowVector3d droll(cy * icp, sy * icp, 0.0);
          const Eigen::RowVector3d dpitch(-sy, cy, 0.0);
          const Eigen::RowVector3d dyaw(sp * cy * icp, sp * sy * icp, 1.0);
          J->row(row).noalias() = droll * Jb;
          J->row(row + 1).noalias() = dpitch * Jb;
          J->row(row + 2).noalias() = dyaw * Jb;
        }
        break;
      }
      case TaskType::kGaze: {
        const Eigen::Isometry3d& X_WC = state.X_WB(e.effector);
        const Eigen::Vector3d p_T = X_WR * e.target_R;
        const Eigen::Vector3d d_C = X_WC.linear().transpose() * (p_T - X_WC.translation());
        Eigen::Vector3d u, v;
        ImageAxes(e.axis_E, &u, &v);
        const double du = d_C.dot(u), dv = d_C.dot(v), dw = d_C.dot(e.axis_E);
        x[row] = std::atan2(du, dw);
        x[row + 1] = std::atan2(dv, dw);
        if (J) {
          // ḋ_C = R_WCᵀ (v_R(p_T) − v_C(p_T)): the target moves with R, the camera with C.
          state.PointJacobian(e.reference, p_T, Ja);
          state.PointJacobian(e.effector, p_T, Jb);
          Ja -= Jb;
          Jb.noalias() = X_WC.linear().transpose() * Ja;  // ∂d_C/∂q
          const double nu = du * du + dw * dw, nv = dv * dv + dw * dw;
          const Eigen::RowVector3d gu = (dw * u.transpose() - du * e.axis_E.transpose()) / nu;
          const Eigen::RowVector3d gv = (dw * v.transpose() - dv * e.axis_E.transpose()) / nv;
          J->row(row).noalias() = gu * Jb;
          J->row(row + 1).noalias() = gv * Jb;
        }
        break;
      }
      case TaskType::kJoints: {
        for (size_t k = 0; k < e.dofs.size(); ++k) {
          x[row + k] = state.q()[e.dofs[k]];
          if (J) (*J)(row + k, e.dofs[k]) = 1.0;
        }
        break;
      }
    }
  }
}

}  // namespace fg::models
