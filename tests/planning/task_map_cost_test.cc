// The task-map costs (18)–(21): proximity to the nearest map sample and the Gaussian-mixture
// quality, both at the final step, with gradients through J_rel against central differences.

#include "fg/planning/task_map_cost.h"

#include <gtest/gtest.h>

#include <random>

#include "fg/models/error.h"
#include "fg/models/scenario.h"

namespace fg::planning {
namespace {

class TaskMapCostTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = std::make_shared<const models::Scenario>(models::MakePaperBasketScenario("near"));
    const auto& task = scenario_->task;
    for (const char* name : {"hand_position", "hand_axis"}) {
      const int e = task.FindElement(name);
      for (int i = 0; i < task.elements()[e].dim(); ++i) rows_.push_back(task.offset(e) + i);
    }
    state_ = std::make_unique<models::KinematicState>(scenario_->model);
    // A synthetic map scattered around the start posture's hand pose.
    std::mt19937 rng(7);
    std::normal_distribution<double> pos(0.0, 0.03), ang(0.0, 0.2);
    std::uniform_real_distribution<double> quality(-0.3, 0.0);
    const Eigen::VectorXd x0 = TaskState(scenario_->q_start);
    TaskMapFeatures f;
    f.rows = rows_;
    f.samples.resize(5, 400);
    f.quality.resize(400);
    for (int i = 0; i < 400; ++i) {
      for (int r = 0; r < 5; ++r) f.samples(r, i) = x0[rows_[r]] + (r < 3 ? pos(rng) : ang(rng));
      f.quality[i] = quality(rng);
    }
    f.metric = (Eigen::VectorXd(5) << 1, 1, 1, 0.01, 0.01).finished();
    index_ = std::make_shared<const TaskMapIndex>(f);
  }

  Eigen::VectorXd TaskState(const Eigen::VectorXd& q) {
    state_->Update(q);
    Eigen::VectorXd x(scenario_->task.dim());
    scenario_->task.Evaluate(*state_, x, nullptr);
    return x;
  }

  // The term's value at the final step of a configuration, and its gradient in q.
  double Evaluate(CostTerm* term, const Eigen::VectorXd& q, Eigen::VectorXd* grad) {
    state_->Update(q);
    Eigen::VectorXd x(scenario_->task.dim());
    Eigen::MatrixXd J;
    scenario_->task.Evaluate(*state_, x, &J);
    StepContext ctx;
    ctx.t = ctx.num_steps = 300;
    ctx.state = state_.get();
    ctx.x = &x;
    ctx.J = &J;
    ctx.need_gradient = grad != nullptr;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(q.size());
    const double v = term->StepCost(ctx, g);
    if (grad) *grad = g;
    return v;
  }

  void CheckGradient(CostTerm* term, double tolerance) {
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.05);
    for (int trial = 0; trial < 10; ++trial) {
      Eigen::VectorXd q = scenario_->q_start;
      for (int i = 0; i < q.size(); ++i) q[i] += noise(rng);
      Eigen::VectorXd g;
      const double v = Evaluate(term, q, &g);
      Eigen::VectorXd gn(q.size());
      const double h = 1e-6;
      for (int j = 0; j < q.size(); ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        gn[j] = (Evaluate(term, qp, nullptr) - Evaluate(term, qm, nullptr)) / (2 * h);
      }
      const double scale = std::max(1e-9, gn.cwiseAbs().maxCoeff());
      EXPECT_LT((g - gn).cwiseAbs().maxCoeff() / scale, tolerance)
          << term->name() << " trial " << trial << " value " << v << "\nanalytic " << g.transpose()
          << "\nnumeric  " << gn.transpose();
    }
  }

  std::shared_ptr<const models::Scenario> scenario_;
  std::vector<int> rows_;
  std::unique_ptr<models::KinematicState> state_;
  std::shared_ptr<const TaskMapIndex> index_;
};

TEST_F(TaskMapCostTest, NearestSampleMatchesBruteForce) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  const auto& f = index_->features();
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd x = f.samples.col(trial);
    for (int r = 0; r < 5; ++r) x[r] += noise(rng);
    double best = INFINITY;
    int best_i = -1;
    for (int i = 0; i < index_->size(); ++i) {
      const Eigen::VectorXd e = x - f.samples.col(i);
      const double d2 = e.dot(f.metric.cwiseProduct(e));
      if (d2 < best) best = d2, best_i = i;
    }
    double d2 = 0.0;
    EXPECT_EQ(index_->Nearest(x, &d2), best_i);
    EXPECT_NEAR(d2, best, 1e-12);
  }
}

TEST_F(TaskMapCostTest, ProximityIsZeroOnASampleAndItsGradientIsExact) {
  TaskMapProximityCost proximity(index_, 10.0);
  CheckGradient(&proximity, 1e-6);
  // At the start posture the final hand pose is near samples; on a sample it is zero.
  const Eigen::VectorXd x0 = TaskState(scenario_->q_start);
  TaskMapFeatures f = index_->features();
  for (int r = 0; r < 5; ++r) f.samples(r, 0) = x0[rows_[r]];
  TaskMapProximityCost on(std::make_shared<const TaskMapIndex>(f), 10.0);
  Eigen::VectorXd g;
  EXPECT_NEAR(Evaluate(&on, scenario_->q_start, &g), 0.0, 1e-20);
  EXPECT_EQ(on.nearest(), 0);
  EXPECT_LT(g.norm(), 1e-9);
}

// The hand's full orientation against the nearest sample's: exact gradient, zero on a sample's
// own orientation, 2 w (1 − cos θ) at an angle θ from it.
TEST_F(TaskMapCostTest, OrientationGradientIsExactAndZeroAtTheSamplesRoll) {
  state_->Update(scenario_->q_start);
  const Eigen::Matrix3d R0 = state_->X_WB(scenario_->hand).linear();
  std::mt19937 rng(5);
  std::normal_distribution<double> angle(0.0, 0.4);
  auto R_WS = std::make_shared<std::vector<Eigen::Matrix3d>>();
  for (int i = 0; i < index_->size(); ++i) {
    const Eigen::Vector3d w(angle(rng), angle(rng), angle(rng));
    R_WS->push_back(Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * R0);
  }
  TaskMapOrientationCost orientation(index_, R_WS, scenario_->hand, 3.0);
  CheckGradient(&orientation, 1e-6);
  // Every sample at the start's orientation: zero, flat; turned by θ about the grasp axis:
  // 2 w (1 − cos θ).
  auto same = std::make_shared<std::vector<Eigen::Matrix3d>>(static_cast<size_t>(index_->size()), R0);
  TaskMapOrientationCost zero(index_, same, scenario_->hand, 3.0);
  Eigen::VectorXd g;
  EXPECT_NEAR(Evaluate(&zero, scenario_->q_start, &g), 0.0, 1e-12);
  EXPECT_LT(g.norm(), 1e-9);
  const double theta = 0.7;
  auto turned = std::make_shared<std::vector<Eigen::Matrix3d>>(
      static_cast<size_t>(index_->size()), R0 * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).toRotationMatrix());
  TaskMapOrientationCost at_theta(index_, turned, scenario_->hand, 3.0);
  EXPECT_NEAR(Evaluate(&at_theta, scenario_->q_start, nullptr), 2.0 * 3.0 * (1.0 - std::cos(theta)), 1e-12);
  EXPECT_NEAR(at_theta.angle(), theta, 1e-9);
  // A table of orientations that does not match the map is refused.
  auto short_table = std::make_shared<std::vector<Eigen::Matrix3d>>(3, R0);
  EXPECT_THROW(TaskMapOrientationCost(index_, short_table, scenario_->hand, 1.0), InputError);
}

TEST_F(TaskMapCostTest, QualityGradientIsExactAndUniformQualityIsFlat) {
  TaskMapQualityCost quality(index_, 0.03, 5.0);
  CheckGradient(&quality, 1e-5);
  TaskMapFeatures f = index_->features();
  f.quality.setConstant(-0.2);
  TaskMapQualityCost flat(std::make_shared<const TaskMapIndex>(f), 0.03, 1.0);
  Eigen::VectorXd g;
  EXPECT_NEAR(Evaluate(&flat, scenario_->q_start, &g), -0.2, 1e-12);
  EXPECT_LT(g.norm(), 1e-9);
}

TEST_F(TaskMapCostTest, FarFromTheMapQualityIsInactive) {
  TaskMapFeatures f = index_->features();
  f.samples.row(0).array() += 1.0;  // every sample 1 m away in x
  TaskMapQualityCost quality(std::make_shared<const TaskMapIndex>(f), 0.01, 1.0);
  Eigen::VectorXd g;
  EXPECT_EQ(Evaluate(&quality, scenario_->q_start, &g), 0.0);
  EXPECT_EQ(g.norm(), 0.0);
}

TEST_F(TaskMapCostTest, BadMapsAreRejected) {
  TaskMapFeatures f = index_->features();
  f.metric[0] = 0.0;
  EXPECT_THROW(TaskMapIndex{f}, InputError);
  f = index_->features();
  f.quality.resize(3);
  EXPECT_THROW(TaskMapIndex{f}, InputError);
  f = index_->features();
  f.samples.resize(5, 0);
  f.quality.resize(0);
  EXPECT_THROW(TaskMapIndex{f}, InputError);
  f = index_->features();
  f.samples(0, 0) = NAN;
  EXPECT_THROW(TaskMapIndex{f}, InputError);
  EXPECT_THROW(TaskMapQualityCost(index_, 0.0, 1.0), InputError);
}

}  // namespace
}  // namespace fg::planning
