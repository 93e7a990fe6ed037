#pragma once
/// @file
/// The task map in the optimizer (paper §III-C): a proximity cost that pulls the final hand
/// pose onto the map's manifold (18, 19), through the nearest sample of a k-d tree under the
/// metric W_map, and a quality cost (20), a Gaussian mixture over the samples' force-closure
/// values. Both are evaluated at the last step and pulled back through the task rows'
/// Jacobian J_rel (21).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "fg/planning/cost.h"

namespace fg::planning {

/// The map as the optimizer sees it: N samples of a k-D feature — the values the task rows
/// `rows` take at each sampled grasp (e.g. hand position and grasp axis in the object frame) —
/// with their force-closure quality (negative for stable grasps, as in the paper).
struct TaskMapFeatures {
  std::vector<int> rows;    ///< rows of the controlled task vector, k of them
  Eigen::MatrixXd samples;  ///< k × N
  Eigen::VectorXd quality;  ///< N
  Eigen::VectorXd metric;   ///< W_map diagonal (k), > 0: e.g. 1 per m², 0.01 per rad²
};

/// A k-d tree (nanoflann) over the samples scaled by √W_map, so Euclidean distance in the
/// tree is the W_map distance. Immutable, shareable across threads.
class TaskMapIndex {
 public:
  /// The most feature rows an index takes (a query is scaled on the stack).
  static constexpr int kMaxDim = 16;
  /// @throws InputError for no samples, mismatched sizes, more than kMaxDim rows, non-finite
  /// values, metric ≤ 0.
  explicit TaskMapIndex(TaskMapFeatures features);
  ~TaskMapIndex();
  const TaskMapFeatures& features() const { return features_; }
  int size() const { return static_cast<int>(features_.samples.cols()); }
  int dim() const { return static_cast<int>(features_.samples.rows()); }
  /// Nearest sample to x under W_map; its squared W_map distance in *distance2.
  int Nearest(const Eigen::Ref<const Eigen::VectorXd>& x, double* distance2) const;
  /// Samples within W_map distance `radius` of x (indices).
  void Within(const Eigen::Ref<const Eigen::VectorXd>& x, double radius, std::vector<int>* out) const;

 private:
  struct Tree;
  TaskMapFeatures features_;
  Eigen::VectorXd sqrt_metric_;
  std::unique_ptr<Tree> tree_;
};

/// (18) g_p = (x_rel − x_map)ᵀ W_map (x_rel − x_map) at t = T, x_map the nearest sample,
/// found once per rollout; (19) its gradient, held at that sample.
class TaskMapProximityCost : public CostTerm {
 public:
  TaskMapProximityCost(std::shared_ptr<const TaskMapIndex> index, double weight);
  std::string name() const override { return "proximity"; }
  double StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) override;
  std::unique_ptr<CostTerm> Clone() const override;
  double MinimumRemaining() const override { return weight_ >= 0.0 ? 0.0 : -std::numeric_limits<double>::infinity(); }
  /// The nearest sample of the last rollout's final state, -1 before any.
  int nearest() const { return nearest_; }

 private:
  std::shared_ptr<const TaskMapIndex> index_;
  double weight_;
  int nearest_ = -1;
  Eigen::VectorXd x_, e_;  // per rollout, sized once
};

/// (20) g_q = Σ w_i f_i / Σ f_i at t = T, f_i = exp(−½ d_i² / σ²) with d_i the W_map distance
/// to sample i and w_i its quality: a smoothed force-closure value near the manifold. Samples
/// farther than 4σ are left out (their weight is below e⁻⁸); with none near, g_q = 0.
class TaskMapQualityCost : public CostTerm {
 public:
  /// σ = kernel_width in W_map units (e.g. 0.01 ≙ 1 cm).
  TaskMapQualityCost(std::shared_ptr<const TaskMapIndex> index, double kernel_width, double weight);
  std::string name() const override { return "quality"; }
  double StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) override;
  std::unique_ptr<CostTerm> Clone() const override;
  /// The final step's weighted mean of sample qualities: no lower than the extreme sample's.
  double MinimumRemaining() const override;
  /// The smoothed quality at the last rollout's final state (unweighted).
  double value() const { return value_; }

 private:
  std::shared_ptr<const TaskMapIndex> index_;
  double sigma_, weight_;
  double value_ = 0.0;
  std::vector<int> near_;
  Eigen::VectorXd x_, sum_df_, sum_wdf_, e_, dfi_;  // per rollout, sized once
};

/// The hand's full orientation against the nearest map sample's at t = T (beyond the paper:
/// its 5-D hand task leaves the roll about the grasp axis free, but a sampled grasp's force
/// closure holds at its own roll): g_o = w (3 − tr(R_sᵀ R_WH)) = 2 w (1 − cos θ), θ the angle
/// between the hand frame and the sample's. The nearest sample is found (in the index's
/// feature space) once per rollout and held; the gradient is exact for it:
/// ∂g_o/∂q = −w vᵀ J_ω, v = vee(M − Mᵀ) of M = R_WH R_sᵀ.
class TaskMapOrientationCost : public CostTerm {
 public:
  /// `R_WS[i]`: the world orientation of the palm at the index's column i; `hand`: the body
  /// whose orientation is compared (the palm frame the samples were taken in).
  TaskMapOrientationCost(std::shared_ptr<const TaskMapIndex> index,
                         std::shared_ptr<const std::vector<Eigen::Matrix3d>> R_WS, int hand, double weight);
  std::string name() const override { return "orientation"; }
  double StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd> grad) override;
  std::unique_ptr<CostTerm> Clone() const override;
  double MinimumRemaining() const override { return weight_ >= 0.0 ? 0.0 : -std::numeric_limits<double>::infinity(); }
  /// The angle to the nearest sample's orientation at the last rollout's end [rad].
  double angle() const { return angle_; }

 private:
  std::shared_ptr<const TaskMapIndex> index_;
  std::shared_ptr<const std::vector<Eigen::Matrix3d>> R_WS_;
  int hand_;
  double weight_;
  double angle_ = 0.0;
  Eigen::VectorXd x_;
  Eigen::MatrixXd Jw_;
};

}  // namespace fg::planning
