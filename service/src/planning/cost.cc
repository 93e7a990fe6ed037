#include "fg/planning/cost.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fg/models/error.h"

namespace fg::planning {
TargetCost::TargetCost(const models::TaskVector& task, std::vector<int> rows,
                       Eigen::VectorXd target, Eigen::VectorXd row_weights, double weight)
    : rows_(std::move(rows)), target_(std::move(target)), row_weights_(std::move(row_weights)),
      weight_(weight) {
  FG_THROW_UNLESS(static_cast<int>(rows_.size()) == target_.size(), "target has ",
                  target_.size(), " values for ", rows_.size(), " task rows");
  if (row_weights_.size() == 0) row_weights_ = Eigen::VectorXd::Ones(target_.size());
  FG_THROW_UNLESS(row_weights_.size() == target_.size(), "target row weights have ",
                  row_weights_.size(), " values for ", rows_.size(), " rows");
  FG_THROW_UNLESS(target_.allFinite(), "the target has a non-finite value");
  std::vector<bool> angular;
  for (const auto& e : task.elements()) {
    for (const bool a : e.AngularComponents()) angular.push_back(a);
  }
  for (const int r : rows_) {
    FG_THROW_UNLESS(r >= 0 && r < task.dim(), "target row ", r, " is outside the ", task.dim(),
                    "-D task vector");
    angular_.push_back(angular[r]);
  }
  residual_ = Eigen::VectorXd::Zero(target_.size());
}

double TargetCost::StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) {
  if (ctx.t != ctx.num_steps) return 0.0;
  double value = 0.0;
  for (size_t i = 0; i < rows_.size(); ++i) {
    double r = (*ctx.x)[rows_[i]] - target_[i];
    if (angular_[i]) r = models::WrapAngle(r);
    residual_[i] = r;
    value += row_weights_[i] * r * r;
    if (ctx.need_gradient) grad += (2.0 * weight_ * row_weights_[i] * r) * ctx.J->row(rows_[i]).transpose();
  }
  return weight_ * value;
}

std::unique_ptr<CostTerm> TargetCost::Clone() const { return std::make_unique<TargetCost>(*this); }

namespace {

// A sphere in the body frame around every point of a shape (not tight, but cheap and safe).
void ShapeBound(const models::Shape& shape, Eigen::Vector3d* center, double* radius) {
  *center = shape.X_BS.translation();
  *radius = std::numeric_limits<double>::infinity();  // a shape not listed is never skipped
  switch (shape.type) {
    case models::ShapeType::kSphere: *radius = shape.radius; break;
    case models::ShapeType::kBox: *radius = 0.5 * shape.box_size.norm(); break;
    case models::ShapeType::kCapsule: *radius = 0.5 * shape.length + shape.radius; break;
    case models::ShapeType::kCylinder: *radius = std::hypot(0.5 * shape.length, shape.radius); break;
    case models::ShapeType::kMesh: {
      *radius = 0.0;
      if (shape.mesh == nullptr) {
        *radius = std::numeric_limits<double>::infinity();
        break;
      }
      for (const Eigen::Vector3d& v : shape.mesh->vertices) {
        *radius = std::max(*radius, (shape.X_BS * v - *center).norm());
      }
      break;
    }
  }
}

}  // namespace

CollisionCost::CollisionCost(const models::KinematicModel& model,
                             std::shared_ptr<const models::CollisionModel> collision,
                             double weight)
    : collision_(std::move(collision)), state_(*collision_), weight_(weight) {
  bounds_.resize(model.num_bodies());
  for (int b = 0; b < model.num_bodies(); ++b) {
    const auto& shapes = model.body(b).collision;
    // Bodies with an octree have more geometries than shapes: never skip them.
    if (shapes.empty() || collision_->num_geometries(b) != static_cast<int>(shapes.size())) continue;
    // Centre: mean of the shape centres; radius: enclosing all shape spheres.
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& shape : shapes) c += shape.X_BS.translation();
    c /= static_cast<double>(shapes.size());
    double r = 0.0;
    for (const auto& shape : shapes) {
      Eigen::Vector3d sc;
      double sr;
      ShapeBound(shape, &sc, &sr);
      r = std::max(r, (sc - c).norm() + sr);
    }
    bounds_[b] = {c, r};
  }
}

void CollisionCost::BeginRollout() {
  min_distance_ = std::numeric_limits<double>::infinity();
  min_pair_.clear();
  queries_ = skipped_ = 0;
}

double CollisionCost::StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) {
  const auto& pairs = collision_->pairs();
  double value = 0.0;
  for (int p = 0; p < static_cast<int>(pairs.size()); ++p) {
    const models::CollisionPair& pair = pairs[p];
    const double theta = pair.threshold_m;
    // What the pair's distance matters below: its threshold (the cost), and with the exact
    // clearance also the smallest distance so far (the minimum); a pair not closer than that
    // is skipped, without changing the exact minimum.
    const double cutoff = exact_clearance_ ? std::max(theta, min_distance_) : theta;
    const Bound& ba = bounds_[pair.body_a];
    const Bound& bb = bounds_[pair.body_b];
    if (std::isfinite(ba.radius) && std::isfinite(bb.radius)) {
      const double lower = (ctx.state->X_WB(pair.body_a) * ba.center_B -
                            ctx.state->X_WB(pair.body_b) * bb.center_B)
                               .norm() -
                           ba.radius - bb.radius;
      if (lower >= cutoff) {  // no cost, no gradient
        ++skipped_;
        if (!exact_clearance_ && lower < min_distance_) {
          min_distance_ = lower;
          min_pair_ = pair.name;
        }
        continue;
      }
    }
    ++queries_;
    // An infinite cutoff (the first pair of an exact rollout) is the full query.
    const models::PairDistance pd = collision_->ComputeDistance(*ctx.state, p, cutoff);
    if (!std::isfinite(pd.distance_m)) {  // not closer than the cutoff
      ++skipped_;
      if (!exact_clearance_ && theta < min_distance_) {
        min_distance_ = theta;
        min_pair_ = pair.name;
      }
      continue;
    }
    if (pd.distance_m < min_distance_) {
      min_distance_ = pd.distance_m;
      min_pair_ = pair.name;
    }
    if (pd.distance_m >= theta || theta <= 0.0) continue;
    // ((θ − d)/θ)² below the pair's threshold, integrated over time.
    const double s = (theta - pd.distance_m) / theta;
    value += s * s;
    if (ctx.need_gradient) {
      if (pair_grad_.size() != grad.size()) pair_grad_.resize(grad.size());
      state_.DistanceGradient(*ctx.state, pd, pair_grad_);
      grad -= (weight_ * ctx.dt_s * 2.0 * s / theta) * pair_grad_.transpose();
    }
  }
  return weight_ * ctx.dt_s * value;
}

std::unique_ptr<CostTerm> CollisionCost::Clone() const {
  auto copy = std::make_unique<CollisionCost>(*this);
  copy->state_ = models::CollisionState(*collision_);
  return copy;
}

JointLimitCost::JointLimitCost(const models::KinematicModel& model, double margin_fraction,
                               double weight, const Eigen::VectorXd& moved)
    : weight_(weight) {
  const int n = model.num_dofs();
  lower_ = Eigen::VectorXd::Zero(n);
  upper_ = Eigen::VectorXd::Zero(n);
  margin_ = Eigen::VectorXd::Zero(n);  // 0: not watched
  for (int i = 0; i < n; ++i) {
    const models::Dof& d = model.dof(i);
    if (!d.limited || d.upper <= d.lower) continue;
    if (moved.size() == n && moved[i] <= 0.0) continue;  // locked: nothing can change it
    margin_[i] = margin_fraction * (d.upper - d.lower);
    lower_[i] = d.lower + margin_[i];
    upper_[i] = d.upper - margin_[i];
  }
}

double JointLimitCost::StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) {
  const Eigen::VectorXd& q = ctx.state->q();
  double value = 0.0;
  const double w = weight_ * ctx.dt_s;
  for (int i = 0; i < q.size(); ++i) {
    if (margin_[i] <= 0.0) continue;
    double s = 0.0;
    if (q[i] > upper_[i]) s = (q[i] - upper_[i]) / margin_[i];
    if (q[i] < lower_[i]) s = (q[i] - lower_[i]) / margin_[i];
    if (s == 0.0) continue;
    value += s * s;
    if (ctx.need_gradient) grad[i] += w * 2.0 * s / margin_[i];
  }
  return w * value;
}

std::unique_ptr<CostTerm> JointLimitCost::Clone() const {
  return std::make_unique<JointLimitCost>(*this);
}

TrajectoryLengthCost::TrajectoryLengthCost(double weight, Eigen::VectorXd dof_weights)
    : weight_(weight), dof_weights_(std::move(dof_weights)) {}

double TrajectoryLengthCost::TransitionCost(int, int, double dt_s,
                                            const Eigen::Ref<const Eigen::VectorXd>& q,
                                            const Eigen::Ref<const Eigen::VectorXd>& q_next,
                                            bool need_gradient, Eigen::Ref<Eigen::VectorXd> grad,
                                            Eigen::Ref<Eigen::VectorXd> grad_next) {
  // ∫ q̇ᵀ M q̇ dt ≈ Σ (Δq)ᵀ M Δq / dt (in the term's buffers: no allocation per step)
  dq_ = q_next - q;
  if (dof_weights_.size() == dq_.size()) {
    Mdq_ = dof_weights_.cwiseProduct(dq_);
  } else {
    Mdq_ = dq_;
  }
  if (need_gradient) {
    const double c = 2.0 * weight_ / dt_s;
    grad -= c * Mdq_;
    grad_next += c * Mdq_;
  }
  return weight_ * dq_.dot(Mdq_) / dt_s;
}

std::unique_ptr<CostTerm> TrajectoryLengthCost::Clone() const {
  return std::make_unique<TrajectoryLengthCost>(*this);
}

DetourCost::DetourCost(double weight, const Eigen::VectorXd& dof_weights, double epsilon)
    : weight_(weight), epsilon_(epsilon) {
  if (dof_weights.size() > 0) mask_ = (dof_weights.array() > 0.0).cast<double>().matrix();
}

double DetourCost::TransitionCost(int t, int, double, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& q_next, bool need_gradient,
                                  Eigen::Ref<Eigen::VectorXd> grad, Eigen::Ref<Eigen::VectorXd> grad_next) {
  const bool masked = mask_.size() == q.size();
  if (t == 0) q0_ = q;  // the rollouts' transitions come in order, from q_0
  const double eps2 = epsilon_ * epsilon_;
  // The step's length, and the straight distances from q_0 before and after it.
  dq_ = q_next - q;
  if (masked) dq_.array() *= mask_.array();
  const double step = std::sqrt(dq_.squaredNorm() + eps2);
  from_start_ = q - q0_;
  if (masked) from_start_.array() *= mask_.array();
  const double s_before = std::sqrt(from_start_.squaredNorm() + eps2);
  if (need_gradient) {
    // ∂/∂q_t: −Δq/step + (q_t − q_0)/s_t (q_0 is the fixed start: its own partial is not used)
    grad.noalias() += (weight_ / s_before) * from_start_ - (weight_ / step) * dq_;
    grad_next.noalias() += (weight_ / step) * dq_;
  }
  from_start_ += dq_;  // q_{t+1} − q_0 over the counted DoF
  const double s_after = std::sqrt(from_start_.squaredNorm() + eps2);
  if (need_gradient) grad_next.noalias() -= (weight_ / s_after) * from_start_;
  // (≥ 0 by the triangle inequality; the clamp keeps rounding from making it −1e-17)
  return weight_ * std::max(0.0, step - (s_after - s_before));
}

std::unique_ptr<CostTerm> DetourCost::Clone() const { return std::make_unique<DetourCost>(*this); }

FinalVelocityCost::FinalVelocityCost(double weight) : weight_(weight) {}

double FinalVelocityCost::TransitionCost(int t, int num_steps, double dt_s,
                                         const Eigen::Ref<const Eigen::VectorXd>& q,
                                         const Eigen::Ref<const Eigen::VectorXd>& q_next,
                                         bool need_gradient, Eigen::Ref<Eigen::VectorXd> grad,
                                         Eigen::Ref<Eigen::VectorXd> grad_next) {
  if (t != num_steps - 1) return 0.0;
  v_ = (q_next - q) / dt_s;
  if (need_gradient) {
    const double c = 2.0 * weight_ / dt_s;
    grad -= c * v_;
    grad_next += c * v_;
  }
  return weight_ * v_.squaredNorm();
}

std::unique_ptr<CostTerm> FinalVelocityCost::Clone() const {
  return std::make_unique<FinalVelocityCost>(*this);
}

}  // namespace fg::planning
