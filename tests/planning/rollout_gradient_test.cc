// dC/dx* of the forward/backward pass (A.6–A.17) against central finite differences of the
// very rollout's cost, on the paper scenario with collisions active.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <random>
#include <thread>

#include "fg/models/error.h"
#include "fg/models/scenario.h"
#include "fg/planning/planner.h"
#include "fg/planning/rollout.h"
#include "fg/planning/task_map_cost.h"

// Counts heap allocations while g_count_allocations is set (the rollout's allocation guard
// below): malloc itself, which Eigen's buffers and operator new both come from (glibc).
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_realloc(void* p, std::size_t size);
extern "C" void* malloc(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) ++g_allocations;
  return __libc_malloc(size);
}
extern "C" void* realloc(void* p, std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) ++g_allocations;
  return __libc_realloc(p, size);
}

namespace fg::planning {
namespace {

struct GradientSetup {
  std::shared_ptr<const models::Scenario> scenario;
  PlanningProblem problem;
  std::unique_ptr<Rollout> rollout;
  Eigen::MatrixXd attractors;
};

// A shortened movement (1 s, K = 6) keeps the 2·d·K finite-difference rollouts quick while
// exercising every term: the straight-line initialization runs the hand through the table and
// basket, so collision, target, joint-limit, length and velocity terms are all active.
GradientSetup MakeSetup(double duration_s, int K) {
  GradientSetup s;
  s.scenario = std::make_shared<const models::Scenario>(models::MakePaperBasketScenario("near"));
  s.problem = MakeHandleTargetProblem(s.scenario);
  PlannerOptions options;
  options.attractor.duration_s = duration_s;
  options.attractor.num_attractors = K;
  options.controller.inverse_weights = Eigen::VectorXd::Ones(s.scenario->model.num_dofs());
  for (const int f : s.scenario->finger_dofs) options.controller.inverse_weights[f] = 0.0;
  const models::KinematicModel& m = s.scenario->model;
  auto collision = std::make_shared<const models::CollisionModel>(m, s.scenario->pairs);
  std::vector<std::unique_ptr<CostTerm>> terms;
  terms.push_back(std::make_unique<TargetCost>(s.scenario->task, s.problem.target_rows,
                                               s.problem.target, s.problem.target_row_weights,
                                               options.weights.target));
  terms.push_back(std::make_unique<CollisionCost>(m, collision, options.weights.collision));
  terms.push_back(std::make_unique<JointLimitCost>(m, 0.05, options.weights.joint_limits));
  terms.push_back(std::make_unique<TrajectoryLengthCost>(options.weights.length));
  terms.push_back(std::make_unique<FinalVelocityCost>(options.weights.final_velocity));
  terms.push_back(std::make_unique<DetourCost>(1.0, options.controller.inverse_weights));
  s.rollout = std::make_unique<Rollout>(
      m, WholeBodyController(m, s.scenario->task, options.controller), options.attractor,
      std::move(terms));
  const Eigen::VectorXd x0 = s.rollout->TaskState(s.problem.q_start);
  Eigen::VectorXd goal = x0;
  for (size_t i = 0; i < s.problem.target_rows.size(); ++i) {
    goal[s.problem.target_rows[i]] = s.problem.target[i];
  }
  s.attractors = LinearAttractors(x0, goal, K);
  return s;
}

double MaxRelativeError(GradientSetup& s, GradientMode mode, Eigen::MatrixXd* analytic,
                        Eigen::MatrixXd* numeric) {
  s.rollout->Forward(s.problem.q_start, s.attractors, true);
  s.rollout->Backward(mode, analytic);
  const double h = 1e-6;
  numeric->resize(analytic->rows(), analytic->cols());
  for (int k = 0; k < analytic->cols(); ++k) {
    for (int i = 0; i < analytic->rows(); ++i) {
      Eigen::MatrixXd p = s.attractors, m = s.attractors;
      p(i, k + 1) += h;
      m(i, k + 1) -= h;
      (*numeric)(i, k) = (s.rollout->Forward(s.problem.q_start, p, false) -
                          s.rollout->Forward(s.problem.q_start, m, false)) /
                         (2 * h);
    }
  }
  return (*analytic - *numeric).cwiseAbs().maxCoeff() / numeric->cwiseAbs().maxCoeff();
}

TEST(RolloutGradientTest, ExactGradientMatchesFiniteDifferencesWithCollisionsActive) {
  GradientSetup s = MakeSetup(1.0, 6);
  s.rollout->Forward(s.problem.q_start, s.attractors, false);
  const auto& values = s.rollout->term_values();
  for (size_t i = 0; i < values.size(); ++i) {
    std::cout << s.rollout->terms()[i]->name() << " = " << values[i] << "\n";
  }
  ASSERT_GT(values[1], 0.0) << "the collision term must be active for this test to mean much";
  Eigen::MatrixXd analytic, numeric;
  const double err = MaxRelativeError(s, GradientMode::kExact, &analytic, &numeric);
  std::cout << "exact gradient: max |analytic − numeric| / max |numeric| = " << err << "\n";
  EXPECT_LT(err, 1e-4) << "analytic:\n" << analytic.transpose() << "\nnumeric:\n"
                       << numeric.transpose();
}

TEST(RolloutGradientTest, FirstOrderModeErrorIsMeasured) {
  GradientSetup s = MakeSetup(1.0, 6);
  Eigen::MatrixXd analytic, numeric;
  const double err = MaxRelativeError(s, GradientMode::kFirstOrder, &analytic, &numeric);
  std::cout << "first-order gradient (∂J# terms dropped): relative error " << err << "\n";
  RecordProperty("first_order_relative_error", std::to_string(err));
  // An approximation, but a descent direction: its inner product with the true gradient is
  // positive.
  const double cosine = (analytic.array() * numeric.array()).sum() / (analytic.norm() * numeric.norm());
  std::cout << "cosine to the true gradient " << cosine << "\n";
  EXPECT_GT(cosine, 0.5);
}

// The detour term alone on a wandering path: its transitions sum to the path's length beyond
// the straight line over the counted DoF, each adds ≥ 0, and its partials are the finite
// differences of that sum.
TEST(DetourCostTest, IsThePathBeyondTheStraightLineWithItsPartials) {
  const int n = 5, T = 40;
  Eigen::VectorXd counted = Eigen::VectorXd::Ones(n);
  counted[3] = 0.0;  // as a finger: moves, not counted
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.05);
  Eigen::MatrixXd q(n, T + 1);
  q.col(0).setZero();
  for (int t = 1; t <= T; ++t) {
    for (int i = 0; i < n; ++i) q(i, t) = q(i, t - 1) + 0.02 * (i + 1) + noise(rng);
  }
  const double eps = 1e-4;
  DetourCost term(2.0, counted, eps);
  auto total = [&](const Eigen::MatrixXd& path, Eigen::MatrixXd* grad) {
    double c = 0.0;
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(n, T + 1);
    for (int t = 0; t < T; ++t) {
      const double step = term.TransitionCost(t, T, 0.01, path.col(t), path.col(t + 1), grad != nullptr,
                                              g.col(t), g.col(t + 1));
      EXPECT_GE(step, 0.0) << "transition " << t;
      c += step;
    }
    if (grad != nullptr) *grad = g;
    return c;
  };
  Eigen::MatrixXd grad;
  const double c = total(q, &grad);
  // The same by hand over the counted DoF, ε-smoothed.
  auto smooth = [&](const Eigen::VectorXd& v) { return std::sqrt(v.cwiseProduct(counted).squaredNorm() + eps * eps); };
  double path = 0.0;
  for (int t = 0; t < T; ++t) path += smooth(q.col(t + 1) - q.col(t));
  const double expected = 2.0 * (path - (smooth(q.col(T) - q.col(0)) - eps));
  EXPECT_NEAR(c, expected, 1e-12 * expected);
  EXPECT_GT(c, 0.1) << "a wandering path has a detour";
  // A straight path (at constant speed along one direction) has none, but for the smoothing:
  // the first step's ε, and ε²/2‖Δq‖ a step.
  Eigen::MatrixXd straight(n, T + 1);
  for (int t = 0; t <= T; ++t) straight.col(t) = t * 0.01 * Eigen::VectorXd::LinSpaced(n, 1.0, 2.0);
  EXPECT_LT(total(straight, nullptr), 2.0 * 1.5 * eps);
  // Partials against central differences, every step after the fixed start.
  const double h = 1e-6;
  double worst = 0.0;
  for (int t = 1; t <= T; ++t) {
    for (int i = 0; i < n; ++i) {
      Eigen::MatrixXd p = q, m = q;
      p(i, t) += h;
      m(i, t) -= h;
      const double numeric = (total(p, nullptr) - total(m, nullptr)) / (2 * h);
      worst = std::max(worst, std::abs(numeric - grad(i, t)));
      if (i == 3) {
        EXPECT_EQ(grad(i, t), 0.0) << "an uncounted DoF has no partial";
      }
    }
  }
  EXPECT_LT(worst, 1e-6 * grad.cwiseAbs().maxCoeff()) << "largest |analytic − numeric| " << worst;
}

// A forward pass told to abort above a cost stops early only where the whole pass would have
// ended above it, and otherwise returns the same cost: a line search accepts and rejects the
// same trials with it.
TEST(RolloutAbortTest, StopsOnlyWhereTheTotalWouldBeAbove) {
  GradientSetup s = MakeSetup(1.0, 6);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  int aborted = 0, completed = 0;
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::MatrixXd x = s.attractors;
    for (int k = 1; k < x.cols(); ++k) {
      for (int i = 0; i < x.rows(); ++i) x(i, k) += noise(rng);
    }
    const double total = s.rollout->Forward(s.problem.q_start, x, true);
    ASSERT_FALSE(s.rollout->aborted());
    // Thresholds from far below the total to just above it.
    for (const double f : {0.01, 0.5, 0.9, 0.999999, 1.000001}) {
      const double above = f * total;
      const double c = s.rollout->Forward(s.problem.q_start, x, true, above);
      if (s.rollout->aborted()) {
        ++aborted;
        EXPECT_TRUE(std::isinf(c));
        EXPECT_GT(total, above) << "aborted although the total " << total << " is not above " << above;
      } else {
        ++completed;
        EXPECT_EQ(c, total);
      }
    }
  }
  std::cout << aborted << " passes stopped early, " << completed << " ran to the end\n";
  EXPECT_GT(aborted, 40);
  // A term that cannot bound what it still adds (the default) never lets a pass stop.
  struct Unbounded : CostTerm {
    std::string name() const override { return "unbounded"; }
    std::unique_ptr<CostTerm> Clone() const override { return std::make_unique<Unbounded>(); }
  };
  std::vector<std::unique_ptr<CostTerm>> terms;
  terms.push_back(std::make_unique<TrajectoryLengthCost>(1.0));
  terms.push_back(std::make_unique<Unbounded>());
  Rollout unbounded(s.scenario->model, s.rollout->controller(), s.rollout->attractor_options(), std::move(terms));
  const double total = unbounded.Forward(s.problem.q_start, s.attractors, false);
  EXPECT_EQ(unbounded.Forward(s.problem.q_start, s.attractors, false, 0.0), total);
  EXPECT_FALSE(unbounded.aborted());
}

// The cost terms evaluated on the helper thread beside the dynamics (Rollout::Forward's
// pipeline) give what they give on the caller's thread, to the bit: the cost, each term, the
// motion, the gradient, and where a pass told to abort stops.
TEST(RolloutHelperTest, CostsBesideTheDynamicsAreTheSameToTheBit) {
  GradientSetup s = MakeSetup(1.0, 6);
  GradientSetup alone = MakeSetup(1.0, 6);
  // (kAlways: the helper also when other tests keep the machine's cores busy.)
  const bool two_cores = std::thread::hardware_concurrency() >= 2;
  s.rollout->set_cost_helper(CostHelperUse::kAlways);
  alone.rollout->set_cost_helper(CostHelperUse::kNever);
  // Where the terms ran: the helper's thread when it is free (on a machine with two cores).
  struct Where : CostTerm {
    std::thread::id* id;
    explicit Where(std::thread::id* i) : id(i) {}
    std::string name() const override { return "where"; }
    double StepCost(const StepContext&, Eigen::Ref<Eigen::VectorXd>) override {
      *id = std::this_thread::get_id();
      return 0.0;
    }
    std::unique_ptr<CostTerm> Clone() const override { return std::make_unique<Where>(id); }
  };
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  int aborted = 0;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::MatrixXd x = s.attractors;
    for (int k = 1; k < x.cols(); ++k) {
      for (int i = 0; i < x.rows(); ++i) x(i, k) += noise(rng);
    }
    const double c = s.rollout->Forward(s.problem.q_start, x, true);
    EXPECT_EQ(s.rollout->used_cost_helper(), two_cores);
    ASSERT_EQ(c, alone.rollout->Forward(s.problem.q_start, x, true));
    EXPECT_FALSE(alone.rollout->used_cost_helper());
    EXPECT_EQ(s.rollout->term_values(), alone.rollout->term_values());
    EXPECT_TRUE(s.rollout->q_trajectory() == alone.rollout->q_trajectory());
    for (const GradientMode mode : {GradientMode::kExact, GradientMode::kFirstOrder}) {
      Eigen::MatrixXd g, g_alone;
      s.rollout->Backward(mode, &g);
      alone.rollout->Backward(mode, &g_alone);
      EXPECT_TRUE(g == g_alone) << ToString(mode) << " gradient differs by " << (g - g_alone).cwiseAbs().maxCoeff();
    }
    for (const double f : {0.3, 0.9, 0.999999, 1.000001}) {
      const double c1 = s.rollout->Forward(s.problem.q_start, x, true, f * c);
      const double c2 = alone.rollout->Forward(s.problem.q_start, x, true, f * c);
      EXPECT_EQ(c1, c2);
      EXPECT_EQ(s.rollout->aborted(), alone.rollout->aborted()) << "threshold " << f << " × the total";
      aborted += s.rollout->aborted();
    }
  }
  EXPECT_GT(aborted, 10);
  if (two_cores) {
    std::thread::id where;
    std::vector<std::unique_ptr<CostTerm>> terms;
    terms.push_back(std::make_unique<TrajectoryLengthCost>(1.0));
    terms.push_back(std::make_unique<Where>(&where));
    Rollout r(s.scenario->model, s.rollout->controller(), s.rollout->attractor_options(), std::move(terms));
    r.set_cost_helper(CostHelperUse::kAlways);
    r.Forward(s.problem.q_start, s.attractors, false);
    EXPECT_NE(where, std::this_thread::get_id()) << "the terms ran on the caller's thread";
    r.set_cost_helper(CostHelperUse::kNever);
    r.Forward(s.problem.q_start, s.attractors, false);
    EXPECT_EQ(where, std::this_thread::get_id());
  }
}

// A term that throws on the helper's thread makes Forward throw that, on the caller's thread;
// the chain stops, and the next pass runs as usual (the helper is free again).
TEST(RolloutHelperTest, ATermsErrorReachesTheCaller) {
  GradientSetup s = MakeSetup(1.0, 6);
  struct Throws : CostTerm {
    std::string name() const override { return "throws"; }
    double StepCost(const StepContext& ctx, Eigen::Ref<Eigen::VectorXd>) override {
      FG_THROW_UNLESS(ctx.t != 40, "no cost at step ", ctx.t);
      return 0.0;
    }
    std::unique_ptr<CostTerm> Clone() const override { return std::make_unique<Throws>(); }
  };
  for (const bool helper : {true, false}) {
    std::vector<std::unique_ptr<CostTerm>> terms;
    terms.push_back(std::make_unique<TrajectoryLengthCost>(1.0));
    terms.push_back(std::make_unique<Throws>());
    Rollout r(s.scenario->model, s.rollout->controller(), s.rollout->attractor_options(), std::move(terms));
    r.set_cost_helper(helper ? CostHelperUse::kAlways : CostHelperUse::kNever);
    for (int pass = 0; pass < 3; ++pass) {
      try {
        r.Forward(s.problem.q_start, s.attractors, true);
        ADD_FAILURE() << "no error";
      } catch (const InputError& e) {
        EXPECT_STREQ(e.what(), "no cost at step 40");
      }
      EXPECT_EQ(r.used_cost_helper(), helper && std::thread::hardware_concurrency() >= 2);
    }
  }
  s.rollout->set_cost_helper(CostHelperUse::kAlways);
  const double c = s.rollout->Forward(s.problem.q_start, s.attractors, true);
  EXPECT_TRUE(std::isfinite(c));
  EXPECT_EQ(s.rollout->used_cost_helper(), std::thread::hardware_concurrency() >= 2);
}

// A rollout that diverges ends as it does alone: the same error at the same step, or the same
// abort where the threshold is crossed first, or the error of a term that refuses the
// non-finite step (alone its transition's costs come before the divergence is reported).
TEST(RolloutHelperTest, ADivergenceEndsThePassAsAlone) {
  GradientSetup s = MakeSetup(1.0, 6);
  struct RefusesNonFinite : CostTerm {
    std::string name() const override { return "refuses"; }
    double TransitionCost(int t, int, double, const Eigen::Ref<const Eigen::VectorXd>&,
                          const Eigen::Ref<const Eigen::VectorXd>& q_next, bool, Eigen::Ref<Eigen::VectorXd>,
                          Eigen::Ref<Eigen::VectorXd>) override {
      FG_THROW_UNLESS(q_next.allFinite(), "step ", t + 1, " is not finite");
      return 0.0;
    }
    double MinimumRemaining() const override { return 0.0; }
    std::unique_ptr<CostTerm> Clone() const override { return std::make_unique<RefusesNonFinite>(); }
  };
  int divergences = 0, refusals = 0;
  for (const bool refuse : {false, true}) {
    for (const double scale : {1e100, 1e200, 1e300}) {
      Eigen::MatrixXd x = s.attractors;
      x.block(0, 1, 3, x.cols() - 1).array() += scale;
      for (const double above : {std::numeric_limits<double>::infinity(), 1e3, 1e30}) {
        std::string outcome[2];
        for (const bool helper : {false, true}) {
          std::vector<std::unique_ptr<CostTerm>> terms;
          terms.push_back(std::make_unique<TrajectoryLengthCost>(1.0));
          if (refuse) terms.push_back(std::make_unique<RefusesNonFinite>());
          Rollout r(s.scenario->model, s.rollout->controller(), s.rollout->attractor_options(), std::move(terms));
          r.set_cost_helper(helper ? CostHelperUse::kAlways : CostHelperUse::kNever);
          try {
            const double c = r.Forward(s.problem.q_start, x, true, above);
            outcome[helper] = "cost " + std::to_string(c) + (r.aborted() ? " aborted" : "");
          } catch (const InputError& e) {
            outcome[helper] = e.what();
          }
        }
        EXPECT_EQ(outcome[1], outcome[0]) << "attractors + " << scale << ", abort above " << above;
        divergences += outcome[0].find("diverged") != std::string::npos;
        refusals += outcome[0].find("is not finite") != std::string::npos;
      }
    }
  }
  std::cout << divergences << " passes diverged, " << refusals << " refused by the term\n";
  EXPECT_GT(divergences, 0);
  EXPECT_GT(refusals, 0);
}

}  // namespace
}  // namespace fg::planning

namespace fg::planning {
namespace {

// No allocation inside the rollout loop: once its buffers are sized by a first pass, a forward
// pass (with gradient bookkeeping) and the backward passes of a grasp plan's rollout — every
// term the planner adds, the task map's too — allocate nothing per step: a 3 s movement as
// little as a 1 s one, and no more than the task map's k-d tree queries at the final step
// (nanoflann sizes a buffer per query; three queries a forward pass), STYLE.md's guard.
TEST(RolloutAllocationTest, PassesAllocateNothingPerStep) {
  GradientSetup s = MakeSetup(1.0, 6);
  // The task-map terms on a synthetic map around the start posture's hand pose.
  const auto& task = s.scenario->task;
  std::vector<int> rows;
  for (const char* name : {"hand_position", "hand_axis"}) {
    const int e = task.FindElement(name);
    for (int i = 0; i < task.elements()[e].dim(); ++i) rows.push_back(task.offset(e) + i);
  }
  const Eigen::VectorXd x0 = s.rollout->TaskState(s.problem.q_start);
  std::mt19937 rng(5);
  std::normal_distribution<double> pos(0.0, 0.05), ang(0.0, 0.3);
  TaskMapFeatures f;
  f.rows = rows;
  f.samples.resize(5, 200);
  f.quality.resize(200);
  for (int i = 0; i < 200; ++i) {
    for (int r = 0; r < 5; ++r) f.samples(r, i) = x0[rows[r]] + (r < 3 ? pos(rng) : ang(rng));
    f.quality[i] = -0.01 * (i % 7);
  }
  f.metric = (Eigen::VectorXd(5) << 1, 1, 1, 0.01, 0.01).finished();
  auto index = std::make_shared<const TaskMapIndex>(f);
  auto R_WS = std::make_shared<std::vector<Eigen::Matrix3d>>();
  for (int i = 0; i < 200; ++i) R_WS->push_back(Eigen::AngleAxisd(0.01 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  const models::KinematicModel& m = s.scenario->model;
  auto collision = std::make_shared<const models::CollisionModel>(m, s.scenario->pairs);
  // Allocations in two forward and four backward passes of a movement of `duration_s`.
  auto count = [&](double duration_s) {
    PlannerOptions options;
    options.attractor.duration_s = duration_s;
    options.attractor.num_attractors = 6;
    options.controller.inverse_weights = Eigen::VectorXd::Ones(m.num_dofs());
    for (const int finger : s.scenario->finger_dofs) options.controller.inverse_weights[finger] = 0.0;
    std::vector<std::unique_ptr<CostTerm>> terms;
    terms.push_back(std::make_unique<TargetCost>(task, s.problem.target_rows, s.problem.target,
                                                 s.problem.target_row_weights, options.weights.target));
    terms.push_back(std::make_unique<CollisionCost>(m, collision, options.weights.collision));
    terms.push_back(std::make_unique<JointLimitCost>(m, 0.05, options.weights.joint_limits, options.controller.inverse_weights));
    terms.push_back(std::make_unique<TrajectoryLengthCost>(options.weights.length));
    terms.push_back(std::make_unique<FinalVelocityCost>(options.weights.final_velocity));
    terms.push_back(std::make_unique<TaskMapProximityCost>(index, 1e4));
    terms.push_back(std::make_unique<TaskMapQualityCost>(index, 0.01, 1e2));
    terms.push_back(std::make_unique<TaskMapOrientationCost>(index, R_WS, s.scenario->hand, 10.0));
    Rollout rollout(m, WholeBodyController(m, task, options.controller), options.attractor, std::move(terms));
    Eigen::MatrixXd grad;
    auto passes = [&](const Eigen::MatrixXd& attractors) {
      const double c = rollout.Forward(s.problem.q_start, attractors, true);
      rollout.Backward(GradientMode::kExact, &grad);
      rollout.Backward(GradientMode::kFirstOrder, &grad);
      return c;
    };
    passes(s.attractors);  // sizes what the passes keep
    Eigen::MatrixXd moved = s.attractors;
    moved.rightCols(moved.cols() - 1).array() += 0.01;
    g_allocations = 0;
    g_count_allocations = true;
    const double c0 = passes(s.attractors);
    const double c1 = passes(moved);
    g_count_allocations = false;
    EXPECT_TRUE(std::isfinite(c0) && std::isfinite(c1));
    EXPECT_GT(rollout.term_values()[1], 0.0) << "the collision term is active";
    EXPECT_GT(rollout.term_values()[5], 0.0) << "the proximity term is active";
    return g_allocations.load();
  };
  const long short_run = count(1.0), long_run = count(3.0);
  std::cout << "allocations in 2 forward + 4 backward passes: " << short_run << " (100 steps), " << long_run
            << " (300 steps)\n";
  EXPECT_EQ(long_run, short_run) << "allocations that grow with the steps";
  EXPECT_LE(long_run, 2 * 3);
  // The guard counts: a fresh gradient output is sized by a pass.
  Eigen::MatrixXd fresh;
  g_allocations = 0;
  g_count_allocations = true;
  s.rollout->Forward(s.problem.q_start, s.attractors, true);
  s.rollout->Backward(GradientMode::kFirstOrder, &fresh);
  g_count_allocations = false;
  EXPECT_GT(g_allocations.load(), 0);
}

}  // namespace
}  // namespace fg::planning
