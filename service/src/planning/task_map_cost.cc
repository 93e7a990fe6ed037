#include "fg/planning/task_map_cost.h"

#include <algorithm>

#include <nanoflann.hpp>

#include <cmath>

#include "fg/models/error.h"

namespace fg::planning {

// nanoflann dataset adaptor over the scaled samples (k × N, column-major).
struct TaskMapIndex::Tree {
  struct Dataset {
    const Eigen::MatrixXd* points;
    size_t kdtree_get_point_count() const { return static_cast<size_t>(points->cols()); }
    double kdtree_get_pt(size_t i, size_t d) const { return (*points)(d, i); }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;
    }
  };
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Dataset>,
                                                    Dataset, -1, size_t>;
  Eigen::MatrixXd scaled;
  Dataset dataset;
  std::unique_ptr<Index> index;
};

TaskMapIndex::TaskMapIndex(TaskMapFeatures features) : features_(std::move(features)) {
  const auto& f = features_;
  const int k = static_cast<int>(f.rows.size());
  FG_THROW_UNLESS(k > 0, "the task map has no feature rows");
  FG_THROW_UNLESS(k <= kMaxDim, "the task map has ", k, " feature rows, at most ", kMaxDim, " are supported");
  FG_THROW_UNLESS(f.samples.rows() == k, "task map samples have ", f.samples.rows(),
                  " rows for ", k, " feature rows");
  FG_THROW_UNLESS(f.samples.cols() > 0, "the task map has no samples");
  FG_THROW_UNLESS(f.quality.size() == f.samples.cols(), "the task map has ", f.quality.size(),
                  " qualities for ", f.samples.cols(), " samples");
  FG_THROW_UNLESS(f.metric.size() == k, "the task map metric has ", f.metric.size(),
                  " entries for ", k, " feature rows");
  FG_THROW_UNLESS(f.samples.allFinite() && f.quality.allFinite(), "the task map has a non-finite value");
  FG_THROW_UNLESS(f.metric.allFinite() && f.metric.minCoeff() > 0.0, "the task map metric must be > 0");
  sqrt_metric_ = f.metric.cwiseSqrt();
  tree_ = std::make_unique<Tree>();
  tree_->scaled = sqrt_metric_.asDiagonal() * f.samples;
  tree_->dataset.points = &tree_->scaled;
  tree_->index = std::make_unique<Tree::Index>(k, tree_->dataset,
                                               nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree_->index->buildIndex();
}

TaskMapIndex::~TaskMapIndex() = default;

namespace {

// A feature scaled by √W_map, on the stack (the features are the hand task's few rows).
using Scaled = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, TaskMapIndex::kMaxDim, 1>;

}  // namespace

int TaskMapIndex::Nearest(const Eigen::Ref<const Eigen::VectorXd>& x, double* distance2) const {
  FG_DEMAND(x.size() == dim());
  const Scaled q = sqrt_metric_.cwiseProduct(x);
  size_t index = 0;
  double d2 = 0.0;
  tree_->index->knnSearch(q.data(), 1, &index, &d2);
  if (distance2) *distance2 = d2;
  return static_cast<int>(index);
}

void TaskMapIndex::Within(const Eigen::Ref<const Eigen::VectorXd>& x, double radius,
                          std::vector<int>* out) const {
  FG_DEMAND(x.size() == dim());
  const Scaled q = sqrt_metric_.cwiseProduct(x);
  thread_local std::vector<std::pair<size_t, double>> hits;  // its capacity kept between calls
  tree_->index->radiusSearch(q.data(), radius * radius, hits, nanoflann::SearchParams(32, 0, false));
  out->clear();
  for (const auto& h : hits) out->push_back(static_cast<int>(h.first));
}

namespace {

// The feature rows of the task state φ(q_T).
void Feature(const TaskMapIndex& index, const StepContext& ctx, Eigen::VectorXd* x) {
  const auto& rows = index.features().rows;
  x->resize(static_cast<int>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) (*x)[i] = (*ctx.x)[rows[i]];
}

}  // namespace

TaskMapProximityCost::TaskMapProximityCost(std::shared_ptr<const TaskMapIndex> index, double weight)
    : index_(std::move(index)), weight_(weight) {
  FG_DEMAND(index_ != nullptr);
}

double TaskMapProximityCost::StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) {
  if (ctx.t != ctx.num_steps) return 0.0;
  Feature(*index_, ctx, &x_);
  double d2 = 0.0;
  nearest_ = index_->Nearest(x_, &d2);  // once per rollout
  const auto& f = index_->features();
  e_ = x_ - f.samples.col(nearest_);
  if (ctx.need_gradient) {
    // (19) ∂g_p/∂x = 2 (x − x_map)ᵀ W_map;  (21) through the rows of J
    for (size_t i = 0; i < f.rows.size(); ++i) {
      grad += (2.0 * weight_ * f.metric[i] * e_[i]) * ctx.J->row(f.rows[i]).transpose();
    }
  }
  return weight_ * e_.dot(f.metric.cwiseProduct(e_));  // (18)
}

std::unique_ptr<CostTerm> TaskMapProximityCost::Clone() const {
  return std::make_unique<TaskMapProximityCost>(index_, weight_);
}

TaskMapQualityCost::TaskMapQualityCost(std::shared_ptr<const TaskMapIndex> index, double kernel_width,
                                       double weight)
    : index_(std::move(index)), sigma_(kernel_width), weight_(weight) {
  FG_DEMAND(index_ != nullptr);
  FG_THROW_UNLESS(kernel_width > 0.0 && std::isfinite(kernel_width), "quality kernel width ",
                  kernel_width, " must be > 0");
}

double TaskMapQualityCost::MinimumRemaining() const {
  const Eigen::VectorXd& q = index_->features().quality;
  if (q.size() == 0) return 0.0;
  return std::min({0.0, weight_ * q.minCoeff(), weight_ * q.maxCoeff()});
}

double TaskMapQualityCost::StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) {
  if (ctx.t != ctx.num_steps) return 0.0;
  Feature(*index_, ctx, &x_);
  index_->Within(x_, 4.0 * sigma_, &near_);
  value_ = 0.0;
  if (near_.empty()) return 0.0;
  const auto& f = index_->features();
  const int k = static_cast<int>(x_.size());
  // (20) g_q = Σ w_i f_i / Σ f_i;  ∇f_i = −f_i W (x − μ_i) / σ²
  double sum_f = 0.0, sum_wf = 0.0;
  Eigen::VectorXd &sum_df = sum_df_, &sum_wdf = sum_wdf_, &e = e_, &dfi = dfi_;
  sum_df.setZero(k);
  sum_wdf.setZero(k);
  const double inv_s2 = 1.0 / (sigma_ * sigma_);
  for (const int i : near_) {
    e = x_ - f.samples.col(i);
    const double fi = std::exp(-0.5 * e.dot(f.metric.cwiseProduct(e)) * inv_s2);
    sum_f += fi;
    sum_wf += f.quality[i] * fi;
    if (ctx.need_gradient) {
      dfi = -fi * inv_s2 * f.metric.cwiseProduct(e);
      sum_df += dfi;
      sum_wdf += f.quality[i] * dfi;
    }
  }
  if (sum_f <= 0.0) return 0.0;
  value_ = sum_wf / sum_f;
  if (ctx.need_gradient) {
    dfi = (sum_wdf * sum_f - sum_wf * sum_df) / (sum_f * sum_f);  // dg
    for (int i = 0; i < k; ++i) grad += (weight_ * dfi[i]) * ctx.J->row(f.rows[i]).transpose();
  }
  return weight_ * value_;
}

std::unique_ptr<CostTerm> TaskMapQualityCost::Clone() const {
  return std::make_unique<TaskMapQualityCost>(index_, sigma_, weight_);
}

TaskMapOrientationCost::TaskMapOrientationCost(std::shared_ptr<const TaskMapIndex> index,
                                               std::shared_ptr<const std::vector<Eigen::Matrix3d>> R_WS,
                                               int hand, double weight)
    : index_(std::move(index)), R_WS_(std::move(R_WS)), hand_(hand), weight_(weight) {
  FG_DEMAND(index_ != nullptr && R_WS_ != nullptr);
  FG_THROW_UNLESS(static_cast<int>(R_WS_->size()) == index_->size(), "orientation cost: ", R_WS_->size(),
                  " orientations for ", index_->size(), " map columns");
  FG_THROW_UNLESS(weight >= 0.0 && std::isfinite(weight), "orientation weight ", weight, " must be ≥ 0");
}

double TaskMapOrientationCost::StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) {
  if (ctx.t != ctx.num_steps) return 0.0;
  Feature(*index_, ctx, &x_);
  double d2 = 0.0;
  const int nearest = index_->Nearest(x_, &d2);
  const Eigen::Matrix3d& R_s = (*R_WS_)[static_cast<size_t>(nearest)];
  const Eigen::Matrix3d R = ctx.state->X_WB(hand_).linear();
  const Eigen::Matrix3d M = R * R_s.transpose();
  const double trace = M.trace();
  angle_ = std::acos(std::clamp(0.5 * (trace - 1.0), -1.0, 1.0));
  if (ctx.need_gradient) {
    const Eigen::Vector3d v(M(1, 2) - M(2, 1), M(2, 0) - M(0, 2), M(0, 1) - M(1, 0));
    Jw_.resize(3, grad.size());
    ctx.state->AngularJacobian(hand_, Jw_);
    grad.noalias() -= weight_ * (Jw_.transpose() * v);
  }
  return weight_ * (3.0 - trace);
}

std::unique_ptr<CostTerm> TaskMapOrientationCost::Clone() const {
  return std::make_unique<TaskMapOrientationCost>(index_, R_WS_, hand_, weight_);
}

}  // namespace fg::planning
