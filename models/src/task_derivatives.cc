#include "fg/models/task_derivatives.h"

#include <algorithm>
#include <cmath>

#include "fg/models/error.h"

// Notation. Every task element is x = f(y) with J = Df(y) · Y, Y = ∂y/∂q (3 × n):
//   kPosition      y = R_WFᵀ (p − o_F),  Y = R_WFᵀ (J_E(p) − J_F(p)),  f = component mask
//   kCenterOfMass  y = R_WFᵀ (c − o_F),  Y = R_WFᵀ (J_c − J_F(c)),     f = component mask
//   kGaze          y = d = R_WCᵀ (p_T − o_C), Y = R_WCᵀ (J_R(p_T) − J_C(p_T)), f = two atan2
//   kAxisPolar     y = a = R_WRᵀ a_W,    Y = R_WRᵀ (Ω × a_W), Ω = Jω_E − Jω_R, f = polar angles
//   kOrientation   J = B(x) · R_WRᵀ Ω, B the inverse of the roll-pitch-yaw rate matrix
// where J_b(p) is the Jacobian of the point p held fixed on body b, whose column for the joint
// of body s (axis a_s, origin o_s, multiplier μ_s) is μ_s a_s × (p − o_s), or μ_s a_s if
// prismatic. Along a direction v every body has an angular velocity ω_b and an origin velocity
// v_b; then ȧ_s = ω_s × a_s, ȯ_s = v_s, ṗ = v_O(p) for the body O that carries p, and
// d(R_WFᵀ Z) = R_WFᵀ (Ż − ω_F × Z).
//
// Forward (TaskJacobianDerivative): one root-to-leaf sweep for ω_b, v_b, then
// dJ = (D²f · ẏ) · Y + Df · Ẏ per element.
// Reverse (ContractedJacobianGradient): ∇_q ⟨G, J⟩ is a sum of terms ω_bᵀ m and v_b(p)ᵀ f,
// i.e. moments m and forces f applied to bodies; their Jacobian-transpose image is what a
// static force analysis gives: g_k = Σ_s μ_s a_s · (N_s − o_s × F_s) over the joints s of
// DoF k, (F_s, N_s) the wrench (about the world origin) summed over the subtree of s.

namespace fg::models {
namespace {

using Eigen::Matrix3d;
using Eigen::Matrix3Xd;
using Eigen::Vector3d;

// Jacobian "body" that stands for the whole model's centre of mass.
constexpr int kCom = -1;

Matrix3d Skew(const Vector3d& v) {
  Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// The image axes TaskVector::Evaluate uses for a gaze view axis w: orthonormal u, v with
// u × v = w, u from the world axis along which w has its smallest component.
void ImageAxes(const Vector3d& w, Vector3d* u, Vector3d* v) {
  Vector3d e = Vector3d::UnitX();
  if (std::abs(w.x()) > std::abs(w.y()) || std::abs(w.x()) > std::abs(w.z())) {
    e = std::abs(w.y()) < std::abs(w.z()) ? Vector3d::UnitY() : Vector3d::UnitZ();
  }
  *u = (e - e.dot(w) * w).normalized();
  *v = w.cross(*u);
}

bool IsPrismatic(const Body& body) { return body.joint_type == JointType::kPrismatic; }

// φ = atan2(a_y, a_x), θ = atan2(ρ, a_z), ρ = √(a_x² + a_y²): the gradients (with the clamps
// TaskVector::Evaluate uses) and their rates along u, i.e. the Hessians applied to u.
class PolarMap {
 public:
  explicit PolarMap(const Vector3d& a) : a_(a) {
    rho2_ = a.x() * a.x() + a.y() * a.y();
    rho_ = std::sqrt(rho2_);
    r2_ = std::max(rho2_, 1e-24);
    r_ = std::max(rho_, 1e-12);
    den_ = rho2_ + a.z() * a.z();
    grad_phi_ << -a.y() / r2_, a.x() / r2_, 0.0;
    kappa_ = a.z() / (r_ * den_);
    grad_theta_ << kappa_ * a.x(), kappa_ * a.y(), -rho_ / den_;
  }
  const Vector3d& grad_phi() const { return grad_phi_; }
  const Vector3d& grad_theta() const { return grad_theta_; }

  Vector3d PhiRate(const Vector3d& u) const {
    const double s2 = 2.0 * (a_.x() * u.x() + a_.y() * u.y());  // (ρ²)˙
    const double r4 = r2_ * r2_;
    return Vector3d(-u.y() / r2_ + a_.y() * s2 / r4, u.x() / r2_ - a_.x() * s2 / r4, 0.0);
  }
  Vector3d ThetaRate(const Vector3d& u) const {
    const double s = a_.x() * u.x() + a_.y() * u.y();
    const double rho_dot = s / r_;
    const double den_dot = 2.0 * (s + a_.z() * u.z());
    // κ = a_z / (ρ r²), λ = ρ / r²; ∇θ = κ (a_x, a_y, 0) − λ e_z.
    const double kappa_dot = u.z() / (r_ * den_) - a_.z() * rho_dot / (r_ * r_ * den_) -
                             a_.z() * den_dot / (r_ * den_ * den_);
    const double lambda_dot = rho_dot / den_ - rho_ * den_dot / (den_ * den_);
    return Vector3d(kappa_dot * a_.x() + kappa_ * u.x(), kappa_dot * a_.y() + kappa_ * u.y(),
                    -lambda_dot);
  }

 private:
  Vector3d a_;
  double rho2_, rho_, r2_, r_, den_, kappa_;
  Vector3d grad_phi_, grad_theta_;
};

// x = atan2(α·d, w·d) for fixed unit axes α, w: the gradient in d and its rate along u.
class RatioAngle {
 public:
  RatioAngle(const Vector3d& alpha, const Vector3d& w, const Vector3d& d)
      : alpha_(alpha), w_(w), pa_(alpha.dot(d)), pw_(w.dot(d)) {
    norm2_ = pa_ * pa_ + pw_ * pw_;
    num_ = pw_ * alpha - pa_ * w;
    grad_ = num_ / norm2_;
  }
  const Vector3d& grad() const { return grad_; }
  Vector3d Rate(const Vector3d& u) const {
    const double ua = alpha_.dot(u), uw = w_.dot(u);
    const Vector3d num_dot = uw * alpha_ - ua * w_;
    const double norm2_dot = 2.0 * (pa_ * ua + pw_ * uw);
    return num_dot / norm2_ - num_ * (norm2_dot / (norm2_ * norm2_));
  }

 private:
  Vector3d alpha_, w_;
  double pa_, pw_, norm2_;
  Vector3d num_, grad_;
};

// Roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll): ẋ = B ω with ω the angular velocity in
// the reference frame, and B's partial derivatives (B depends on pitch and yaw only).
struct RpyMap {
  explicit RpyMap(const Matrix3d& R) {
    const double pitch = std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2)));
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    const double cp = std::cos(pitch), sp = std::sin(pitch);
    const double icp = 1.0 / (std::abs(cp) > 1e-12 ? cp : 1e-12);
    const double icp2 = icp * icp;
    B << cy * icp, sy * icp, 0.0,  //
        -sy, cy, 0.0,              //
        sp * cy * icp, sp * sy * icp, 1.0;
    dB_dpitch << cy * sp * icp2, sy * sp * icp2, 0.0,  //
        0.0, 0.0, 0.0,                                 //
        cy * icp2, sy * icp2, 0.0;
    dB_dyaw << -sy * icp, cy * icp, 0.0,  //
        -cy, -sy, 0.0,                    //
        -sp * sy * icp, sp * cy * icp, 0.0;
  }
  Matrix3d B, dB_dpitch, dB_dyaw;
};

void CheckSizes(const TaskVector& task, const KinematicState& state,
                const TaskDerivativeWorkspace& ws) {
  const KinematicModel& model = state.model();
  FG_THROW_UNLESS(model.num_dofs() == task.num_dofs(), "task vector built for ", task.num_dofs(),
                  " degrees of freedom differentiated on a model with ", model.num_dofs());
  FG_THROW_UNLESS(ws.num_bodies == model.num_bodies() && ws.num_dofs == model.num_dofs(),
                  "workspace sized for ", ws.num_bodies, " bodies and ", ws.num_dofs,
                  " degrees of freedom used with a model of ", model.num_bodies(), " and ",
                  model.num_dofs());
}

bool HasCenterOfMass(const TaskVector& task) {
  for (const TaskElement& e : task.elements()) {
    if (e.type == TaskType::kCenterOfMass) return true;
  }
  return false;
}

// Body centres of mass, subtree masses and first moments; with `rates`, also the rates of the
// moments along the direction held in ws->w_W, ws->v_W.
void MassProperties(const KinematicState& state, bool rates, TaskDerivativeWorkspace* ws) {
  const KinematicModel& model = state.model();
  const int n = model.num_bodies();
  for (int b = 0; b < n; ++b) {
    const Body& body = model.body(b);
    const Eigen::Isometry3d& X_WB = state.X_WB(b);
    ws->com_W[b] = X_WB * body.com_B;
    const double mass = model.com_mass(b);
    ws->subtree_mass[b] = mass;
    ws->subtree_moment_W[b] = mass * ws->com_W[b];
    if (rates) {
      ws->subtree_rate_W[b] =
          mass * (ws->v_W[b] + ws->w_W[b].cross(ws->com_W[b] - X_WB.translation()));
    }
  }
  for (int b = n - 1; b >= 1; --b) {
    const int p = model.body(b).parent;
    ws->subtree_mass[p] += ws->subtree_mass[b];
    ws->subtree_moment_W[p] += ws->subtree_moment_W[b];
    if (rates) ws->subtree_rate_W[p] += ws->subtree_rate_W[b];
  }
}

// ---------------------------------------------------------------------------------------------
// Forward: rates along a direction v.

// Angular velocity and origin velocity of every body along v, root first.
void VelocitySweep(const KinematicState& state, const Eigen::Ref<const Eigen::VectorXd>& v,
                   TaskDerivativeWorkspace* ws) {
  const KinematicModel& model = state.model();
  ws->w_W[0].setZero();
  ws->v_W[0].setZero();
  for (int b = 1; b < model.num_bodies(); ++b) {
    const Body& body = model.body(b);
    const int p = body.parent;
    Vector3d w = ws->w_W[p];
    Vector3d vel = ws->v_W[p] + w.cross(state.X_WB(b).translation() - state.X_WB(p).translation());
    if (body.dof >= 0) {
      const double rate = body.multiplier * v[body.dof];
      if (IsPrismatic(body)) {
        vel += rate * state.axis_W(b);
      } else {
        w += rate * state.axis_W(b);
      }
    }
    ws->w_W[b] = w;
    ws->v_W[b] = vel;
  }
}

// Velocity of the point p (world) held fixed on body b.
Vector3d PointVelocity(const KinematicState& state, const TaskDerivativeWorkspace& ws, int b,
                       const Vector3d& p) {
  return ws.v_W[b] + ws.w_W[b].cross(p - state.X_WB(b).translation());
}

// Z += σ J_b(p) and Z_dot += σ dJ_b(p)/dt, the point p moving at p_dot.
void AddPointColumns(const KinematicState& state, const TaskDerivativeWorkspace& ws, int b,
                     const Vector3d& p, const Vector3d& p_dot, double sign, Matrix3Xd* Z,
                     Matrix3Xd* Z_dot) {
  const KinematicModel& model = state.model();
  for (const int s : model.body(b).support) {
    const Body& body = model.body(s);
    const double mu = sign * body.multiplier;
    const Vector3d& a = state.axis_W(s);
    const Vector3d a_dot = ws.w_W[s].cross(a);  // ȧ_s = ω_s × a_s
    if (IsPrismatic(body)) {
      Z->col(body.dof) += mu * a;
      Z_dot->col(body.dof) += mu * a_dot;
    } else {
      // d/dt [a × (p − o)] = ȧ × (p − o) + a × (ṗ − ȯ)
      const Vector3d r = p - state.X_WB(s).translation();
      Z->col(body.dof) += mu * a.cross(r);
      Z_dot->col(body.dof) += mu * (a_dot.cross(r) + a.cross(p_dot - ws.v_W[s]));
    }
  }
}

// Z += J_c and Z_dot += dJ_c/dt for the whole model's centre of mass; needs MassProperties
// with rates. Column of joint s: (μ_s / M) a_s × (h_s − m_s o_s), (m_s, h_s) the subtree's mass
// and first moment; (μ_s m_s / M) a_s if prismatic.
void AddComColumns(const KinematicState& state, const TaskDerivativeWorkspace& ws, Matrix3Xd* Z,
                   Matrix3Xd* Z_dot) {
  const KinematicModel& model = state.model();
  const double total = ws.subtree_mass[0];
  if (total <= 0.0) return;
  for (int s = 1; s < model.num_bodies(); ++s) {
    const Body& body = model.body(s);
    const double m = ws.subtree_mass[s];
    if (body.dof < 0 || m == 0.0) continue;
    const double mu = body.multiplier / total;
    const Vector3d& a = state.axis_W(s);
    const Vector3d a_dot = ws.w_W[s].cross(a);
    if (IsPrismatic(body)) {
      Z->col(body.dof) += (mu * m) * a;
      Z_dot->col(body.dof) += (mu * m) * a_dot;
    } else {
      const Vector3d w = ws.subtree_moment_W[s] - m * state.X_WB(s).translation();
      const Vector3d w_dot = ws.subtree_rate_W[s] - m * ws.v_W[s];
      Z->col(body.dof) += mu * a.cross(w);
      Z_dot->col(body.dof) += mu * (a_dot.cross(w) + a.cross(w_dot));
    }
  }
}

// Z += σ Jω_b and Z_dot += σ dJω_b/dt.
void AddAngularColumns(const KinematicState& state, const TaskDerivativeWorkspace& ws, int b,
                       double sign, Matrix3Xd* Z, Matrix3Xd* Z_dot) {
  const KinematicModel& model = state.model();
  for (const int s : model.body(b).support) {
    const Body& body = model.body(s);
    if (IsPrismatic(body)) continue;
    const double mu = sign * body.multiplier;
    const Vector3d& a = state.axis_W(s);
    Z->col(body.dof) += mu * a;
    Z_dot->col(body.dof) += mu * ws.w_W[s].cross(a);
  }
}

// The rows of dJ for one element; Z, Z_dot, Y, Y_dot of the workspace are scratch.
void ElementRate(const TaskElement& e, const KinematicState& state, TaskDerivativeWorkspace* ws,
                 Eigen::Ref<Eigen::MatrixXd> dJ) {
  Matrix3Xd& Z = ws->Z;
  Matrix3Xd& Z_dot = ws->Z_dot;
  Matrix3Xd& Y = ws->Y;
  Matrix3Xd& Y_dot = ws->Y_dot;
  Z.setZero();
  Z_dot.setZero();
  const Eigen::Isometry3d& X_WR = state.X_WB(e.reference);
  const Matrix3d R_RW = X_WR.linear().transpose();
  const Vector3d& w_R = ws->w_W[e.reference];
  switch (e.type) {
    case TaskType::kPosition:
    case TaskType::kCenterOfMass: {
      Vector3d p, p_dot;
      if (e.type == TaskType::kPosition) {
        p = state.X_WB(e.effector) * e.point_E;
        p_dot = PointVelocity(state, *ws, e.effector, p);
        AddPointColumns(state, *ws, e.effector, p, p_dot, 1.0, &Z, &Z_dot);
      } else {
        const double total = ws->subtree_mass[0];
        p = state.com_W();
        p_dot = total > 0.0 ? Vector3d(ws->subtree_rate_W[0] / total) : Vector3d::Zero();
        AddComColumns(state, *ws, &Z, &Z_dot);
      }
      // relative: minus the point held fixed on R; then d(R_RW Z) = R_RW (Ż − ω_R × Z)
      AddPointColumns(state, *ws, e.reference, p, p_dot, -1.0, &Z, &Z_dot);
      Z_dot.noalias() -= Skew(w_R) * Z;
      int k = 0;
      for (int c = 0; c < 3; ++c) {
        if (!e.mask[c]) continue;
        dJ.row(k).noalias() = R_RW.row(c) * Z_dot;
        ++k;
      }
      break;
    }
    case TaskType::kGaze: {
      const int C = e.effector;
      const Eigen::Isometry3d& X_WC = state.X_WB(C);
      const Matrix3d R_CW = X_WC.linear().transpose();
      const Vector3d p_T = X_WR * e.target_R;
      const Vector3d p_T_dot = PointVelocity(state, *ws, e.reference, p_T);
      AddPointColumns(state, *ws, e.reference, p_T, p_T_dot, 1.0, &Z, &Z_dot);
      AddPointColumns(state, *ws, C, p_T, p_T_dot, -1.0, &Z, &Z_dot);
      Y.noalias() = R_CW * Z;
      Z_dot.noalias() -= Skew(ws->w_W[C]) * Z;
      Y_dot.noalias() = R_CW * Z_dot;
      const Vector3d d = R_CW * (p_T - X_WC.translation());
      const Vector3d d_dot = R_CW * (p_T_dot - PointVelocity(state, *ws, C, p_T));
      Vector3d u, v;
      ImageAxes(e.axis_E, &u, &v);
      const RatioAngle x_u(u, e.axis_E, d), x_v(v, e.axis_E, d);
      dJ.row(0).noalias() = x_u.Rate(d_dot).transpose() * Y + x_u.grad().transpose() * Y_dot;
      dJ.row(1).noalias() = x_v.Rate(d_dot).transpose() * Y + x_v.grad().transpose() * Y_dot;
      break;
    }
    case TaskType::kAxisPolar: {
      const int E = e.effector;
      AddAngularColumns(state, *ws, E, 1.0, &Z, &Z_dot);
      AddAngularColumns(state, *ws, e.reference, -1.0, &Z, &Z_dot);  // Z = Ω, Z_dot = Ω̇
      const Vector3d a_W = state.X_WB(E).linear() * e.axis_E;
      const Vector3d a_W_dot = ws->w_W[E].cross(a_W);
      const Vector3d a = R_RW * a_W;
      const Vector3d a_dot = R_RW * (ws->w_W[E] - w_R).cross(a_W);
      // Y = R_RW (Ω × a_W) = −R_RW [a_W]× Ω
      // Ẏ = R_RW (−[a_W]× Ω̇ − [ȧ_W]× Ω + [ω_R]× [a_W]× Ω)
      const Matrix3d S_a = Skew(a_W);
      const Matrix3d M1 = -R_RW * S_a;
      const Matrix3d M2 = R_RW * (Skew(w_R) * S_a - Skew(a_W_dot));
      Y.noalias() = M1 * Z;
      Y_dot.noalias() = M1 * Z_dot;
      Y_dot.noalias() += M2 * Z;
      const PolarMap polar(a);
      dJ.row(0).noalias() =
          polar.PhiRate(a_dot).transpose() * Y + polar.grad_phi().transpose() * Y_dot;
      dJ.row(1).noalias() =
          polar.ThetaRate(a_dot).transpose() * Y + polar.grad_theta().transpose() * Y_dot;
      break;
    }
    case TaskType::kOrientation: {
      const int E = e.effector;
      AddAngularColumns(state, *ws, E, 1.0, &Z, &Z_dot);
      AddAngularColumns(state, *ws, e.reference, -1.0, &Z, &Z_dot);
      const RpyMap rpy(R_RW * state.X_WB(E).linear());
      Y.noalias() = R_RW * Z;  // relative angular velocity Jacobian, reference frame
      Z_dot.noalias() -= Skew(w_R) * Z;
      Y_dot.noalias() = R_RW * Z_dot;
      const Vector3d x_dot = rpy.B * (R_RW * (ws->w_W[E] - w_R));
      const Matrix3d B_dot = x_dot[1] * rpy.dB_dpitch + x_dot[2] * rpy.dB_dyaw;
      dJ.noalias() = B_dot * Y;
      dJ.noalias() += rpy.B * Y_dot;
      break;
    }
    case TaskType::kJoints:
      break;  // J is constant
  }
}

// ---------------------------------------------------------------------------------------------
// Reverse: wrenches whose Jacobian-transpose image is ∇_q ⟨G, J⟩.

class WrenchSink {
 public:
  WrenchSink(const KinematicState& state, TaskDerivativeWorkspace* ws) : state_(state), ws_(ws) {}

  // A force f at the point p held fixed on body b (b = kCom: f applied through J_cᵀ).
  void Force(int b, const Vector3d& p, const Vector3d& f) {
    if (b == kCom) {
      const double total = ws_->subtree_mass[0];
      if (total > 0.0) ws_->com_force_W[0] += f / total;
    } else if (b > 0) {
      ws_->f_W[b] += f;
      ws_->n_W[b] += p.cross(f);
    }
  }
  // A moment m on body b (enters through Jω_bᵀ).
  void Moment(int b, const Vector3d& m) {
    if (b > 0) ws_->n_W[b] += m;
  }
  const KinematicState& state() const { return state_; }
  TaskDerivativeWorkspace& ws() { return *ws_; }

 private:
  const KinematicState& state_;
  TaskDerivativeWorkspace* ws_;
};

// The weights G(row .. row + dim − 1, col), zero-padded to three.
Vector3d Weights(const Eigen::Ref<const Eigen::MatrixXd>& G, int row, int dim, int col) {
  Vector3d w = Vector3d::Zero();
  for (int i = 0; i < dim; ++i) w[i] = G(row + i, col);
  return w;
}

// What a chain of Jacobian columns Z = Σ_s σ μ_s col_s contributes, with the element's world
// weights h_s = Q · G_e(:, dof_s):
//  - wrenches for ∇_q Σ_s ⟨h_s, σ μ_s col_s⟩ (Q held fixed),
//  - *frame += Σ_s σ μ_s col_s × h_s  (for the rotation of the element's frame),
//  - *moments += Σ_s σ μ_s col_s G_e(:, dof_s)ᵀ = Z G_eᵀ (for the curvature of f).
struct ChainSums {
  Vector3d frame = Vector3d::Zero();
  Matrix3d moments = Matrix3d::Zero();
};

// Point columns of body b at p; p is carried by body `owner` (or the COM, kCom).
void ReversePointColumns(int b, const Vector3d& p, int owner, double sign, const Matrix3d& Q,
                         const Eigen::Ref<const Eigen::MatrixXd>& G, int row, int dim,
                         WrenchSink* sink, ChainSums* sums) {
  const KinematicState& state = sink->state();
  const KinematicModel& model = state.model();
  Vector3d owner_force = Vector3d::Zero();
  for (const int s : model.body(b).support) {
    const Body& body = model.body(s);
    const double mu = sign * body.multiplier;
    const Vector3d& a = state.axis_W(s);
    const Vector3d gs = Weights(G, row, dim, body.dof);
    const Vector3d h = Q * gs;
    Vector3d col;
    if (IsPrismatic(body)) {
      col = a;
      sink->Moment(s, mu * a.cross(h));  // h · (ω_s × a) = ω_s · (a × h)
    } else {
      const Vector3d& o = state.X_WB(s).translation();
      const Vector3d r = p - o;
      col = a.cross(r);
      sink->Moment(s, mu * a.cross(r.cross(h)));  // h · ((ω_s × a) × r)
      const Vector3d f = mu * h.cross(a);  // h · (a × (ṗ − ȯ)) = (ṗ − ȯ) · (h × a)
      owner_force += f;
      sink->Force(s, o, -f);
    }
    sums->frame += mu * col.cross(h);
    sums->moments.noalias() += (mu * col) * gs.transpose();
  }
  sink->Force(owner, p, owner_force);
}

// Centre-of-mass columns (see AddComColumns); needs MassProperties.
void ReverseComColumns(const Matrix3d& Q, const Eigen::Ref<const Eigen::MatrixXd>& G, int row,
                       int dim, WrenchSink* sink, ChainSums* sums) {
  const KinematicState& state = sink->state();
  const KinematicModel& model = state.model();
  TaskDerivativeWorkspace& ws = sink->ws();
  const double total = ws.subtree_mass[0];
  if (total <= 0.0) return;
  for (int s = 1; s < model.num_bodies(); ++s) {
    const Body& body = model.body(s);
    const double m = ws.subtree_mass[s];
    if (body.dof < 0 || m == 0.0) continue;
    const double mu = body.multiplier / total;
    const Vector3d& a = state.axis_W(s);
    const Vector3d gs = Weights(G, row, dim, body.dof);
    const Vector3d h = Q * gs;
    Vector3d col;
    if (IsPrismatic(body)) {
      col = m * a;
      sink->Moment(s, (mu * m) * a.cross(h));
    } else {
      const Vector3d& o = state.X_WB(s).translation();
      const Vector3d w = ws.subtree_moment_W[s] - m * o;
      col = a.cross(w);
      sink->Moment(s, mu * a.cross(w.cross(h)));
      // ḣ_s = Σ_{b in subtree} m_b v_b(c_b): a force m_b f at every body's COM of the subtree.
      const Vector3d f = mu * h.cross(a);
      ws.com_force_W[s] += f;
      sink->Force(s, o, -m * f);
    }
    sums->frame += mu * col.cross(h);
    sums->moments.noalias() += (mu * col) * gs.transpose();
  }
}

// Angular columns Ω = σ Jω_b, seen through col_s = a_s (kOrientation) or through
// col_s = a_s × a_W (kAxisPolar, U = Ω × a_W), with h_s = Q · G_e(:, dof_s):
//  - a moment for ∇_q Σ_s ⟨h_s, σ μ_s col_s⟩ through ȧ_s = ω_s × a_s (a_W held fixed),
//  - frame += Σ σ μ col_s × h_s, axis_cross_h += Σ σ μ a_s × h_s,
//  - moments += Σ σ μ col_s G_e(:, dof_s)ᵀ.
struct AngularSums {
  Vector3d frame = Vector3d::Zero();
  Vector3d axis_cross_h = Vector3d::Zero();
  Matrix3d moments = Matrix3d::Zero();
};

void ReverseAngularColumns(int b, double sign, const Matrix3d& Q, const Vector3d* a_W,
                           const Eigen::Ref<const Eigen::MatrixXd>& G, int row, int dim,
                           WrenchSink* sink, AngularSums* sums) {
  const KinematicState& state = sink->state();
  const KinematicModel& model = state.model();
  for (const int s : model.body(b).support) {
    const Body& body = model.body(s);
    if (IsPrismatic(body)) continue;
    const double mu = sign * body.multiplier;
    const Vector3d& a = state.axis_W(s);
    const Vector3d gs = Weights(G, row, dim, body.dof);
    const Vector3d h = Q * gs;
    if (a_W != nullptr) {
      // h · ((ω_s × a) × a_W) = ω_s · (a × (a_W × h))
      const Vector3d col = a.cross(*a_W);
      sink->Moment(s, mu * a.cross(a_W->cross(h)));
      sums->frame += mu * col.cross(h);
      sums->moments.noalias() += (mu * col) * gs.transpose();
    } else {
      // h · (ω_s × a) = ω_s · (a × h)
      sink->Moment(s, mu * a.cross(h));
      sums->frame += mu * a.cross(h);
      sums->moments.noalias() += (mu * a) * gs.transpose();
    }
    sums->axis_cross_h += mu * a.cross(h);
  }
}

void ElementGradient(const TaskElement& e, int row, const Eigen::Ref<const Eigen::MatrixXd>& G,
                     WrenchSink* sink) {
  const KinematicState& state = sink->state();
  const int dim = e.dim();
  const Eigen::Isometry3d& X_WR = state.X_WB(e.reference);
  const Matrix3d& R_WR = X_WR.linear();
  const Matrix3d R_RW = R_WR.transpose();
  switch (e.type) {
    case TaskType::kPosition:
    case TaskType::kCenterOfMass: {
      // f is linear (a component mask): J_e = P R_RW Z, Q = R_WR Pᵀ.
      Matrix3d Q = Matrix3d::Zero();
      int k = 0;
      for (int c = 0; c < 3; ++c) {
        if (e.mask[c]) Q.col(k++) = R_WR.col(c);
      }
      ChainSums sums;
      Vector3d p;
      int owner;
      if (e.type == TaskType::kPosition) {
        p = state.X_WB(e.effector) * e.point_E;
        owner = e.effector;
        ReversePointColumns(e.effector, p, owner, 1.0, Q, G, row, dim, sink, &sums);
      } else {
        p = state.com_W();
        owner = kCom;
        ReverseComColumns(Q, G, row, dim, sink, &sums);
      }
      ReversePointColumns(e.reference, p, owner, -1.0, Q, G, row, dim, sink, &sums);
      // ⟨H', −ω_R × Z⟩ = −ω_R · Σ_l Z_l × H'_l
      sink->Moment(e.reference, -sums.frame);
      break;
    }
    case TaskType::kGaze: {
      const int C = e.effector;
      const Eigen::Isometry3d& X_WC = state.X_WB(C);
      const Matrix3d R_CW = X_WC.linear().transpose();
      const Vector3d p_T = X_WR * e.target_R;
      const Vector3d d = R_CW * (p_T - X_WC.translation());
      Vector3d u, v;
      ImageAxes(e.axis_E, &u, &v);
      const RatioAngle x_u(u, e.axis_E, d), x_v(v, e.axis_E, d);
      Matrix3d Q = Matrix3d::Zero();
      Q.col(0) = X_WC.linear() * x_u.grad();
      Q.col(1) = X_WC.linear() * x_v.grad();
      ChainSums sums;
      ReversePointColumns(e.reference, p_T, e.reference, 1.0, Q, G, row, dim, sink, &sums);
      ReversePointColumns(C, p_T, e.reference, -1.0, Q, G, row, dim, sink, &sums);
      sink->Moment(C, -sums.frame);
      // Curvature of f: Yᵀ Σ_i Hess_i (Y G_iᵀ), Y G_eᵀ = R_CW Z G_eᵀ.
      const Matrix3d YG = R_CW * sums.moments;
      const Vector3d h_W = X_WC.linear() * (x_u.Rate(YG.col(0)) + x_v.Rate(YG.col(1)));
      sink->Force(e.reference, p_T, h_W);
      sink->Force(C, p_T, -h_W);
      break;
    }
    case TaskType::kAxisPolar: {
      const int E = e.effector;
      const Vector3d a_W = state.X_WB(E).linear() * e.axis_E;
      const PolarMap polar(R_RW * a_W);
      Matrix3d Q = Matrix3d::Zero();
      Q.col(0) = R_WR * polar.grad_phi();
      Q.col(1) = R_WR * polar.grad_theta();
      // Y = R_RW U, U_l = Ω_l × a_W, H'_l = Q G_e(:, l).
      AngularSums sums;
      ReverseAngularColumns(E, 1.0, Q, &a_W, G, row, dim, sink, &sums);
      ReverseAngularColumns(e.reference, -1.0, Q, &a_W, G, row, dim, sink, &sums);
      // Rotation of a_W, ȧ_W = ω_E × a_W: Σ_l H'_l · (Ω_l × ȧ_W) = ω_E · (a_W × Σ_l H'_l × Ω_l).
      sink->Moment(E, -a_W.cross(sums.axis_cross_h));
      // Rotation of the reference frame: −ω_R · Σ_l U_l × H'_l.
      sink->Moment(e.reference, -sums.frame);
      // Curvature of f: Yᵀ Σ_i Hess_i (Y G_iᵀ), Y G_eᵀ = R_RW U G_eᵀ; Yᵀ h = Ωᵀ (a_W × R_WR h).
      const Matrix3d YG = R_RW * sums.moments;
      const Vector3d h = polar.PhiRate(YG.col(0)) + polar.ThetaRate(YG.col(1));
      const Vector3d n = a_W.cross(R_WR * h);
      sink->Moment(E, n);
      sink->Moment(e.reference, -n);
      break;
    }
    case TaskType::kOrientation: {
      const int E = e.effector;
      const RpyMap rpy(R_RW * state.X_WB(E).linear());
      const Matrix3d Q = R_WR * rpy.B.transpose();
      AngularSums sums;
      ReverseAngularColumns(E, 1.0, Q, nullptr, G, row, dim, sink, &sums);
      ReverseAngularColumns(e.reference, -1.0, Q, nullptr, G, row, dim, sink, &sums);
      sink->Moment(e.reference, -sums.frame);
      // B(pitch, yaw): ⟨G_e, ∂B/∂x_j · Ω_R⟩ = tr(∂B/∂x_j · Ω_R G_eᵀ), times ∂x_j/∂q = B_j Ω_R.
      const Matrix3d OG = R_RW * sums.moments;
      const double s_pitch = (rpy.dB_dpitch * OG).trace();
      const double s_yaw = (rpy.dB_dyaw * OG).trace();
      const Vector3d u =
          R_WR * (rpy.B.row(1).transpose() * s_pitch + rpy.B.row(2).transpose() * s_yaw);
      sink->Moment(E, u);
      sink->Moment(e.reference, -u);
      break;
    }
    case TaskType::kJoints:
      break;
  }
}

}  // namespace

TaskDerivativeWorkspace::TaskDerivativeWorkspace(const KinematicModel& model)
    : num_bodies(model.num_bodies()),
      num_dofs(model.num_dofs()),
      w_W(num_bodies, Vector3d::Zero()),
      v_W(num_bodies, Vector3d::Zero()),
      f_W(num_bodies, Vector3d::Zero()),
      n_W(num_bodies, Vector3d::Zero()),
      com_W(num_bodies, Vector3d::Zero()),
      subtree_mass(num_bodies, 0.0),
      subtree_moment_W(num_bodies, Vector3d::Zero()),
      subtree_rate_W(num_bodies, Vector3d::Zero()),
      com_force_W(num_bodies, Vector3d::Zero()),
      Z(3, num_dofs),
      Z_dot(3, num_dofs),
      Y(3, num_dofs),
      Y_dot(3, num_dofs) {}

void TaskJacobianDerivative(const TaskVector& task, const KinematicState& state,
                            const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::MatrixXd* dJ,
                            TaskDerivativeWorkspace* workspace) {
  FG_DEMAND(dJ != nullptr && workspace != nullptr);
  CheckSizes(task, state, *workspace);
  const int n = task.num_dofs();
  FG_THROW_UNLESS(v.size() == n, "direction has ", v.size(), " entries, the model has ", n,
                  " degrees of freedom");
  if (dJ->rows() != task.dim() || dJ->cols() != n) dJ->resize(task.dim(), n);
  dJ->setZero();
  VelocitySweep(state, v, workspace);
  if (HasCenterOfMass(task)) MassProperties(state, /*rates=*/true, workspace);
  const std::vector<TaskElement>& elements = task.elements();
  for (size_t i = 0; i < elements.size(); ++i) {
    const TaskElement& e = elements[i];
    ElementRate(e, state, workspace, dJ->middleRows(task.offset(i), e.dim()));
  }
}

void TaskJacobianDerivative(const TaskVector& task, const KinematicState& state,
                            const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::MatrixXd* dJ) {
  TaskDerivativeWorkspace workspace(state.model());
  TaskJacobianDerivative(task, state, v, dJ, &workspace);
}

void ContractedJacobianGradient(const TaskVector& task, const KinematicState& state,
                                const Eigen::Ref<const Eigen::MatrixXd>& G,
                                Eigen::Ref<Eigen::VectorXd> g, TaskDerivativeWorkspace* workspace) {
  FG_DEMAND(workspace != nullptr);
  CheckSizes(task, state, *workspace);
  const int n = task.num_dofs();
  FG_THROW_UNLESS(G.rows() == task.dim() && G.cols() == n, "weights are ", G.rows(), " × ",
                  G.cols(), ", the task Jacobian is ", task.dim(), " × ", n);
  FG_THROW_UNLESS(g.size() == n, "gradient has ", g.size(), " entries, the model has ", n,
                  " degrees of freedom");
  TaskDerivativeWorkspace& ws = *workspace;
  const KinematicModel& model = state.model();
  const int num_bodies = model.num_bodies();
  for (int b = 0; b < num_bodies; ++b) {
    ws.f_W[b].setZero();
    ws.n_W[b].setZero();
  }
  const bool com = HasCenterOfMass(task);
  if (com) {
    MassProperties(state, /*rates=*/false, workspace);
    for (int b = 0; b < num_bodies; ++b) ws.com_force_W[b].setZero();
  }
  WrenchSink sink(state, workspace);
  const std::vector<TaskElement>& elements = task.elements();
  for (size_t i = 0; i < elements.size(); ++i) {
    ElementGradient(elements[i], task.offset(i), G, &sink);
  }
  if (com) {
    // Forces per kg on subtrees, root first, become forces m_b f at each body's COM.
    for (int b = 1; b < num_bodies; ++b) {
      const Body& body = model.body(b);
      ws.com_force_W[b] += ws.com_force_W[body.parent];
      if (model.com_mass(b) > 0.0) {
        const Vector3d f = model.com_mass(b) * ws.com_force_W[b];
        ws.f_W[b] += f;
        ws.n_W[b] += ws.com_W[b].cross(f);
      }
    }
  }
  // Jacobian transpose of all applied wrenches, leaves first.
  g.setZero();
  for (int b = num_bodies - 1; b >= 1; --b) {
    const Body& body = model.body(b);
    if (body.dof >= 0) {
      const Vector3d& a = state.axis_W(b);
      const Vector3d& o = state.X_WB(b).translation();
      g[body.dof] += body.multiplier *
                     (IsPrismatic(body) ? a.dot(ws.f_W[b]) : a.dot(ws.n_W[b] - o.cross(ws.f_W[b])));
    }
    ws.f_W[body.parent] += ws.f_W[b];
    ws.n_W[body.parent] += ws.n_W[b];
  }
}

void ContractedJacobianGradient(const TaskVector& task, const KinematicState& state,
                                const Eigen::Ref<const Eigen::MatrixXd>& G,
                                Eigen::Ref<Eigen::VectorXd> g) {
  TaskDerivativeWorkspace workspace(state.model());
  ContractedJacobianGradient(task, state, G, g, &workspace);
}

}  // namespace fg::models
