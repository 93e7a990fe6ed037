#include "fg/planning/grasp_planner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <system_error>
#include <thread>
#include <vector>

#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "parallel_for.h"

namespace fg::planning {
namespace {

// Adds the time from its construction to its destruction to a total (atomically: the motions
// of plan_all_clusters are optimized on several threads).
class StageTimer {
 public:
  explicit StageTimer(std::atomic<int64_t>* total_ns) : total_ns_(total_ns), start_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    *total_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start_).count();
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  std::atomic<int64_t>* total_ns_;
  std::chrono::steady_clock::time_point start_;
};

// Checks f(order[0]), f(order[1]), … on up to `threads` threads (0: every core) ahead of the
// caller, who takes the results with Get in any order: Get(i) waits for f(i) (computing it
// itself if i is not in the order). Stop (and the destructor) starts no more checks and waits
// for those under way.
class AheadChecks {
 public:
  AheadChecks(std::vector<int> order, int threads, std::function<bool(int)> f)
      : order_(std::move(order)), f_(std::move(f)), slots_(order_.size()) {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int count = std::min(static_cast<int>(order_.size()), threads > 0 ? threads : cores);
    try {
      for (int t = 0; t < count; ++t) workers_.emplace_back([this] { Work(); });
    } catch (const std::system_error&) {  // no thread to be had: those started do the work, or Get does
    }
  }
  ~AheadChecks() { Stop(); }
  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    for (std::thread& t : workers_) t.join();
    workers_.clear();
  }
  AheadChecks(const AheadChecks&) = delete;
  AheadChecks& operator=(const AheadChecks&) = delete;

  // f(i); what f(i) threw is rethrown here (and only for i).
  bool Get(int i) {
    const auto at = std::find(order_.begin(), order_.end(), i);
    if (at == order_.end()) return f_(i);
    Slot& slot = slots_[static_cast<size_t>(at - order_.begin())];
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] {
      return slot.state == Slot::kDone || slot.state == Slot::kFailed || workers_.empty() ||
             (stop_ && slot.state == Slot::kOpen);
    });
    if (slot.state == Slot::kFailed) std::rethrow_exception(slot.failure);
    if (slot.state != Slot::kDone) {  // not taken by a thread before they stopped
      lock.unlock();
      return f_(i);
    }
    return slot.result;
  }

 private:
  struct Slot {
    enum State { kOpen, kTaken, kDone, kFailed };
    State state = kOpen;
    bool result = false;
    std::exception_ptr failure;
  };
  void Work() {
    for (;;) {
      size_t k = 0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stop_ || next_ >= order_.size()) return;
        k = next_++;
        slots_[k].state = Slot::kTaken;
      }
      bool ok = false;
      std::exception_ptr failure;
      try {
        ok = f_(order_[k]);
      } catch (...) {
        failure = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        slots_[k].result = ok;
        slots_[k].failure = failure;
        slots_[k].state = failure ? Slot::kFailed : Slot::kDone;
      }
      done_.notify_all();
    }
  }

  const std::vector<int> order_;
  const std::function<bool(int)> f_;
  std::vector<Slot> slots_;
  std::mutex mutex_;
  std::condition_variable done_;
  size_t next_ = 0;
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

double Milliseconds(const std::atomic<int64_t>& ns) { return static_cast<double>(ns.load()) * 1e-6; }

std::string Fmt(double v, int digits = 3) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, v);
  return buffer;
}

Eigen::VectorXd DefaultMetric() { return (Eigen::VectorXd(5) << 1.0, 1.0, 1.0, 0.01, 0.01).finished(); }

using internal::ParallelFor;

// The scenario's hand task: the position of the hand relative to the object (3 rows) and its
// grasp axis as polar angles (2 rows), with what is needed to map a grasp into them.
struct HandTask {
  std::vector<int> rows;  // 5
  Eigen::Vector3d point_H = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_H = Eigen::Vector3d::UnitY();
  Eigen::Matrix3d R_FO = Eigen::Matrix3d::Identity();  // object → axis frame
};

HandTask FindHandTask(const models::Scenario& s) {
  HandTask h;
  int position = -1, axis = -1;
  for (size_t i = 0; i < s.task.elements().size(); ++i) {
    const models::TaskElement& e = s.task.elements()[i];
    if (e.effector != s.hand) continue;
    if (e.type == models::TaskType::kPosition && e.reference == s.object && e.dim() == 3 && position < 0) {
      position = static_cast<int>(i);
    }
    if (e.type == models::TaskType::kAxisPolar && axis < 0) axis = static_cast<int>(i);
  }
  FG_THROW_UNLESS(position >= 0, "scenario ", s.name, " has no task element for the position of its hand (",
                  s.model.body(s.hand).name, ") relative to its object (", s.model.body(s.object).name, ")");
  FG_THROW_UNLESS(axis >= 0, "scenario ", s.name, " has no grasp-axis (polar) task element for its hand");
  for (int i = 0; i < 3; ++i) h.rows.push_back(s.task.offset(position) + i);
  for (int i = 0; i < 2; ++i) h.rows.push_back(s.task.offset(axis) + i);
  const models::TaskElement& pe = s.task.elements()[position];
  const models::TaskElement& ae = s.task.elements()[axis];
  h.point_H = pe.point_E;
  h.axis_H = ae.axis_E.normalized();
  models::KinematicState state(s.model);
  state.Update(s.q_start);
  h.R_FO = state.X_WB(ae.reference).linear().transpose() * state.X_WB(s.object).linear();
  return h;
}

// The hand task's value at a grasp of the map.
Eigen::Matrix<double, 5, 1> GraspFeature(const HandTask& h, const TaskMapSample& sample) {
  const Eigen::Isometry3d X_OH = sample.X_OH();
  const Eigen::Vector3d a_F = h.R_FO * (X_OH.linear() * h.axis_H);
  Eigen::Matrix<double, 5, 1> f;
  f.head<3>() = X_OH * h.point_H;
  f[3] = std::atan2(a_F.y(), a_F.x());
  f[4] = std::atan2(a_F.head<2>().norm(), a_F.z());
  return f;
}

Eigen::VectorXd FinalTaskState(const models::Scenario& s, const Eigen::VectorXd& q) {
  models::KinematicState state(s.model);
  state.Update(q);
  Eigen::VectorXd x(s.task.dim());
  s.task.Evaluate(state, x, nullptr);
  return x;
}

PlanResult Failed(PlanStatus status, std::string message) {
  PlanResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

// A roll repair (TaskMapPlanOptions::roll_repair_weight): the turn about the grasp axis the
// final palm pose was pulled to (NaN: none) and how far the repaired motion ended from it.
struct RollRepair {
  double turn_rad = std::numeric_limits<double>::quiet_NaN();
  double miss_m = 0.0, miss_rad = 0.0;
};

}  // namespace

std::shared_ptr<const std::vector<char>> GraspCheckCache::Find(const std::shared_ptr<const TaskMap>& map,
                                                                double roll) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Entry& e : entries_) {
    if (e.roll == roll && e.map.lock() == map) return e.flags;
  }
  return nullptr;
}

void GraspCheckCache::Store(const std::shared_ptr<const TaskMap>& map, double roll,
                            std::shared_ptr<const std::vector<char>> flags) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(), [](const Entry& e) { return e.map.expired(); }),
                 entries_.end());
  entries_.push_back({map, roll, std::move(flags)});
}

bool TaskMapPlanOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(proximity_weight >= 0.0) || !std::isfinite(proximity_weight)) return fail("proximity_weight must be ≥ 0");
  if (!(quality_weight >= 0.0) || !std::isfinite(quality_weight)) return fail("quality_weight must be ≥ 0");
  if (!(kernel_width > 0.0) || !std::isfinite(kernel_width)) return fail("kernel_width must be > 0");
  if (!(orientation_weight >= 0.0) || !std::isfinite(orientation_weight)) return fail("orientation_weight must be ≥ 0");
  if (metric.size() != 0 && metric.size() != 5) return fail("metric must have 5 entries (or none)");
  if (metric.size() == 5 && !(metric.array() > 0.0).all()) return fail("metric entries must be > 0");
  if (!(manifold_tolerance > 0.0)) return fail("manifold_tolerance must be > 0");
  if (!(min_grasp_epsilon >= 0.0) || !std::isfinite(min_grasp_epsilon)) return fail("min_grasp_epsilon must be ≥ 0");
  if (!(repair_below_epsilon >= 0.0) || !std::isfinite(repair_below_epsilon)) return fail("repair_below_epsilon must be ≥ 0");
  if (!(roll_repair_weight >= 0.0) || !std::isfinite(roll_repair_weight)) return fail("roll_repair_weight must be ≥ 0");
  if (!(roll_repair_step_rad > 0.0 && roll_repair_step_rad < 3.2)) return fail("roll_repair_step_rad must be in (0, π]");
  if (!(roll_robustness_rad >= 0.0 && roll_robustness_rad < 3.2)) return fail("roll_robustness_rad must be in [0, π]");
  if (min_closure_samples < 1) return fail("min_closure_samples must be ≥ 1");
  if (comfort_candidates < 1) return fail("comfort_candidates must be ≥ 1");
  if (!(max_goal_penetration_m >= 0.0)) return fail("max_goal_penetration_m must be ≥ 0");
  if (threads < 0) return fail("threads must be ≥ 0");
  if (max_fallbacks < 0) return fail("max_fallbacks must be ≥ 0");
  return ik.IsValid(why);
}

ScenarioTaskMap MakeScenarioTaskMap(const models::Scenario& scenario, const TaskMap& map,
                                    const Eigen::VectorXd& metric, bool closure_only) {
  const HandTask h = FindHandTask(scenario);
  ScenarioTaskMap out;
  out.features.rows = h.rows;
  out.features.metric = metric.size() == 5 ? metric : DefaultMetric();
  std::vector<Eigen::Matrix<double, 5, 1>> columns;
  std::vector<double> quality;
  auto add = [&](const Eigen::Matrix<double, 5, 1>& f, int i) {
    columns.push_back(f);
    quality.push_back(map.samples()[i].quality);
    out.source.push_back(i);
  };
  for (int i = 0; i < map.num_samples(); ++i) {
    if (closure_only && !(map.samples()[i].quality < 0.0)) continue;
    add(GraspFeature(h, map.samples()[i]), i);
  }
  // Azimuths near the ±π cut, repeated on the other side.
  const size_t original = columns.size();
  for (size_t c = 0; c < original; ++c) {
    Eigen::Matrix<double, 5, 1> f = columns[c];
    if (std::abs(f[3]) <= M_PI / 2) continue;
    f[3] -= std::copysign(2.0 * M_PI, f[3]);
    add(f, out.source[c]);
  }
  FG_THROW_UNLESS(!columns.empty(), "the task map of \"", map.object_signature(), "\" has no ",
                  closure_only ? "force-closure " : "", "sample");
  out.features.samples.resize(5, static_cast<Eigen::Index>(columns.size()));
  out.features.quality.resize(static_cast<Eigen::Index>(columns.size()));
  for (size_t c = 0; c < columns.size(); ++c) {
    out.features.samples.col(static_cast<Eigen::Index>(c)) = columns[c];
    out.features.quality[static_cast<Eigen::Index>(c)] = quality[c];
  }
  return out;
}

PlanningProblem MakeTaskMapProblem(std::shared_ptr<const models::Scenario> scenario) {
  PlanningProblem p = MakeHandleTargetProblem(std::move(scenario));
  p.target_rows.clear();
  p.target.resize(0);
  p.target_row_weights.resize(0);
  return p;
}

namespace {

GraspPlanResult PlanGraspOnce(const PlanningProblem& problem, std::shared_ptr<const TaskMap> map,
                              const TaskMapPlanOptions& map_options, const PlannerOptions& options,
                              const CancelCallback& cancel, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  auto ms_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  };
  GraspPlanResult out;
  std::string why;
  if (problem.scenario == nullptr) {
    out.plan = Failed(PlanStatus::kInvalidInput, "the problem has no scenario");
    return out;
  }
  if (map == nullptr) {
    out.plan = Failed(PlanStatus::kInvalidInput, "no task map given");
    return out;
  }
  if (!map_options.IsValid(&why)) {
    out.plan = Failed(PlanStatus::kInvalidOptions, "task-map options: " + why);
    return out;
  }
  const models::Scenario& scenario = *problem.scenario;
  // One budget for the whole request: each motion gets what is left of it (a fallback or a
  // repair got the whole budget again), and no repair or fallback starts once it is spent.
  const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(options.time_budget_s));
  auto out_of_time = [&] { return std::chrono::steady_clock::now() >= deadline; };
  bool budget_cut = false;  // a repair or fallback was left out for the budget
  auto with_rest_of_budget = [&] {
    PlannerOptions o = options;
    if (map_options.threads == 1) o.cost_helper = CostHelperUse::kNever;  // one thread: one core
    o.time_budget_s = std::max(1e-3, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
    return o;
  };
  // A start in collision is that, not an unreachable grasp (the comfort IK would say so first).
  if (problem.q_start.size() == scenario.model.num_dofs() && problem.q_start.allFinite()) {
    if (std::string penetrates = StartPenetration(problem); !penetrates.empty()) {
      out.plan = Failed(PlanStatus::kStartInCollision, penetrates);
      return out;
    }
  }
  try {
    const Eigen::VectorXd metric = map_options.metric.size() == 5 ? map_options.metric : DefaultMetric();
    int closures = 0;
    for (const TaskMapSample& s : map->samples()) closures += s.quality < 0.0 ? 1 : 0;
    const bool closure_only = map_options.proximity_to_closure_only && closures >= map_options.min_closure_samples;
    const HandTask hand = FindHandTask(scenario);
    const ScenarioTaskMap proximity_map = MakeScenarioTaskMap(scenario, *map, metric, closure_only);
    const ScenarioTaskMap quality_map = MakeScenarioTaskMap(scenario, *map, metric, false);
    auto proximity_index = std::make_shared<const TaskMapIndex>(proximity_map.features);
    // The palm's world orientation at each proximity column's grasp (the object is fixed).
    auto R_WS = std::make_shared<std::vector<Eigen::Matrix3d>>();
    {
      models::KinematicState start(scenario.model);
      start.Update(problem.q_start);
      const Eigen::Matrix3d R_WO = start.X_WB(scenario.object).linear();
      for (const int i : proximity_map.source) {
        R_WS->push_back(R_WO * map->samples()[static_cast<size_t>(i)].q_OH.toRotationMatrix());
      }
    }
    auto quality_index = std::make_shared<const TaskMapIndex>(quality_map.features);

    // The final grasp's check: the object's shapes in its frame O (its body and those fixed
    // below it, at the start posture).
    std::unique_ptr<GraspEvaluator> evaluator;
    if (map_options.verify_grasp) {
      models::KinematicState at_start(scenario.model);
      at_start.Update(problem.q_start);
      const std::vector<GraspEvaluator::Part> parts = GraspEvaluator::ObjectParts(at_start, scenario.object);
      bool any = false;
      for (const GraspEvaluator::Part& part : parts) any |= !part.shapes.empty();
      if (any) {
        try {
          const HandSpec hand = map_options.hand ? *map_options.hand : ScenarioHandSpec(scenario);
          evaluator = std::make_unique<GraspEvaluator>(hand, parts, map_options.grasp_check);
        } catch (const InputError&) {
          evaluator.reset();  // e.g. an object of meshes only, without a volume: not checked
        }
      }
    }
    std::atomic<int64_t> optimize_ns{0}, check_ns{0};
    // The palm frame in the object frame at posture q.
    auto palm_in_object = [&](const Eigen::VectorXd& q) {
      models::KinematicState at(scenario.model);
      at.Update(q);
      return Eigen::Isometry3d(at.X_WB(scenario.object).inverse() * at.X_WB(scenario.hand));
    };
    auto check_grasp = [&](const Eigen::VectorXd& q_final) {
      FinalGrasp g;
      if (!evaluator) return g;
      const StageTimer timer(&check_ns);
      GraspSample grasp;
      const std::string why = evaluator->Evaluate(palm_in_object(q_final), &grasp);
      g.checked = true;
      if (!why.empty()) {
        g.message = why;
        return g;
      }
      g.force_closure = grasp.quality.force_closure();
      g.quality = grasp.quality.force_closure() ? -grasp.quality.epsilon : 0.0;
      g.holds = g.force_closure && grasp.quality.epsilon >= map_options.min_grasp_epsilon;
      g.contacts = static_cast<int>(grasp.contacts.size());
      g.message = std::to_string(g.contacts) + " contacts, " +
                  (g.force_closure ? "force closure, ε " + Fmt(grasp.quality.epsilon)
                                   : std::string("no force closure (") + ToString(grasp.quality.status) + ")");
      if (g.force_closure && !g.holds) g.message += " (below the ε " + Fmt(map_options.min_grasp_epsilon) + " a grasp must hold by)";
      return g;
    };
    // Whether the hand at posture q touches the object with palm and fingers when it closes
    // (any grasp, force closure or not): the check without its scoring.
    auto touches = [&](const Eigen::VectorXd& q) {
      const StageTimer timer(&check_ns);
      GraspSample grasp;
      return evaluator->Contacts(palm_in_object(q), &grasp).empty() && !grasp.contacts.empty();
    };
    // Whether a map grasp holds however the free roll of the 5-D hand task turns it: force
    // closure (by the evaluator) at the sampled roll and turned by ± roll_robustness_rad about
    // the grasp axis through the grasp centre (the paper's Fig. 4, force closure over a hand
    // rotation, made a test).
    // (At the sampled roll it was scored force closure when sampled; the final check verifies
    // the grasp actually reached.)
    auto roll_robust = [&](const TaskMapSample& sample) {
      for (const double roll : {map_options.roll_robustness_rad, -map_options.roll_robustness_rad}) {
        const Eigen::Isometry3d X_OP = sample.X_OH() * Eigen::Translation3d(hand.point_H) *
                                       Eigen::AngleAxisd(roll, hand.axis_H) * Eigen::Translation3d(-hand.point_H);
        GraspSample grasp;
        if (!evaluator->Evaluate(X_OP, &grasp).empty() || !grasp.quality.force_closure()) return false;
      }
      return true;
    };
    const bool check_roll = evaluator != nullptr && map_options.roll_robustness_rad > 0.0;
    // (III-B) end-state comfort of every cluster: the IK to a few of its grasps — the medoid and
    // the best-quality ones (those that are force closure first; with the roll check, those
    // that hold at any roll, if the cluster has such) — the most comfortable reachable one
    // stands for the cluster.
    PlanningProblem ik_problem = problem;
    ik_problem.target_rows = hand.rows;
    ik_problem.target = Eigen::VectorXd::Zero(5);
    ik_problem.target_row_weights = metric;
    std::vector<GoalCandidate> candidates;
    std::vector<int> candidate_cluster, candidate_sample;
    out.clusters.resize(static_cast<size_t>(map->num_clusters()));
    // Each cluster's members, best quality first.
    std::vector<std::vector<int>> members(static_cast<size_t>(map->num_clusters()));
    for (int i = 0; i < map->num_samples(); ++i) {
      const int c = map->samples()[static_cast<size_t>(i)].cluster;
      if (c >= 0 && c < map->num_clusters()) members[static_cast<size_t>(c)].push_back(i);
    }
    for (auto& m : members) {
      std::stable_sort(m.begin(), m.end(), [&](int a, int b) {
        return map->samples()[static_cast<size_t>(a)].quality < map->samples()[static_cast<size_t>(b)].quality;
      });
    }
    // The roll check of each cluster's best force-closure members (up to twice the candidates
    // wanted), on every core: the same flags whatever the order.
    // The map's own roll checks where the builder made them as this check would (the same
    // members, angle, axis, point and pads), else the cache's.
    std::shared_ptr<const std::vector<char>> cached;
    const TaskMapRollCheck& stored = map->parameters().roll_check;
    if (check_roll && stored.roll_rad == map_options.roll_robustness_rad &&
        stored.torsional_friction_m == map_options.grasp_check.quality.torsional_friction_m &&
        (stored.point_H - hand.point_H).norm() < 1e-9 && (stored.axis_H - hand.axis_H).norm() < 1e-9) {
      auto flags = std::make_shared<std::vector<char>>(static_cast<size_t>(map->num_samples()), 0);
      for (int i = 0; i < map->num_samples(); ++i) {
        (*flags)[static_cast<size_t>(i)] = map->samples()[static_cast<size_t>(i)].holds_at_roll == 1;
      }
      cached = std::move(flags);
      out.roll_checks_from_map = true;
    }
    if (check_roll && !cached && map_options.check_cache) {
      cached = map_options.check_cache->Find(map, map_options.roll_robustness_rad);
    }
    std::vector<char> robust_flag = cached ? *cached : std::vector<char>(static_cast<size_t>(map->num_samples()), 0);
    if (check_roll && !cached) {
      const auto roll_start = std::chrono::steady_clock::now();
      std::vector<int> todo;
      for (const auto& m : members) {
        int taken = 0;
        for (const int i : m) {
          if (taken >= 2 * map_options.comfort_candidates) break;
          if (map->samples()[static_cast<size_t>(i)].quality < 0.0) {
            todo.push_back(i);
            ++taken;
          }
        }
      }
      ParallelFor(todo.size(), map_options.threads, [&](size_t k) {
        robust_flag[static_cast<size_t>(todo[k])] = roll_robust(map->samples()[static_cast<size_t>(todo[k])]);
      });
      if (map_options.check_cache) {
        map_options.check_cache->Store(map, map_options.roll_robustness_rad,
                                       std::make_shared<const std::vector<char>>(robust_flag));
      }
      out.roll_check_ms = ms_since(roll_start);
    }
    for (int c = 0; c < map->num_clusters(); ++c) {
      out.clusters[static_cast<size_t>(c)].cluster = c;
      const std::vector<int>& in_cluster = members[static_cast<size_t>(c)];
      std::vector<int> picks = {map->clusters()[static_cast<size_t>(c)].medoid_sample};
      // With the roll check: the members that hold at any roll first (in place of the medoid),
      // then the quality order fills up the candidates.
      std::vector<int> robust;
      for (const int i : in_cluster) {
        if (robust_flag[static_cast<size_t>(i)] && static_cast<int>(robust.size()) < map_options.comfort_candidates) {
          robust.push_back(i);
        }
      }
      if (!robust.empty()) picks = robust;
      for (const int i : in_cluster) {
        if (static_cast<int>(picks.size()) >= map_options.comfort_candidates) break;
        if (std::find(picks.begin(), picks.end(), i) == picks.end()) picks.push_back(i);
      }
      for (const int i : picks) {
        if (i < 0) continue;
        GoalCandidate candidate;
        candidate.name = "cluster " + std::to_string(c) + " grasp " + std::to_string(i);
        candidate.target = GraspFeature(hand, map->samples()[static_cast<size_t>(i)]);
        candidates.push_back(candidate);
        candidate_cluster.push_back(c);
        candidate_sample.push_back(i);
      }
    }
    const auto comfort_start = std::chrono::steady_clock::now();
    IkOptions ik = map_options.ik;
    ik.threads = map_options.threads;
    std::vector<ComfortResult> comfort = EvaluateEndStateComfort(ik_problem, candidates, options, ik);
    out.comfort_ms = ms_since(comfort_start);
    // A goal posture that penetrates beyond the grasp's own contact (e.g. the forearm through
    // the object) is not a reachable grasp.
    for (ComfortResult& r : comfort) {
      if (r.reachable && r.min_clearance_m < -map_options.max_goal_penetration_m) {
        r.reachable = false;
        r.why = "the goal posture penetrates " + r.min_clearance_pair + " by " +
                Fmt(-r.min_clearance_m * 1000.0) + " mm";
      }
    }
    for (size_t i = 0; i < comfort.size(); ++i) {
      ClusterOutcome& co = out.clusters[static_cast<size_t>(candidate_cluster[i])];
      const bool better = co.representative < 0 ||
                          (comfort[i].reachable && (!co.comfort.reachable || comfort[i].comfort < co.comfort.comfort)) ||
                          (!comfort[i].reachable && !co.comfort.reachable && comfort[i].residual < co.comfort.residual);
      if (better) {
        co.comfort = comfort[i];
        co.representative = candidate_sample[i];
      }
    }
    int best = -1;
    for (const ClusterOutcome& co : out.clusters) {
      if (co.comfort.reachable && (best < 0 || co.comfort.comfort < out.clusters[static_cast<size_t>(best)].comfort.comfort)) {
        best = co.cluster;
      }
    }
    if (best < 0) {
      std::string list;
      for (const ClusterOutcome& co : out.clusters) {
        list += (list.empty() ? "" : "; ") + std::string("cluster ") + std::to_string(co.cluster) + ": " + co.comfort.why;
      }
      out.plan = Failed(PlanStatus::kTargetOutOfReach,
                        map->num_clusters() == 0 ? "the task map has no cluster"
                                                 : "no cluster of the task map is reachable (" + list + ")");
      return out;
    }
    out.comfort_cluster = best;

    // The optimization from one cluster's goal, the map as the target.
    const Eigen::VectorXd x_base =
        problem.x_goal.size() == scenario.task.dim() ? problem.x_goal : FinalTaskState(scenario, problem.q_start);
    // The optimization from one map grasp's goal (a comfort candidate), the map as the target.
    std::atomic<int> motions_planned{0};
    auto problem_from = [&](int sample) {
      PlanningProblem p = problem;
      p.target_rows.clear();
      p.target.resize(0);
      p.target_row_weights.resize(0);
      p.x_goal = x_base;
      const TaskMapSample& grasp = map->samples()[static_cast<size_t>(sample)];
      const Eigen::Matrix<double, 5, 1> goal = GraspFeature(hand, grasp);
      for (int r = 0; r < 5; ++r) p.x_goal[hand.rows[static_cast<size_t>(r)]] = goal[r];
      // The pregrasp: the grasp backed off along its approach axis (the palm's +z).
      const Eigen::Vector3d approach_O = grasp.X_OH().linear().col(2);
      p.x_pregrasp = p.x_goal;
      for (int r = 0; r < 3; ++r) p.x_pregrasp[hand.rows[static_cast<size_t>(r)]] -= kPregraspDistance_m * approach_O[r];
      p.extra_terms.push_back(std::make_shared<const TaskMapProximityCost>(proximity_index, map_options.proximity_weight));
      p.extra_terms.push_back(
          std::make_shared<const TaskMapQualityCost>(quality_index, map_options.kernel_width, map_options.quality_weight));
      if (map_options.orientation_weight > 0.0) {
        p.extra_terms.push_back(std::make_shared<const TaskMapOrientationCost>(
            proximity_index, R_WS, scenario.hand, map_options.orientation_weight));
      }
      return p;
    };
    auto plan_from = [&](int sample, const ProgressCallback& cb) {
      ++motions_planned;  // plan_all_clusters plans on several threads
      const StageTimer timer(&optimize_ns);
      return Plan(problem_from(sample), with_rest_of_budget(), cancel, cb);
    };
    // The roll repair (TaskMapPlanOptions::roll_repair_weight): the turn about the grasp axis
    // at which the motion's final palm pose holds with a step's margin to either side (or
    // half a step's), then the motion again from its own attractors, its hand pulled to that
    // turn. Empty if no turn holds so (or the repair is off).
    auto repair_roll = [&](const PlanResult& failed, int sample, const ProgressCallback& cb,
                           RollRepair* repair) -> std::optional<PlanResult> {
      if (!evaluator || map_options.roll_repair_weight <= 0.0 || failed.q_trajectory.cols() == 0 ||
          failed.attractors.cols() == 0) {
        return std::nullopt;
      }
      if (out_of_time() || (cancel && cancel())) {
        budget_cut = budget_cut || out_of_time();
        return std::nullopt;
      }
      models::KinematicState at(scenario.model);
      at.Update(failed.q_trajectory.col(failed.q_trajectory.cols() - 1));
      const Eigen::Isometry3d& X_WO = at.X_WB(scenario.object);
      const Eigen::Isometry3d X_OP = X_WO.inverse() * at.X_WB(scenario.hand);
      auto turn = [&](double roll) {
        return X_OP * Eigen::Translation3d(hand.point_H) * Eigen::AngleAxisd(roll, hand.axis_H) *
               Eigen::Translation3d(-hand.point_H);
      };
      const double step = map_options.roll_repair_step_rad;
      const int steps = std::max(1, static_cast<int>(std::floor(map_options.roll_robustness_rad / step + 1e-9)));
      std::map<int, bool> holds;  // by multiple of the step; 0, the failed pose, does not
      holds[0] = false;
      auto check_turn = [&](int i) {
        GraspSample grasp;
        return evaluator->Evaluate(turn(i * step), &grasp).empty() && grasp.quality.force_closure() &&
               grasp.quality.epsilon >= std::max(map_options.min_grasp_epsilon, map_options.repair_below_epsilon);
      };
      // The turns are checked ahead of the search on every core, in the order it asks for
      // them (±1, ±2, … steps): the same checks, so the same turn is found; at most a check per
      // extra core is made that the search would not have asked for.
      std::vector<int> order;
      for (int k = 1; k <= steps + 1; ++k) order.insert(order.end(), {k, -k});
      AheadChecks ahead(order, map_options.threads, check_turn);
      auto holds_at = [&](int i) {
        auto it = holds.find(i);
        if (it != holds.end()) return it->second;
        if (out_of_time() || (cancel && cancel())) return false;  // the search ends unfound
        const StageTimer timer(&check_ns);
        return holds[i] = ahead.Get(i);
      };
      // A turn where the check holds with a step to either side; else the middle of two
      // adjacent steps where it holds (half a step's margin). The smallest turn first.
      std::optional<double> found;
      for (int k = 1; k <= steps && !found; ++k) {
        for (const int i : {k, -k}) {
          if (holds_at(i) && holds_at(i - 1) && holds_at(i + 1)) {
            found = i * step;
            break;
          }
        }
      }
      for (int k = 0; k < steps && !found; ++k) {
        for (const int i : {k, -k - 1}) {  // the pair (i, i + 1): k + ½ steps either way
          if (holds_at(i) && holds_at(i + 1)) {
            found = (i + 0.5) * step;
            break;
          }
        }
      }
      ahead.Stop();  // no more checks beside the optimization below
      if (!found) {
        budget_cut = budget_cut || out_of_time();
        return std::nullopt;
      }
      repair->turn_rad = *found;
      PlanningProblem p = problem_from(sample);
      p.initial_attractors = failed.attractors;
      // The hand to the pose that was checked: the turn leaves the grasp feature (the grasp
      // centre and axis) where the failed motion ended, so the map's pull (proximity toward
      // its nearest sample, quality) gives way to a pull to that feature, and the orientation
      // is pulled to the turned pose's instead of the nearest sample's.
      p.extra_terms.erase(std::remove_if(p.extra_terms.begin(), p.extra_terms.end(),
                                         [](const std::shared_ptr<const CostTerm>& t) {
                                           return t->name() == "orientation" || t->name() == "proximity";
                                         }),
                          p.extra_terms.end());
      TaskMapFeatures one = proximity_index->features();
      const Eigen::VectorXd x_final = FinalTaskState(scenario, at.q());
      Eigen::VectorXd f(5);
      for (int i = 0; i < 5; ++i) f[i] = x_final[hand.rows[static_cast<size_t>(i)]];
      one.samples = f;
      one.quality = Eigen::VectorXd::Zero(1);
      auto where = std::make_shared<const TaskMapIndex>(std::move(one));
      auto R_W = std::make_shared<const std::vector<Eigen::Matrix3d>>(1, X_WO.linear() * turn(*found).linear());
      const auto quality_term = std::find_if(p.extra_terms.begin(), p.extra_terms.end(),
                                             [](const std::shared_ptr<const CostTerm>& t) { return t->name() == "quality"; });
      p.extra_terms.insert(quality_term,  // before the quality term, as in every plan
                           std::make_shared<const TaskMapProximityCost>(where, map_options.proximity_weight));
      p.extra_terms.push_back(std::make_shared<const TaskMapOrientationCost>(where, R_W, scenario.hand,
                                                                             map_options.roll_repair_weight));
      ++out.roll_repairs;
      PlanResult again = [&] {
        const StageTimer timer(&optimize_ns);
        return Plan(p, with_rest_of_budget(), cancel, cb);
      }();
      if (again.q_trajectory.cols() > 0) {  // how far from the checked pose it ended
        models::KinematicState end(scenario.model);
        end.Update(again.q_trajectory.col(again.q_trajectory.cols() - 1));
        const Eigen::Isometry3d X_OP_end = end.X_WB(scenario.object).inverse() * end.X_WB(scenario.hand);
        const Eigen::Isometry3d X_OP_checked = turn(*found);
        repair->miss_m = (X_OP_end.translation() - X_OP_checked.translation()).norm();
        repair->miss_rad = Eigen::AngleAxisd(X_OP_checked.linear().transpose() * X_OP_end.linear()).angle();
      }
      return again;
    };
    // A motion that succeeded and grasps: its final posture checked to grasp with force
    // closure, or (unchecked) it ends on the map. A checked grasp that holds counts however far
    // from the map's samples it ends (the check is what the hand does there; the map's samples
    // are where it was found to hold before). The better of two: that over not, then the lower cost.
    auto on_map = [&](const ClusterOutcome& co) {
      if (co.status != PlanStatus::kSuccess) return false;
      return co.final_grasp.checked ? co.final_grasp.holds
                                    : co.map_distance <= map_options.manifold_tolerance;
    };
    auto better = [&](const ClusterOutcome& a, const ClusterOutcome& b) {
      return (on_map(a) && !on_map(b)) || (on_map(a) == on_map(b) && a.cost < b.cost);
    };
    // Where a motion ends on the map.
    auto judge = [&](const PlanResult& r, int sample, ClusterOutcome* co) {
      co->planned = true;
      co->planned_from = sample;
      co->status = r.status;
      co->cost = r.cost;
      co->iterations = r.iterations;
      co->plan_time_ms = r.plan_time_ms;
      // Nothing of an earlier attempt carries over; no motion ranks below any motion.
      co->map_distance = std::numeric_limits<double>::infinity();
      co->grasp_sample = -1;
      co->final_grasp = FinalGrasp{};
      if (r.q_trajectory.cols() == 0) {
        co->cost = std::numeric_limits<double>::infinity();
        return;
      }
      const Eigen::VectorXd x = FinalTaskState(scenario, r.q_trajectory.col(r.q_trajectory.cols() - 1));
      Eigen::VectorXd f(5);
      for (int i = 0; i < 5; ++i) f[i] = x[hand.rows[static_cast<size_t>(i)]];
      double d2 = 0.0;
      const int column = proximity_index->Nearest(f, &d2);
      co->map_distance = std::sqrt(d2);
      co->grasp_sample = proximity_map.source[static_cast<size_t>(column)];
      // A motion cut short (the budget, a cancel) is the best so far as it is: its grasp is not
      // checked after the time is up (a check takes up to ~0.1 s where the hand ends far off),
      // nor that of one done once the budget is spent (plan_all_clusters' others).
      if (r.status == PlanStatus::kTimeout || r.status == PlanStatus::kCancelled) {
        budget_cut = budget_cut || r.status == PlanStatus::kTimeout;
        co->final_grasp.message = "not checked: the motion was cut short";
        return;
      }
      if (evaluator && out_of_time()) {
        budget_cut = true;
        co->final_grasp.message = "not checked: the time budget was spent";
        return;
      }
      co->final_grasp = check_grasp(r.q_trajectory.col(r.q_trajectory.cols() - 1));
    };

    std::vector<PlanResult> plans(out.clusters.size());
    if (map_options.plan_all_clusters) {
      std::vector<int> todo;
      for (const ClusterOutcome& co : out.clusters) {
        if (co.comfort.reachable) todo.push_back(co.cluster);
      }
      ParallelFor(todo.size(), map_options.threads, [&](size_t i) {
        const int c = todo[i];
        plans[static_cast<size_t>(c)] = plan_from(out.clusters[static_cast<size_t>(c)].representative,
                                                  c == out.comfort_cluster ? progress : nullptr);
      });
      for (const int c : todo) {
        ClusterOutcome& co = out.clusters[static_cast<size_t>(c)];
        judge(plans[static_cast<size_t>(c)], co.representative, &co);
      }
      out.all_clusters_planned = true;
    }
    // The roll repair behind each cluster's kept motion (turn NaN: not a repair).
    std::vector<RollRepair> best_repair(out.clusters.size());
    bool found = false, stopped = cancel && cancel();
    for (const ClusterOutcome& co : out.clusters) {
      found |= co.planned && on_map(co);
      stopped |= co.planned && (co.status == PlanStatus::kCancelled || co.status == PlanStatus::kTimeout);
    }
    if (!found && !stopped) {
      // The comfort choice first (with plan_all_clusters: the representatives failed); if its
      // motion fails, the next most comfortable reachable grasps, of whichever cluster (a
      // cluster's other grasps may be reachable where its most comfortable one's motion
      // fails). A cluster reports its best attempt.
      std::vector<size_t> order;
      for (size_t i = 0; i < comfort.size(); ++i) {
        const ClusterOutcome& co = out.clusters[static_cast<size_t>(candidate_cluster[i])];
        const bool tried = co.planned && co.planned_from == candidate_sample[i];
        if (comfort[i].reachable && !tried) order.push_back(i);
      }
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t a, size_t b) { return comfort[a].comfort < comfort[b].comfort; });
      // With the grasp check: a candidate whose goal posture makes no grasp at all (e.g. its
      // fingers close beside the bar) is tried after those whose goal posture grasps, force
      // closure or not. The goal posture (the comfort IK's) reaches the grasp's 5-D feature at a
      // roll of its own; where it made no grasp, the motion's final posture was measured to make
      // none either (left placement: 2 of 2), while the motions from the grasping ones ended in
      // force closure (near, far, left: 3 of 3). Checked as the candidates come up (the contacts
      // only, unscored: ~1 ms, a hundredth of a plan), the first kMaxGoalChecks of them.
      constexpr int kMaxGoalChecks = 12;
      int goal_checks = 0;
      std::vector<size_t> deferred;
      auto next_candidate = [&](size_t* pos) -> std::optional<size_t> {
        while (*pos < order.size()) {
          const size_t i = order[(*pos)++];
          if (evaluator && goal_checks < kMaxGoalChecks && !out_of_time()) {
            ++goal_checks;
            ++out.goal_checks;
            if (!touches(comfort[i].q_goal)) {
              deferred.push_back(i);
              continue;
            }
          }
          return i;
        }
        if (deferred.empty()) return std::nullopt;
        const size_t i = deferred.front();
        deferred.erase(deferred.begin());
        return i;
      };
      size_t pos = 0;
      for (int k = 0; k <= map_options.max_fallbacks; ++k) {
        if (k > 0 && (out_of_time() || (cancel && cancel()))) {  // the first motion runs whatever is left
          budget_cut = budget_cut || out_of_time();
          break;
        }
        const std::optional<size_t> next = next_candidate(&pos);
        if (!next) break;
        const int c = candidate_cluster[*next], sample = candidate_sample[*next];
        PlanResult plan = plan_from(sample, progress);
        ClusterOutcome trial = out.clusters[static_cast<size_t>(c)];
        judge(plan, sample, &trial);
        // Repaired: a final grasp that does not hold, or holds by less than the margin at
        // which the check predicts the executing hand; a repair of a holding one is kept only
        // if it holds by more.
        const bool marginal = trial.final_grasp.holds && -trial.final_grasp.quality < map_options.repair_below_epsilon;
        RollRepair trial_repair;  // the kept repair
        if (trial.status == PlanStatus::kSuccess && trial.final_grasp.checked && (!trial.final_grasp.holds || marginal)) {
          RollRepair repair;
          if (std::optional<PlanResult> repaired = repair_roll(plan, sample, progress, &repair)) {
            ClusterOutcome again = out.clusters[static_cast<size_t>(c)];
            judge(*repaired, sample, &again);
            const bool keep = marginal ? on_map(again) && again.final_grasp.quality < trial.final_grasp.quality
                                       : better(again, trial);
            if (keep) {
              trial = again;
              plan = std::move(*repaired);
              trial_repair = repair;
            }
          }
        }
        MotionAttempt attempt;
        attempt.cluster = c;
        attempt.sample = sample;
        attempt.status = trial.status;
        if (plan.q_trajectory.cols() > 0) {
          const Eigen::VectorXd x = FinalTaskState(scenario, plan.q_trajectory.col(plan.q_trajectory.cols() - 1));
          for (int r = 0; r < 3; ++r) attempt.p_final[r] = x[hand.rows[static_cast<size_t>(r)]];
        }
        attempt.final_grasp = trial.final_grasp;
        attempt.repaired = !std::isnan(trial_repair.turn_rad);
        out.attempts.push_back(attempt);
        ClusterOutcome& co = out.clusters[static_cast<size_t>(c)];
        if (!co.planned || better(trial, co)) {
          co = trial;
          plans[static_cast<size_t>(c)] = std::move(plan);
          best_repair[static_cast<size_t>(c)] = trial_repair;
        }
        if (on_map(trial)) break;
        if (trial.status == PlanStatus::kCancelled || trial.status == PlanStatus::kTimeout) break;
      }
    }
    // The best: a success over anything else, then the lowest cost.
    int chosen = out.comfort_cluster;
    for (const ClusterOutcome& co : out.clusters) {
      if (!co.planned) continue;
      const ClusterOutcome& cur = out.clusters[static_cast<size_t>(chosen)];
      if (!cur.planned || better(co, cur)) chosen = co.cluster;
    }
    out.beat_comfort_choice = chosen != out.comfort_cluster;
    const ClusterOutcome& result = out.clusters[static_cast<size_t>(chosen)];
    out.final_grasp = result.final_grasp;
    const RollRepair& kept = best_repair[static_cast<size_t>(chosen)];
    out.roll_repaired = !std::isnan(kept.turn_rad);
    out.roll_repair_rad = out.roll_repaired ? kept.turn_rad : 0.0;
    out.roll_repair_miss_m = out.roll_repaired ? kept.miss_m : 0.0;
    out.roll_repair_miss_rad = out.roll_repaired ? kept.miss_rad : 0.0;
    out.plan = std::move(plans[static_cast<size_t>(chosen)]);
    out.grasp_sample = result.grasp_sample;
    out.map_distance = result.map_distance;
    if (out.grasp_sample >= 0 && out.plan.q_trajectory.cols() > 0) {
      const TaskMapSample& s = map->samples()[static_cast<size_t>(out.grasp_sample)];
      out.grasp_quality = s.quality;
      out.force_closure = s.quality < 0.0;
      out.cluster = s.cluster;
      // (20) at the final pose.
      const Eigen::VectorXd x = FinalTaskState(scenario, out.plan.q_trajectory.col(out.plan.q_trajectory.cols() - 1));
      TaskMapQualityCost quality(quality_index, map_options.kernel_width, 1.0);
      StepContext ctx;
      ctx.t = ctx.num_steps = 1;
      ctx.x = &x;
      ctx.need_gradient = false;
      Eigen::VectorXd unused = Eigen::VectorXd::Zero(scenario.model.num_dofs());
      out.smoothed_quality = quality.StepCost(ctx, unused);
      // How far the final palm frame is from the sample's (the 5-D task leaves the roll about
      // the grasp axis free, so the palm may sit elsewhere around the bar than sampled).
      {
        models::KinematicState final_state(scenario.model);
        final_state.Update(out.plan.q_trajectory.col(out.plan.q_trajectory.cols() - 1));
        const Eigen::Isometry3d X_OH = final_state.X_WB(scenario.object).inverse() * final_state.X_WB(scenario.hand);
        out.palm_offset_m = (X_OH.translation() - s.p_OH).norm();
        out.palm_rotation_rad = Eigen::AngleAxisd(s.q_OH.toRotationMatrix().transpose() * X_OH.linear()).angle();
      }
      // The map is the target: report the distance to it as the target error.
      Eigen::VectorXd f(5);
      for (int i = 0; i < 5; ++i) f[i] = x[hand.rows[static_cast<size_t>(i)]] - GraspFeature(hand, s)[i];
      out.plan.target_residual = f;
      out.plan.target_error = out.map_distance;
    }
    const std::string where = "cluster " + std::to_string(out.cluster) + " (comfort chose " +
                              std::to_string(out.comfort_cluster) + "), grasp " + std::to_string(out.grasp_sample) +
                              " at " + Fmt(out.map_distance * 1000.0) + " mm from the map, quality " +
                              Fmt(out.grasp_quality) + (out.force_closure ? " (force closure)" : " (no force closure)") +
                              (out.final_grasp.checked ? "; the final posture grasps: " + out.final_grasp.message : "") +
                              (out.roll_repaired ? " after the roll repair (turned " + Fmt(out.roll_repair_rad) +
                                                       " rad about the grasp axis)"
                                                 : "");
    const bool off_map = out.map_distance > map_options.manifold_tolerance;
    const bool holds = out.final_grasp.checked ? out.final_grasp.holds : !off_map;
    const bool unverified = evaluator != nullptr && !out.final_grasp.checked;
    if (out.plan.status == PlanStatus::kSuccess && budget_cut && (!holds || unverified)) {
      // Spent before the check, the repair or the next candidate that might have held: the
      // best so far, not a grasp.
      out.plan.status = PlanStatus::kTimeout;
      out.plan.message = std::string(unverified ? "time budget reached before the grasp was checked"
                                                : "time budget reached before a repair or another candidate") +
                         ", best so far: " + where + "; " + out.plan.message;
    } else if (out.plan.status == PlanStatus::kSuccess && out.final_grasp.checked && !out.final_grasp.holds) {
      out.plan.status = PlanStatus::kTargetNotReached;
      out.plan.message = "no candidate's final posture holds a grasp (force closure by ε ≥ " + Fmt(map_options.min_grasp_epsilon) + "): " + where + "; " + out.plan.message;
    } else if (out.plan.status == PlanStatus::kSuccess && off_map && !out.final_grasp.checked) {
      out.plan.status = PlanStatus::kTargetNotReached;
      out.plan.message = "the motion ends off the task map: " + where + "; " + out.plan.message;
    } else if (out.plan.status == PlanStatus::kSuccess && off_map) {
      out.plan.message += "; " + where + " (off the map by more than " + Fmt(map_options.manifold_tolerance * 1000.0) +
                          " mm, but the grasp there holds)";
    } else {
      out.plan.message += "; " + where;
    }
    out.motions_planned = motions_planned;
    out.optimize_ms = Milliseconds(optimize_ns);
    out.grasp_check_ms = Milliseconds(check_ns);
    out.total_ms = ms_since(start);
    return out;
  } catch (const InputError& e) {
    out.plan = Failed(PlanStatus::kInvalidInput, e.what());
    return out;
  }
}

}  // namespace

GraspPlanResult PlanGrasp(const PlanningProblem& problem, std::shared_ptr<const TaskMap> map,
                          const TaskMapPlanOptions& map_options, const PlannerOptions& options,
                          const CancelCallback& cancel, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  GraspPlanResult first = PlanGraspOnce(problem, map, map_options, options, cancel, progress);
  const double spent_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const bool none_held = first.plan.status == PlanStatus::kTargetNotReached && first.final_grasp.checked &&
                         !first.final_grasp.holds;
  if (!none_held || !(options.weights.detour > 0.0) || spent_s >= options.time_budget_s || (cancel && cancel())) {
    return first;
  }
  PlannerOptions straight = options;
  straight.weights.detour = 0.0;
  straight.time_budget_s = options.time_budget_s - spent_s;
  GraspPlanResult again = PlanGraspOnce(problem, map, map_options, straight, cancel, progress);
  // Taken if it holds, or at least ends no worse; the work of both is counted.
  const bool better = again.plan.status == PlanStatus::kSuccess || again.plan.status == PlanStatus::kTargetNotReached;
  GraspPlanResult& kept = better ? again : first;
  kept.detour_dropped = better;
  kept.motions_planned = first.motions_planned + again.motions_planned;
  kept.roll_repairs = first.roll_repairs + again.roll_repairs;
  kept.goal_checks = first.goal_checks + again.goal_checks;
  kept.optimize_ms = first.optimize_ms + again.optimize_ms;
  kept.grasp_check_ms = first.grasp_check_ms + again.grasp_check_ms;
  kept.comfort_ms = first.comfort_ms + again.comfort_ms;
  kept.roll_check_ms = first.roll_check_ms + again.roll_check_ms;
  if (better) {
    kept.plan.message = "without the detour term (with it no candidate's grasp held): " + kept.plan.message;
  }
  kept.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return kept;
}

}  // namespace fg::planning
