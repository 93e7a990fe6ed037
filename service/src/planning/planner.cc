#include "fg/planning/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>

#include "fg/models/error.h"

namespace fg::planning {
namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

PlanResult Fail(PlanStatus status, std::string message) {
  PlanResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

std::string Fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// The variables are the optimized rows of the attractors x*_1..x*_K (columns 1..K of the
// d × (K+1) matrix), row by row within each attractor; the other rows stay as initialized.
struct Objective {
  Rollout* rollout;
  const Eigen::VectorXd* q_start;
  Eigen::MatrixXd attractors;  // column 0 fixed at φ(q_start)
  GradientMode mode;
  std::vector<int> rows;       // optimized task rows
  double forward_ms = 0.0, backward_ms = 0.0;
  int forwards = 0, backwards = 0;
  int helper_passes = 0;  // forwards whose costs ran on the helper thread
  // The variables of the last pass that ran to the end, and its cost: the rollout holds that motion.
  Eigen::VectorXd last_v = Eigen::VectorXd();
  double last_cost = 0.0;

  int size() const { return static_cast<int>(rows.size()) * (static_cast<int>(attractors.cols()) - 1); }
  Eigen::VectorXd Variables() const {
    Eigen::VectorXd v(size());
    const int r = static_cast<int>(rows.size());
    for (int k = 1; k < attractors.cols(); ++k) {
      for (int i = 0; i < r; ++i) v[(k - 1) * r + i] = attractors(rows[i], k);
    }
    return v;
  }
  // The cost at v; +∞ as soon as it is sure to be above abort_above (Rollout::Forward).
  double Value(const Eigen::VectorXd& v, bool gradient,
               double abort_above = std::numeric_limits<double>::infinity()) {
    const int r = static_cast<int>(rows.size());
    for (int k = 1; k < attractors.cols(); ++k) {
      for (int i = 0; i < r; ++i) attractors(rows[i], k) = v[(k - 1) * r + i];
    }
    const auto t0 = Clock::now();
    const double c = rollout->Forward(*q_start, attractors, gradient, abort_above);
    forward_ms += Ms(Clock::now() - t0);
    ++forwards;
    helper_passes += rollout->used_cost_helper() ? 1 : 0;
    if (rollout->aborted()) {
      last_v.resize(0);
    } else {
      last_v = v;
      last_cost = c;
    }
    return c;
  }
  void Gradient(Eigen::VectorXd* g) {
    Eigen::MatrixXd G;
    const auto t0 = Clock::now();
    rollout->Backward(mode, &G);
    backward_ms += Ms(Clock::now() - t0);
    ++backwards;
    const int r = static_cast<int>(rows.size());
    g->resize(size());
    for (int k = 0; k < G.cols(); ++k) {
      for (int i = 0; i < r; ++i) (*g)[k * r + i] = G(rows[i], k);
    }
  }
};

// The optimizer's state over the variables: iRprop+ or L-BFGS with a backtracking line search.
struct Descent {
  OptimizerType type;
  double initial_step;
  Eigen::VectorXd v, g, g_prev, step, last_move;
  double cost = 0.0, previous_cost = 0.0;
  std::deque<Eigen::VectorXd> S, Y;  // L-BFGS pairs

  Descent(OptimizerType t, double s0, Eigen::VectorXd v0)
      : type(t), initial_step(s0), v(std::move(v0)), g(Eigen::VectorXd::Zero(v.size())),
        g_prev(g), step(Eigen::VectorXd::Constant(v.size(), s0)), last_move(g) {}

  // (Re)starts at v on an objective: its cost and gradient there, from a clean state (RPROP's
  // step sizes back at the initial step: carried over from a converged coarse stage they were
  // measured to leave the fine stage crawling; no sign memory, no L-BFGS pairs).
  void Start(Objective& f) {
    cost = previous_cost = f.Value(v, true);
    f.Gradient(&g);
    g_prev.setZero();
    last_move.setZero();
    step.setConstant(initial_step);
    S.clear();
    Y.clear();
  }

  // One iteration. False if the line search found no descent (a local minimum); v and cost
  // then stay, and the objective's last rollout is not at v. Without `gradient_after` (the
  // last iteration there is), the accepted point's gradient is not computed: g is then stale.
  // `deadline`: the line search tries no further step once it has passed (a long movement's
  // rollout takes ~0.1 s, twenty of them would overrun a budget by seconds).
  bool Iterate(Objective& f, bool gradient_after = true,
               Clock::time_point deadline = Clock::time_point::max()) {
    if (type == OptimizerType::kRprop) {
      // iRprop+ (Igel & Hüsken): per-coordinate steps grow while the gradient keeps its sign
      // and shrink when it flips; a flip after a cost increase takes that coordinate's last
      // step back.
      const bool worse = cost > previous_cost;
      for (int i = 0; i < v.size(); ++i) {
        const double s = g[i] * g_prev[i];
        if (s > 0.0) {
          step[i] = std::min(step[i] * 1.2, 0.2);
          last_move[i] = g[i] > 0.0 ? -step[i] : step[i];
          v[i] += last_move[i];
        } else if (s < 0.0) {
          step[i] = std::max(step[i] * 0.5, 1e-7);
          if (worse) v[i] -= last_move[i];
          last_move[i] = 0.0;
          g[i] = 0.0;
        } else {
          last_move[i] = g[i] > 0.0 ? -step[i] : (g[i] < 0.0 ? step[i] : 0.0);
          v[i] += last_move[i];
        }
      }
      g_prev = g;
      previous_cost = cost;
      cost = f.Value(v, gradient_after);
      if (gradient_after) f.Gradient(&g);
      return true;
    }
    // L-BFGS two-loop recursion with a backtracking (Armijo) line search.
    Eigen::VectorXd q = g;
    std::vector<double> alphas(S.size());
    for (int i = static_cast<int>(S.size()) - 1; i >= 0; --i) {
      alphas[i] = S[i].dot(q) / Y[i].dot(S[i]);
      q -= alphas[i] * Y[i];
    }
    const double gamma = S.empty() ? initial_step / std::max(g.cwiseAbs().maxCoeff(), 1e-12)
                                   : S.back().dot(Y.back()) / Y.back().squaredNorm();
    q *= gamma;
    for (size_t i = 0; i < S.size(); ++i) {
      const double beta = Y[i].dot(q) / Y[i].dot(S[i]);
      q += (alphas[i] - beta) * S[i];
    }
    Eigen::VectorXd dir = -q;
    double slope = g.dot(dir);
    if (!(slope < 0.0)) {
      S.clear();
      Y.clear();
      dir = -g * (initial_step / std::max(g.cwiseAbs().maxCoeff(), 1e-12));
      slope = g.dot(dir);
    }
    double t = 1.0, c_new = 0.0;
    Eigen::VectorXd v_new;
    bool accepted = false;
    for (int ls = 0; ls < 20 && !accepted; ++ls) {
      if (ls > 0 && Clock::now() >= deadline) break;
      v_new = v + t * dir;
      // A trial's rollout stops once it is sure to miss the sufficient decrease (the same
      // trials are accepted; rejected ones cost less).
      const double armijo = cost + 1e-4 * t * slope;
      c_new = f.Value(v_new, true, armijo);
      accepted = c_new <= armijo;
      if (!accepted) t *= 0.5;
    }
    if (!accepted) return false;
    if (!gradient_after) {
      v = v_new;
      cost = c_new;
      return true;
    }
    Eigen::VectorXd g_new;
    f.Gradient(&g_new);
    const Eigen::VectorXd s = v_new - v, y = g_new - g;
    if (s.dot(y) > 1e-12) {
      S.push_back(s);
      Y.push_back(y);
      if (S.size() > 8) {
        S.pop_front();
        Y.pop_front();
      }
    }
    v = v_new;
    g = g_new;
    cost = c_new;
    return true;
  }
};

// The largest excess of a joint beyond its limits along a trajectory (n × (T+1)), 0 if none;
// *dof receives the joint (−1 if none). A start already beyond a limit (the service accepts
// one a little over, as a robot's encoders report it) moves that limit out to it: the motion
// answers for going farther, not for where it starts.
double LimitExcess(const models::KinematicModel& model, const Eigen::MatrixXd& q, int* dof) {
  double worst = 0.0;
  if (dof != nullptr) *dof = -1;
  for (int t = 0; t < q.cols(); ++t) {
    for (int i = 0; i < model.num_dofs(); ++i) {
      const double lower = std::min(model.lower_limits()[i], q(i, 0));
      const double upper = std::max(model.upper_limits()[i], q(i, 0));
      const double over = std::max(lower - q(i, t), q(i, t) - upper);
      if (over > worst) {
        worst = over;
        if (dof != nullptr) *dof = i;
      }
    }
  }
  return worst;
}

// A joint this far beyond its limit [rad or m] still counts as within it.
constexpr double kLimitSlack = 1e-3;

}  // namespace

const char* ToString(OptimizerType type) {
  switch (type) {
    case OptimizerType::kRprop: return "rprop";
    case OptimizerType::kLbfgs: return "lbfgs";
  }
  return "?";
}

const char* ToString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSuccess: return "success";
    case PlanStatus::kTimeout: return "timeout";
    case PlanStatus::kNotConverged: return "not_converged";
    case PlanStatus::kTargetNotReached: return "target_not_reached";
    case PlanStatus::kInCollision: return "in_collision";
    case PlanStatus::kStartInCollision: return "start_in_collision";
    case PlanStatus::kTargetOutOfReach: return "target_out_of_reach";
    case PlanStatus::kInvalidOptions: return "invalid_options";
    case PlanStatus::kInvalidInput: return "invalid_input";
    case PlanStatus::kCancelled: return "cancelled";
  }
  return "?";
}

bool PlannerOptions::IsValid(int num_dofs, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!attractor.IsValid(why)) return false;
  if (!controller.IsValid(num_dofs, why)) return false;
  for (const auto& [name, w] : {std::pair{"target", weights.target},
                                {"collision", weights.collision},
                                {"joint_limits", weights.joint_limits},
                                {"length", weights.length},
                                {"final_velocity", weights.final_velocity},
                                {"detour", weights.detour}}) {
    if (!(w >= 0.0) || !std::isfinite(w)) {
      return fail(std::string("weight '") + name + "' must be finite and ≥ 0, got " + Fmt(w));
    }
  }
  if (!(joint_limit_margin > 0.0 && joint_limit_margin < 0.5)) {
    return fail("joint_limit_margin must be in (0, 0.5), got " + Fmt(joint_limit_margin));
  }
  if (max_iterations < 1) return fail("max_iterations must be ≥ 1, got " + std::to_string(max_iterations));
  if (!(tolerance >= 0.0)) return fail("tolerance must be ≥ 0, got " + Fmt(tolerance));
  if (!(absolute_tolerance >= 0.0)) return fail("absolute_tolerance must be ≥ 0, got " + Fmt(absolute_tolerance));
  if (!(target_tolerance > 0.0) || !std::isfinite(target_tolerance)) {
    return fail("target_tolerance must be positive and finite, got " + Fmt(target_tolerance));
  }
  if (!(time_budget_s > 0.0) || !std::isfinite(time_budget_s)) {
    return fail("time_budget_s must be > 0, got " + Fmt(time_budget_s));
  }
  if (!(rprop_initial_step > 0.0)) return fail("rprop_initial_step must be > 0");
  if (window < 1 || polish_window < 1) return fail("window and polish_window must be ≥ 1");
  if (coarse_factor < 1) return fail("coarse_factor must be ≥ 1, got " + std::to_string(coarse_factor));
  return true;
}

PlanningProblem MakeHandleTargetProblem(std::shared_ptr<const models::Scenario> scenario) {
  FG_DEMAND(scenario != nullptr);
  const models::KinematicModel& m = scenario->model;
  models::KinematicState state(m);
  state.Update(scenario->q_start);
  const Eigen::Isometry3d& X_WO = state.X_WB(scenario->object);
  // The scenario's reference grasp: the hand task's point (the grasp centre ahead of the palm)
  // there, the grasp axis along its axis (for the basket: on the top bar's centre, along the
  // bar). The hand's roll about the axis is left to the optimizer.
  const Eigen::Vector3d approach_W = scenario->reference_grasp.approach_W.normalized();
  const Eigen::Vector3d p_O = scenario->reference_grasp.p_O;
  const Eigen::Vector3d palm_y_W = scenario->reference_grasp.axis_W.normalized();
  PlanningProblem p;
  p.scenario = scenario;
  p.q_start = scenario->q_start;
  const int position = scenario->task.FindElement("hand_position");
  const int axis = scenario->task.FindElement("hand_axis");
  FG_DEMAND(position >= 0 && axis >= 0);
  // The axis's polar angles are measured in the axis element's reference frame.
  const Eigen::Matrix3d R_WF = state.X_WB(scenario->task.elements()[axis].reference).linear();
  const Eigen::Vector3d bar_F = R_WF.transpose() * palm_y_W;
  for (int i = 0; i < 3; ++i) p.target_rows.push_back(scenario->task.offset(position) + i);
  for (int i = 0; i < 2; ++i) p.target_rows.push_back(scenario->task.offset(axis) + i);
  p.target.resize(5);
  p.target.head<3>() = p_O;
  p.target[3] = std::atan2(bar_F.y(), bar_F.x());
  p.target[4] = std::atan2(bar_F.head<2>().norm(), bar_F.z());
  p.target_row_weights.resize(5);
  p.target_row_weights << 1.0, 1.0, 1.0, 0.01, 0.01;  // 0.1 rad weighs as 1 cm
  // The gaze travels toward the top bar's centre (its zero), as in the paper (§IV). All rows
  // are optimized: holding the centre of gravity's and the feet's attractors (the paper's
  // "constrained") was measured to leave the hand stuck against the basket, in collision.
  Eigen::VectorXd x(scenario->task.dim());
  scenario->task.Evaluate(state, x, nullptr);
  for (size_t i = 0; i < p.target_rows.size(); ++i) x[p.target_rows[i]] = p.target[i];
  const int gaze = scenario->task.FindElement("gaze");
  if (gaze >= 0) x.segment(scenario->task.offset(gaze), 2).setZero();
  p.x_goal = x;
  // The pregrasp: 6 cm back along the approach.
  p.x_pregrasp = x;
  p.x_pregrasp.segment<3>(scenario->task.offset(position)) -= kPregraspDistance_m * (X_WO.linear().transpose() * approach_W);
  p.optimized_rows = StandingRows(*scenario);
  return p;
}

std::vector<int> StandingRows(const models::Scenario& scenario) {
  // The feet stay planted: their attractors are held at the start (not optimized).
  const char* held[] = {"l_foot_position", "l_foot_orientation", "r_foot_position", "r_foot_orientation"};
  std::vector<int> rows;
  for (int e = 0; e < static_cast<int>(scenario.task.elements().size()); ++e) {
    const std::string& name = scenario.task.elements()[static_cast<size_t>(e)].name;
    if (std::find(std::begin(held), std::end(held), name) != std::end(held)) continue;
    for (int i = 0; i < scenario.task.elements()[static_cast<size_t>(e)].dim(); ++i) {
      rows.push_back(scenario.task.offset(e) + i);
    }
  }
  return rows;
}

namespace {

// The scenario's shared collision model if it has one (built once per scene), else one built.
std::shared_ptr<const models::CollisionModel> CollisionModelOf(const models::Scenario& scenario) {
  const bool shared = scenario.collision != nullptr &&
                      scenario.collision->num_pairs() == static_cast<int>(scenario.pairs.size()) &&
                      scenario.collision->num_bodies() == scenario.model.num_bodies();
  return shared ? scenario.collision : std::make_shared<const models::CollisionModel>(scenario.model, scenario.pairs);
}

// The first pair penetrating at `state` (the start posture) and by how much, or "".
std::string Penetration(const models::CollisionModel& collision, const models::KinematicState& state) {
  // (A query with cutoff 0 computes only what penetrates.)
  for (int i = 0; i < collision.num_pairs(); ++i) {
    const models::PairDistance d = collision.ComputeDistance(state, i, 0.0);
    if (d.distance_m < 0.0) {
      return "the start posture penetrates pair " + collision.pair(i).name + " by " + Fmt(-d.distance_m * 1000.0) +
             " mm";
    }
  }
  return "";
}

}  // namespace

std::string StartPenetration(const PlanningProblem& problem) {
  const models::Scenario& scenario = *problem.scenario;
  models::KinematicState state(scenario.model);
  state.Update(problem.q_start);
  return Penetration(*CollisionModelOf(scenario), state);
}

PlanResult Plan(const PlanningProblem& problem, const PlannerOptions& options_in,
                const CancelCallback& cancel, const ProgressCallback& progress) {
  const auto start_time = Clock::now();
  if (problem.scenario == nullptr) return Fail(PlanStatus::kInvalidInput, "the problem has no scenario");
  const models::Scenario& scenario = *problem.scenario;
  const models::KinematicModel& model = scenario.model;
  const int n = model.num_dofs();
  PlannerOptions options = options_in;
  if (options.controller.inverse_weights.size() == 0) {
    // The scenario's mobility; the coupled finger DoF are never driven by the inverse kinematics.
    options.controller.inverse_weights = scenario.inverse_weights.size() == n
                                             ? scenario.inverse_weights
                                             : Eigen::VectorXd::Ones(n);
    for (const int f : scenario.finger_dofs) options.controller.inverse_weights[f] = 0.0;
  }
  std::string why;
  if (!options.IsValid(n, &why)) return Fail(PlanStatus::kInvalidOptions, why);
  if (problem.q_start.size() != n) {
    return Fail(PlanStatus::kInvalidInput, "start configuration has " +
                                               std::to_string(problem.q_start.size()) +
                                               " entries, the robot has " + std::to_string(n) + " DoF");
  }
  if (!problem.q_start.allFinite()) {
    return Fail(PlanStatus::kInvalidInput, "start configuration has a non-finite entry");
  }
  if (problem.target_rows.size() != static_cast<size_t>(problem.target.size())) {
    return Fail(PlanStatus::kInvalidInput, "target has " + std::to_string(problem.target.size()) +
                                               " values for " + std::to_string(problem.target_rows.size()) +
                                               " task rows");
  }
  if (!problem.target.allFinite()) return Fail(PlanStatus::kInvalidInput, "the target has a non-finite value");

  try {
    const auto collision = CollisionModelOf(scenario);
    models::KinematicState state(model);
    state.Update(problem.q_start);
    // Start in collision: a penetrating pair at q_start cannot be planned out of reliably.
    if (std::string why = Penetration(*collision, state); !why.empty()) {
      return Fail(PlanStatus::kStartInCollision, std::move(why));
    }
    // Target out of reach: farther from the first joint of the effector's chain than the chain
    // can stretch, with 0.5 m for leaning and stepping of the base.
    for (const auto& e : scenario.task.elements()) {
      if (e.type != models::TaskType::kPosition || e.dim() != 3) continue;
      const int row0 = scenario.task.offset(&e - scenario.task.elements().data());
      std::vector<int> idx;
      for (int i = 0; i < 3; ++i) {
        const auto it = std::find(problem.target_rows.begin(), problem.target_rows.end(), row0 + i);
        if (it != problem.target_rows.end()) idx.push_back(static_cast<int>(it - problem.target_rows.begin()));
      }
      if (idx.size() != 3) continue;
      const Eigen::Vector3d p_W = state.X_WB(e.reference) *
                                  Eigen::Vector3d(problem.target[idx[0]], problem.target[idx[1]],
                                                  problem.target[idx[2]]);
      // The chain's joints after the floating base, root first; its reach is the sum of the
      // distances between consecutive joint origins and on to the effector point.
      std::vector<int> chain;
      for (const int s : model.body(e.effector).support) {
        const models::Body& body = model.body(s);
        if (body.joint_type != models::JointType::kPrismatic && model.dof(body.dof).limited) {
          chain.push_back(s);
        }
      }
      if (chain.empty()) continue;
      const int first = chain.front();
      const Eigen::Vector3d o = state.X_WB(first).translation();
      double reach = 0.0;
      for (size_t i = 1; i < chain.size(); ++i) {
        reach += (state.X_WB(chain[i]).translation() - state.X_WB(chain[i - 1]).translation()).norm();
      }
      reach += (state.X_WB(e.effector) * e.point_E - state.X_WB(chain.back()).translation()).norm();
      const double distance = (p_W - o).norm();
      if (distance > reach + 0.5) {
        return Fail(PlanStatus::kTargetOutOfReach,
                    "target for " + e.name + " is " + Fmt(distance) + " m from " +
                        model.body(first).joint_name + ", beyond the chain's reach of " +
                        Fmt(reach) + " m plus 0.5 m");
      }
    }

    for (const auto& extra : problem.extra_terms) {
      if (extra == nullptr) return Fail(PlanStatus::kInvalidInput, "an extra cost term is null");
    }
    auto make_terms = [&] {
      std::vector<std::unique_ptr<CostTerm>> terms;
      terms.push_back(std::make_unique<TargetCost>(scenario.task, problem.target_rows, problem.target,
                                                   problem.target_row_weights, options.weights.target));
      terms.push_back(std::make_unique<CollisionCost>(model, collision, options.weights.collision));
      terms.push_back(std::make_unique<JointLimitCost>(model, options.joint_limit_margin,
                                                       options.weights.joint_limits,
                                                       options.controller.inverse_weights));
      terms.push_back(std::make_unique<TrajectoryLengthCost>(options.weights.length));
      terms.push_back(std::make_unique<FinalVelocityCost>(options.weights.final_velocity));
      terms.push_back(std::make_unique<DetourCost>(options.weights.detour, options.controller.inverse_weights));
      for (const auto& extra : problem.extra_terms) terms.push_back(extra->Clone());
      return terms;
    };
    WholeBodyController controller(model, scenario.task, options.controller);
    Rollout rollout(model, controller, options.attractor, make_terms());
    rollout.set_cost_helper(options.cost_helper);
    // The coarse stage's rollout: the same movement at coarse_factor × dt.
    std::unique_ptr<Rollout> coarse;
    if (options.coarse_factor > 1) {
      const AttractorOptions coarse_attractor = Coarsened(options.attractor, options.coarse_factor);
      if (coarse_attractor.IsValid(nullptr) &&
          coarse_attractor.num_steps() >= std::max(kMinCoarseSteps, coarse_attractor.num_attractors)) {
        ControllerOptions coarse_controller = options.controller;
        coarse_controller.null_space_gain *= options.coarse_factor;
        coarse = std::make_unique<Rollout>(model, WholeBodyController(model, scenario.task, coarse_controller),
                                           coarse_attractor, make_terms());
        coarse->set_cost_helper(options.cost_helper);
      }
    }

    // (III-B) linear initialization from the start task state to the goal.
    const Eigen::VectorXd x_start = rollout.TaskState(problem.q_start);
    Eigen::VectorXd x_goal = problem.x_goal;
    if (x_goal.size() == 0) {
      x_goal = x_start;
      // The target rows go to the target (angles the short way round), the rest stay.
      Eigen::VectorXd target_full = x_start;
      for (size_t i = 0; i < problem.target_rows.size(); ++i) {
        target_full[problem.target_rows[i]] = problem.target[i];
      }
      x_goal = x_start + scenario.task.Difference(target_full, x_start);
    }
    if (x_goal.size() != x_start.size()) {
      return Fail(PlanStatus::kInvalidInput, "goal task state has " + std::to_string(x_goal.size()) +
                                                 " entries for a " + std::to_string(x_start.size()) + "-D task");
    }
    const int K = options.attractor.num_attractors, d = rollout.task_dim();
    std::vector<int> rows = problem.optimized_rows;
    if (rows.empty()) {
      for (int i = 0; i < d; ++i) rows.push_back(i);
    }
    for (const int r : rows) {
      if (r < 0 || r >= d) {
        return Fail(PlanStatus::kInvalidInput, "optimized row " + std::to_string(r) +
                                                   " is outside the " + std::to_string(d) + "-D task");
      }
    }
    Eigen::MatrixXd initial = LinearAttractors(x_start, x_goal, K);
    // (One attractor goes straight to the goal: no room for the pregrasp between.)
    if (problem.x_pregrasp.size() > 0 && K >= 2) {
      if (problem.x_pregrasp.size() != x_start.size() || !problem.x_pregrasp.allFinite()) {
        return Fail(PlanStatus::kInvalidInput, "pregrasp task state has " + std::to_string(problem.x_pregrasp.size()) +
                                                   " entries (or a non-finite one) for a " +
                                                   std::to_string(x_start.size()) + "-D task");
      }
      if (!(problem.pregrasp_fraction > 0.0 && problem.pregrasp_fraction < 1.0)) {
        return Fail(PlanStatus::kInvalidInput, "pregrasp_fraction must be in (0, 1)");
      }
      const Eigen::VectorXd x_pre = x_start + scenario.task.Difference(problem.x_pregrasp, x_start);
      const int k_pre = std::clamp(static_cast<int>(std::lround(problem.pregrasp_fraction * K)), 1, K - 1);
      initial.leftCols(k_pre + 1) = LinearAttractors(x_start, x_pre, k_pre);
      initial.rightCols(K - k_pre + 1) = LinearAttractors(x_pre, x_pre + scenario.task.Difference(x_goal, x_pre), K - k_pre);
    }
    if (problem.initial_attractors.size() > 0) {
      if (problem.initial_attractors.rows() != d || problem.initial_attractors.cols() != K ||
          !problem.initial_attractors.allFinite()) {
        return Fail(PlanStatus::kInvalidInput,
                    "initial attractors are " + std::to_string(problem.initial_attractors.rows()) + " × " +
                        std::to_string(problem.initial_attractors.cols()) + " (or not finite), expected " +
                        std::to_string(d) + " × " + std::to_string(K));
      }
      initial.rightCols(K) = problem.initial_attractors;
    }
    // The polish after a coarse stage starts near the optimum, where the first-order gradient
    // was measured to converge alike (PlannerOptions::polish_gradient).
    Objective fine{&rollout, &problem.q_start, initial, coarse ? options.polish_gradient : options.gradient, rows};
    Objective rough{coarse ? coarse.get() : &rollout, &problem.q_start, initial, options.gradient, rows};
    Objective* objective = coarse ? &rough : &fine;

    PlanResult result;
    result.dt_s = options.attractor.dt_s;
    result.task_layout = scenario.task.ComponentNames();
    for (const auto& term : rollout.terms()) result.term_names.push_back(term->name());

    const Eigen::VectorXd row_weights = problem.target_row_weights.size() == problem.target.size()
                                            ? problem.target_row_weights
                                            : Eigen::VectorXd::Ones(problem.target.size());
    auto target_error = [&](const Rollout& r) {
      const auto* target = static_cast<const TargetCost*>(r.terms()[0].get());
      return std::sqrt((target->residual().array().square() * row_weights.array()).sum());
    };
    // The record describes the motion of the objective's last rollout, the iteration's.
    auto record = [&](int iteration, double c) {
      const Rollout& r = *objective->rollout;
      IterationRecord rec;
      rec.iteration = iteration;
      rec.total = c;
      rec.terms = r.term_values();
      rec.coarse = objective == &rough;
      rec.min_clearance_m = static_cast<const CollisionCost*>(r.terms()[1].get())->min_distance();
      rec.target_error = target_error(r);
      rec.limit_excess = LimitExcess(model, r.q_trajectory(), nullptr);
      rec.feasible = rec.min_clearance_m >= 0.0 && rec.target_error < options.target_tolerance &&
                     rec.limit_excess <= kLimitSlack;
      rec.time_ms = Ms(Clock::now() - start_time);
      result.history.push_back(rec);
      if (progress) progress(rec);
    };

    const auto deadline = start_time + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options.time_budget_s));
    Descent descent(options.optimizer, options.rprop_initial_step, objective->Variables());
    descent.Start(*objective);
    Eigen::VectorXd best = descent.v;
    double best_cost = descent.cost;
    size_t stage_start = 0;  // the current stage's first record
    record(0, descent.cost);
    PlanStatus stop = PlanStatus::kNotConverged;
    bool converged = false;
    // Ends the coarse stage: the fine rollout continues from the coarse stage's best.
    auto refine = [&] {
      objective = &fine;
      descent.v = best;
      descent.Start(fine);
      best_cost = descent.cost;
      stage_start = result.history.size();
    };
    int iteration = 0;
    for (iteration = 1; iteration <= options.max_iterations; ++iteration) {
      if (cancel && cancel()) {
        stop = PlanStatus::kCancelled;
        break;
      }
      if (Clock::now() >= deadline) {
        stop = PlanStatus::kTimeout;
        break;
      }
      // The last iteration allowed needs no gradient after it, unless a coarse stage's end
      // starts the fine stage from it (a fine stage starts with its own).
      const bool descended = descent.Iterate(*objective, iteration < options.max_iterations, deadline);
      if (descended && descent.cost < best_cost) {
        best_cost = descent.cost;
        best = descent.v;
      }
      if (!descended && Clock::now() >= deadline) {  // the line search was cut short: not a minimum
        stop = PlanStatus::kTimeout;
        break;
      }
      if (!descended) {
        // No descent along the direction: a local minimum of this stage.
        if (objective == &rough) {  // the fine stage starts here, with this iteration's record
          refine();
          record(iteration, descent.cost);
          continue;
        }
        converged = true;
        objective->Value(best, false);
        break;
      }
      record(iteration, descent.cost);
      // A stage has converged when its best cost fell by less than the tolerance over its
      // window of iterations; the coarse stage also ends after half the iterations.
      const size_t window = static_cast<size_t>(
          objective == &fine && coarse ? options.polish_window : options.window);
      const size_t h = result.history.size();
      bool stage_done = false;
      if (h > stage_start + window + 1) {
        double old_best = std::numeric_limits<double>::infinity();
        for (size_t i = stage_start; i + window < h; ++i) old_best = std::min(old_best, result.history[i].total);
        stage_done = old_best - best_cost <= std::max(options.tolerance * std::abs(old_best),
                                                      options.absolute_tolerance);
      }
      if (objective == &rough && (stage_done || 2 * iteration >= options.max_iterations)) {
        if (Clock::now() >= deadline) {  // no time for the fine stage: the coarse best, rolled out fine
          stop = PlanStatus::kTimeout;
          break;
        }
        refine();
      } else if (stage_done) {
        converged = true;
        break;
      }
    }
    result.iterations = result.history.back().iteration;  // the iterations completed
    for (const IterationRecord& rec : result.history) {
      if (rec.coarse) result.coarse_iterations = rec.iteration;
    }
    // The motion of the best attractors with every pair's distance, for the true clearance:
    // the fine rollout holds it if its last pass was at the best (the iterations' usual end),
    // and only the collision term looks again; otherwise it is rolled out once more.
    auto* collision_term = static_cast<CollisionCost*>(rollout.terms()[1].get());
    collision_term->set_exact_clearance(true);
    const bool holds_best = fine.last_v.size() == best.size() && fine.last_v == best;
    const double cost = holds_best ? rollout.RescanStepCosts(1) : fine.Value(best, false);
    result.cost = cost;
    result.term_values = rollout.term_values();
    result.attractors = fine.attractors.rightCols(K);
    result.q_trajectory = rollout.q_trajectory();
    result.min_clearance_m = collision_term->min_distance();
    result.min_clearance_pair = collision_term->min_pair();
    result.target_error = target_error(rollout);
    result.target_residual = static_cast<const TargetCost*>(rollout.terms()[0].get())->residual();
    result.forward_ms = fine.forward_ms / std::max(1, fine.forwards);
    result.backward_ms = fine.backward_ms / std::max(1, fine.backwards);
    result.forward_passes = fine.forwards;
    result.cost_helper_passes = fine.helper_passes + rough.helper_passes;
    result.backward_passes = fine.backwards;
    if (coarse) {
      result.coarse_forward_ms = rough.forward_ms / std::max(1, rough.forwards);
      result.coarse_backward_ms = rough.backward_ms / std::max(1, rough.backwards);
      result.coarse_forward_passes = rough.forwards;
      result.coarse_backward_passes = rough.backwards;
    }
    // Joint limits along the motion.
    int worst = -1;
    const double worst_limit = LimitExcess(model, result.q_trajectory, &worst);
    const std::string worst_dof = worst >= 0 ? model.dof(worst).name : "";
    const bool reached = result.target_error < options.target_tolerance;
    const bool free = result.min_clearance_m >= 0.0;
    // (A problem without target rows, e.g. a task map's, has no target error to name.)
    std::string summary = "cost " + Fmt(cost, 4) + " after " + std::to_string(result.iterations) + " iterations; " +
                          (problem.target_rows.empty() ? std::string()
                                                       : "target error " + Fmt(result.target_error * 1000.0) + " mm; ") +
                          "minimum clearance " + Fmt(result.min_clearance_m * 1000.0) + " mm (" +
                          result.min_clearance_pair + ")";
    if (worst_limit > kLimitSlack) summary += "; joint " + worst_dof + " exceeds its limit by " + Fmt(worst_limit) + " rad";
    if (stop == PlanStatus::kCancelled || stop == PlanStatus::kTimeout) {
      result.status = stop;
      result.message = std::string(stop == PlanStatus::kTimeout ? "time budget reached, best so far: "
                                                                 : "cancelled, best so far: ") + summary;
    } else if (!free) {
      result.status = PlanStatus::kInCollision;
      result.message = "the motion still penetrates: " + summary;
    } else if (!reached) {
      result.status = PlanStatus::kTargetNotReached;
      result.message = "the motion misses the target: " + summary;
    } else if (worst_limit > kLimitSlack) {
      result.status = PlanStatus::kNotConverged;
      result.message = summary;
    } else {
      result.status = PlanStatus::kSuccess;
      result.message = std::string(converged ? "converged: " : "iteration limit: ") + summary;
    }
    result.plan_time_ms = Ms(Clock::now() - start_time);
    return result;
  } catch (const InputError& e) {
    return Fail(PlanStatus::kInvalidInput, e.what());
  }
}

}  // namespace fg::planning
