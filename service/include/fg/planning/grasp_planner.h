#pragma once
/// @file
/// Planning the reach to a grasp chosen from the object's task map (paper §III-B, §III-C):
/// the end-state comfort of every cluster (the inverse kinematics to a representative grasp of
/// it) picks the cluster whose goal seeds the attractors; the optimization then pulls the
/// final hand pose onto the map (proximity cost 18) toward good grasps (quality cost 20)
/// instead of to one fixed target, so the grasp is chosen together with the motion.
/// Optionally every reachable cluster is optimized (in parallel) and the best final cost wins.

#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "fg/models/scenario.h"
#include "fg/planning/comfort.h"
#include "fg/planning/grasp_sampler.h"
#include "fg/planning/planner.h"
#include "fg/planning/task_map.h"
#include "fg/planning/task_map_cost.h"

namespace fg::planning {

/// The roll checks of a map's grasps (TaskMapPlanOptions::roll_robustness_rad) are a property
/// of the map, the hand, the object and the check, not of the placement: a caller that plans on
/// the same maps again (the service, a benchmark) gives PlanGrasp one of these to check each
/// map's grasps once. Entries die with their map. One cache serves one set of check options.
/// Thread-safe.
class GraspCheckCache {
 public:
  /// Per sample of `map`: 1 if it holds at any roll, 0 if not or not checked; null if absent.
  std::shared_ptr<const std::vector<char>> Find(const std::shared_ptr<const TaskMap>& map, double roll) const;
  void Store(const std::shared_ptr<const TaskMap>& map, double roll, std::shared_ptr<const std::vector<char>> flags);

 private:
  struct Entry {
    std::weak_ptr<const TaskMap> map;
    double roll = 0.0;
    std::shared_ptr<const std::vector<char>> flags;
  };
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
};

struct TaskMapPlanOptions {
  double proximity_weight = 1e4;  ///< weight of (18) [per W_map unit, i.e. 1/m²], ≥ 0
  double quality_weight = 1e2;    ///< weight of (20), ≥ 0
  double kernel_width = 0.01;     ///< σ of (20) in W_map units (0.01 ≙ 1 cm), > 0
  /// Weight of the hand's full orientation against the nearest grasp's (TaskMapOrientationCost:
  /// the sampled roll about the grasp axis, which the 5-D task leaves free), ≥ 0; 0 = off.
  double orientation_weight = 10.0;
  /// W_map diagonal over [position (3, per m²); polar angles (2, per rad²)]; empty: 1, 1, 1,
  /// 0.01, 0.01 (0.1 rad weighs as 1 cm).
  Eigen::VectorXd metric;
  /// The motion ends "on the map" if its final hand pose is within this W_map distance of a
  /// sample of the proximity map, > 0. Where the final grasp is checked (the scenario has the
  /// object's shapes), the check decides instead: a final posture that grasps with force
  /// closure succeeds however far from the map it ends.
  double manifold_tolerance = 0.01;
  /// The proximity cost pulls toward the force-closure grasps only (the map's stable part),
  /// when the map has at least `min_closure_samples` of them; else toward every grasp.
  bool proximity_to_closure_only = true;
  int min_closure_samples = 5;
  /// Optimize from every reachable cluster (in parallel) and keep the lowest final cost,
  /// instead of only from the most comfortable one.
  bool plan_all_clusters = false;
  /// Threads for the comfort candidates' inverse kinematics (in place of ik.threads), the roll
  /// checks and plan_all_clusters; 0: every core; 1 also keeps each motion's cost terms on its
  /// own thread (PlannerOptions::cost_helper). The result does not depend on it.
  int threads = 0;
  /// Without plan_all_clusters: if the comfort choice's motion fails (or ends off the map), the
  /// next most comfortable reachable grasps (comfort candidates of any cluster) are tried, at
  /// most this many, ≥ 0.
  int max_fallbacks = 2;
  /// Grasps per cluster whose end-state comfort is evaluated: the medoid and the best-quality
  /// ones; the most comfortable reachable one represents the cluster, ≥ 1.
  int comfort_candidates = 12;
  /// A goal posture penetrating deeper than this is not reachable [m], ≥ 0.
  double max_goal_penetration_m = 0.003;
  IkOptions ik;
  /// Check what the final posture grasps: `hand` closed from the final palm pose on the
  /// object's collision shapes by the sampler's model (GraspEvaluator). The nearest map
  /// sample's force closure holds at its own roll about the grasp axis, which the 5-D hand
  /// task leaves free; a motion whose final grasp is not force closure counts as failed, and
  /// the next candidate is tried.
  bool verify_grasp = true;
  /// The hand that closes in the check; empty: the scenario's (models::Scenario::grasp_hand).
  std::optional<HandSpec> hand;
  /// How the check closes the hand and scores the contacts: as sampling, but with soft
  /// fingertips and palm (torsional friction over 5 mm), as a real hand's pads and the
  /// simulated robot's are.
  GraspSamplerOptions grasp_check = SoftPadCheck();
  static GraspSamplerOptions SoftPadCheck() {
    GraspSamplerOptions o;
    o.quality.torsional_friction_m = 0.005;
    return o;
  }
  /// With verify_grasp: a cluster's comfort candidates are first the grasps that hold at their
  /// sampled roll and turned by ± this about the grasp axis [rad], then (up to
  /// comfort_candidates) the best-quality others, which may be the only reachable ones (left);
  /// ≥ 0; 0: off.
  double roll_robustness_rad = 0.35;
  /// With verify_grasp: a motion whose final posture does not grasp with force closure is
  /// repaired about the roll its 5-D hand task leaves free — its final palm pose is turned
  /// about the grasp axis in steps of roll_repair_step_rad (smallest turn first, up to
  /// roll_robustness_rad) until the check holds there and a step to either side (else: the
  /// middle of the first two adjacent steps where it holds), and the
  /// motion is optimized again from its own attractors toward that checked pose: the hand's
  /// orientation pulled to it by roll_repair_weight (TaskMapOrientationCost), its grasp feature
  /// (centre and axis, which the turn leaves in place) held where the failed motion ended by
  /// the proximity weight instead of pulled to the map's nearest sample — before the next
  /// candidate is planned from scratch. ≥ 0; 0: no repair.
  double roll_repair_weight = 100.0;
  /// The Ferrari–Canny ε a checked final grasp must reach to count as holding [wrench units],
  /// ≥ 0; 0: any force closure. A margin asks for grasps that survive the executing hand
  /// closing a little elsewhere, but is no predictor of it: at the left placement a final
  /// posture checked at ε 0.0033 was lifted by the simulated robot at ε 0.23, one checked at
  /// ε 0.0047 was not (the map's grasps and the final grasps at near and far hold by 0.03–0.2).
  double min_grasp_epsilon = 0.0;
  double roll_repair_step_rad = 0.05;  ///< > 0
  /// A final grasp that holds, but by an ε below this, is repaired as well (to a turn where the
  /// check holds by at least this), and the repair kept only if it holds by more: the check
  /// predicts the executing robot's closure (ExecutorTest.TheRobotGraspsWhatThePlannersCheckPredicts,
  /// ε within 0.03) except near ε = 0, where a force closure by 0.0034 at the check was lifted
  /// at ε 0.23 and one by 0.0047 was not lifted at all. ≥ 0; 0: only grasps that do not hold.
  double repair_below_epsilon = 0.01;
  /// Where the roll checks are kept across calls; null: checked on every call.
  std::shared_ptr<GraspCheckCache> check_cache;
  bool IsValid(std::string* why) const;
};

/// The task map in the scenario's hand task: for each sample the values the hand's position
/// rows (relative to the object) and grasp-axis rows (polar angles in the axis element's
/// frame) take at that grasp. Samples whose azimuth lies within π/2 of the ±π cut are repeated
/// shifted by ∓2π, so the Euclidean k-d tree measures the azimuth the short way round;
/// `source` maps each column to its map sample.
struct ScenarioTaskMap {
  TaskMapFeatures features;
  std::vector<int> source;  ///< column → TaskMap sample index
};

/// @param closure_only keep only force-closure samples (quality < 0).
/// @throws InputError if the scenario has no hand position task relative to its object and
/// grasp-axis task, or no sample is left.
ScenarioTaskMap MakeScenarioTaskMap(const models::Scenario& scenario, const TaskMap& map,
                                    const Eigen::VectorXd& metric, bool closure_only);

/// A scenario's problem with the task map as the goal: no fixed target rows (for paper-basket
/// the gaze travels toward the top bar's centre); the attractors' goal comes from the comfort
/// choice.
PlanningProblem MakeTaskMapProblem(std::shared_ptr<const models::Scenario> scenario);

/// One cluster as PlanGrasp saw it.
/// The grasp a final posture makes (TaskMapPlanOptions::verify_grasp).
struct FinalGrasp {
  bool checked = false;
  bool force_closure = false;
  /// Force closure with ε ≥ TaskMapPlanOptions::min_grasp_epsilon: what counts as grasping.
  bool holds = false;
  double quality = 0.0;     ///< −ε < 0 for force closure (as the map's qualities)
  int contacts = 0;
  std::string message;      ///< why no grasp is made, or its contacts
};

struct ClusterOutcome {
  int cluster = -1;
  ComfortResult comfort;       ///< IK to the cluster's representative grasp
  int representative = -1;     ///< the map sample that represents it (see comfort_candidates)
  bool planned = false;        ///< optimized (the chosen one, or all with plan_all_clusters)
  /// The grasp its (best) optimization started from: the representative, or with a fallback
  /// another of its comfort candidates.
  int planned_from = -1;
  PlanStatus status = PlanStatus::kInvalidInput;
  double cost = 0.0;
  int iterations = 0;
  double plan_time_ms = 0.0;
  double map_distance = 0.0;   ///< W_map distance of the final hand pose to the map
  int grasp_sample = -1;
  FinalGrasp final_grasp;      ///< what its final posture grasps (verify_grasp)
};

/// One motion PlanGrasp's fallback loop planned (and repaired), in order.
struct MotionAttempt {
  int cluster = -1;
  int sample = -1;             ///< the map grasp it was planned from
  PlanStatus status = PlanStatus::kInvalidInput;
  Eigen::Vector3d p_final = Eigen::Vector3d::Zero();  ///< final hand position (the map features' rows)
  FinalGrasp final_grasp;      ///< of the kept motion (the repair's, if kept)
  bool repaired = false;       ///< the kept motion is a roll repair
};

struct GraspPlanResult {
  /// The chosen motion. Its term list ends with "proximity" and "quality"; status
  /// kTargetNotReached if it ends off the map.
  PlanResult plan;
  int cluster = -1;          ///< the cluster of the grasp reached (−1: none)
  int comfort_cluster = -1;  ///< the comfort choice (−1: no cluster reachable)
  std::vector<ClusterOutcome> clusters;  ///< every cluster of the map, in the map's order
  int grasp_sample = -1;     ///< the map sample nearest to the final hand pose
  double map_distance = 0.0; ///< its W_map distance
  double grasp_quality = 0.0;   ///< that sample's quality: −ε < 0 for force closure
  bool force_closure = false;
  double smoothed_quality = 0.0;  ///< (20) at the final pose, unweighted
  /// The final palm frame against the grasp sample's: the distance of the origins [m] and the
  /// rotation angle between them [rad] (the hand task leaves the roll about the grasp axis
  /// free, so these need not be small even on the map).
  double palm_offset_m = 0.0;
  double palm_rotation_rad = 0.0;
  FinalGrasp final_grasp;  ///< what the chosen motion's final posture grasps
  bool all_clusters_planned = false;
  double comfort_ms = 0.0;  ///< the end-state comfort evaluation (all IK solutions)
  double roll_check_ms = 0.0;  ///< the candidates' roll checks (0: kept with the map or in check_cache)
  bool roll_checks_from_map = false;  ///< the map's own (TaskMapParameters::roll_check) were used
  /// Every motion's optimization, roll repairs included (summed over threads with
  /// plan_all_clusters); the grasp checks of goal postures, final postures and the repair's
  /// turns.
  double optimize_ms = 0.0, grasp_check_ms = 0.0;
  std::vector<MotionAttempt> attempts;  ///< the fallback loop's motions (not plan_all_clusters')
  /// Candidates whose goal posture was checked for a grasp before their motion was planned.
  int goal_checks = 0;
  int motions_planned = 0;  ///< optimizations run (fallbacks and plan_all_clusters included)
  /// Motions optimized again about the free roll (TaskMapPlanOptions::roll_repair_weight),
  /// not counted in motions_planned; roll_repaired: the chosen motion is such a repair.
  int roll_repairs = 0;
  bool roll_repaired = false;
  double roll_repair_rad = 0.0;  ///< the turn its final palm pose was pulled to [rad]
  /// How far its final palm pose ended from the turned pose the check held at [m], [rad].
  double roll_repair_miss_m = 0.0, roll_repair_miss_rad = 0.0;
  double total_ms = 0.0;    ///< PlanGrasp from call to return
  /// Whether another cluster's optimization beat the comfort choice (with plan_all_clusters,
  /// or a fallback after the comfort choice failed).
  bool beat_comfort_choice = false;
  /// No candidate's grasp held with the detour term (CostWeights::detour), so the motions
  /// were planned again without it, and this is that plan (the counts and times of both).
  bool detour_dropped = false;
};

/// Plans the reach to a grasp of `map` (the map of the problem's object). Never throws for bad
/// input: every problem becomes plan.status and plan.message. When no candidate's final
/// posture holds with the detour term weighted (it straightens the path, and may pull the
/// final posture off a marginal grasp), the candidates are planned again without it, within
/// the same budget (detour_dropped).
GraspPlanResult PlanGrasp(const PlanningProblem& problem, std::shared_ptr<const TaskMap> map,
                          const TaskMapPlanOptions& map_options, const PlannerOptions& options,
                          const CancelCallback& cancel = nullptr,
                          const ProgressCallback& progress = nullptr);

}  // namespace fg::planning
