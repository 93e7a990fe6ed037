// Task maps in use (paper §II, §III-B, §III-C): a map built from sampled grasps clusters into
// the basket's parts and is cached by signature; its samples map into the scenario's hand task
// exactly; the planner picks a cluster by end-state comfort, ends on the map, and the pick
// changes with the basket's placement.

#include "fg/planning/grasp_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <map>
#include <random>

#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "fg/models/urdf_loader.h"
#include "fg/planning/task_map_builder.h"

namespace fg::planning {
namespace {

// One basket map for the whole file (sampling takes a second or two).
const TaskMap& BasketMap() {
  static const TaskMap map = [] {
    TaskMapBuildOptions options;
    options.sampler.num_samples = 1000;
    return BuildTaskMap(HumanoidRightHand(), ModelObjectTaskMapSpec("basket"), options);
  }();
  return map;
}

std::shared_ptr<const models::Scenario> Basket(const std::string& placement) {
  return std::make_shared<const models::Scenario>(models::MakePaperBasketScenario(placement));
}

TEST(TaskMapBuilderTest, BasketMapClustersIntoTheHandlesParts) {
  const TaskMap& map = BasketMap();
  EXPECT_EQ(map.num_samples(), 1000);
  EXPECT_EQ(map.object_signature(), "model:basket");
  EXPECT_EQ(map.hand_name(), HumanoidRightHand().name);
  std::int64_t rejected = 0, closures = -1;
  for (const auto& [name, value] : map.parameters().counters) {
    if (name.rfind("rejected_", 0) == 0) rejected += value;
    if (name == "force_closure") closures = value;
  }
  EXPECT_EQ(rejected + map.num_samples(), map.parameters().num_attempts);
  int counted = 0;
  for (const auto& s : map.samples()) counted += s.quality < 0.0 ? 1 : 0;
  EXPECT_EQ(closures, counted);
  // Exactly three clusters, one per bar of the handle (paper Fig. 2). A contact is on a bar if
  // it is on that bar's capsule (the basket's URDF, in the basket frame O); the corners, where
  // the top bar's capsule and a side bar's overlap, belong to both. A member that touches one
  // bar only is in that bar's cluster; a member that touches two (a corner grasp) is in the
  // cluster of one of them.
  struct Bar {
    std::string name;
    Eigen::Vector3d a_O, b_O;  // the capsule's segment
    double radius = 0.0;
  };
  const models::KinematicModel basket = models::LoadUrdf(ModelObjectTaskMapSpec("basket").urdf);
  std::vector<Bar> bars;
  for (const char* name : {"handle_top", "handle_left", "handle_right"}) {
    const models::Body& body = basket.body(basket.BodyIndex(name));
    ASSERT_EQ(body.parent, basket.BodyIndex("basket"));
    ASSERT_EQ(body.collision.size(), 1u);
    const models::Shape& capsule = body.collision[0];
    ASSERT_EQ(capsule.type, models::ShapeType::kCapsule);
    const Eigen::Isometry3d X_OS = body.X_PJ * capsule.X_BS;  // fixed joints
    bars.push_back({name, X_OS * Eigen::Vector3d(0, 0, -capsule.length / 2),
                    X_OS * Eigen::Vector3d(0, 0, capsule.length / 2), capsule.radius});
  }
  auto on_bars = [&](const TaskMapSample& s) {  // bit k: touches bars[k]
    unsigned touched = 0;
    for (const GraspContact& c : s.contacts) {
      for (size_t k = 0; k < bars.size(); ++k) {
        const Eigen::Vector3d ab = bars[k].b_O - bars[k].a_O;
        const double t = std::clamp((c.p_OC - bars[k].a_O).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        const double distance = (c.p_OC - (bars[k].a_O + t * ab)).norm();
        if (distance < bars[k].radius + 0.004) touched |= 1u << k;  // the sampler's tolerances
      }
    }
    return touched;
  };
  ASSERT_EQ(map.num_clusters(), 3);
  std::vector<std::map<unsigned, int>> touched_by_cluster(3);
  int outliers = 0;
  for (const auto& s : map.samples()) {
    if (s.cluster < 0) {
      ++outliers;
      continue;
    }
    ++touched_by_cluster[static_cast<size_t>(s.cluster)][on_bars(s)];
  }
  std::vector<int> bar_of_cluster(3, -1);
  int misplaced = 0;
  for (int c = 0; c < 3; ++c) {
    const TaskMapCluster& cluster = map.clusters()[static_cast<size_t>(c)];
    EXPECT_GE(cluster.size, map.parameters().clustering.min_cluster_size);
    // The cluster's bar: the one most of its single-bar members touch. A few members (8 of the
    // 1000, measured) touch only other bars: grasps that also touch the basket's rim or walls,
    // whose normals turn the contacts' line; at most 1% of the map may be so misplaced.
    int most = 0;
    for (int k = 0; k < 3; ++k) {
      const auto it = touched_by_cluster[c].find(1u << k);
      const int n = it == touched_by_cluster[c].end() ? 0 : it->second;
      if (n > most) {
        most = n;
        bar_of_cluster[c] = k;
      }
    }
    ASSERT_GE(bar_of_cluster[c], 0) << "cluster " << c << " has no member on a single bar";
    std::cout << "cluster " << c << " (" << bars[bar_of_cluster[c]].name << "): " << cluster.size
              << " grasps;";
    for (const auto& [bits, n] : touched_by_cluster[c]) {
      std::cout << " " << n << " on";
      for (int k = 0; k < 3; ++k) {
        if (bits & (1u << k)) std::cout << " " << bars[k].name;
      }
      if (bits == 0) std::cout << " no bar";
    }
    std::cout << "\n";
    const unsigned own = 1u << bar_of_cluster[c];
    for (const auto& [bits, n] : touched_by_cluster[c]) {
      // A member on other bars only, or on all three, is in the wrong cluster.
      if (bits != 0 && ((bits & own) == 0 || bits == 7u)) misplaced += n;
    }
  }
  std::cout << misplaced << " members touch only other bars than their cluster's\n";
  EXPECT_LE(misplaced, map.num_samples() / 100);
  std::vector<int> sorted_bars = bar_of_cluster;
  std::sort(sorted_bars.begin(), sorted_bars.end());
  EXPECT_EQ(sorted_bars, (std::vector<int>{0, 1, 2})) << "one cluster per bar";
  EXPECT_LE(outliers, map.num_samples() / 20);
}

TEST(TaskMapBuilderTest, FindOrBuildCachesBySignatureAndRebuildsCorruptFiles) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fg_grasp_planner_test_store";
  std::filesystem::remove_all(dir);
  const TaskMapStore store(dir);
  int builds = 0;
  // A small map of the basket for `hand`, counted.
  auto build_for = [&](const HandSpec& hand) {
    return [&builds, hand] {
      ++builds;
      TaskMapBuildOptions options;
      options.sampler.num_samples = 60;
      options.clustering.min_cluster_size = 2;
      return BuildTaskMap(hand, ModelObjectTaskMapSpec("basket"), options);
    };
  };
  const std::function<TaskMap()> build = build_for(HumanoidRightHand());
  TaskMapLookup lookup;
  const TaskMap first = FindOrBuildTaskMap(store, "model:basket", HumanoidRightHand().name, build, &lookup);
  EXPECT_FALSE(lookup.cache_hit);
  EXPECT_TRUE(lookup.rebuilt);
  EXPECT_EQ(lookup.load.code, TaskMapStoreCode::kNotFound);
  EXPECT_TRUE(lookup.save.ok()) << lookup.save.message;
  const TaskMap second = FindOrBuildTaskMap(store, "model:basket", HumanoidRightHand().name, build, &lookup);
  EXPECT_TRUE(lookup.cache_hit);
  EXPECT_EQ(builds, 1);
  EXPECT_EQ(first, second);
  // Another hand's map of the same object is a map of its own: a miss for that hand, built and
  // stored beside the first, which stays (the two used to share one file and replace each other).
  const std::function<TaskMap()> build_arm7 = build_for(Arm7Hand());
  const TaskMap arm7 = FindOrBuildTaskMap(store, "model:basket", Arm7Hand().name, build_arm7, &lookup);
  EXPECT_FALSE(lookup.cache_hit);
  EXPECT_EQ(lookup.load.code, TaskMapStoreCode::kNotFound) << lookup.load.message;
  EXPECT_TRUE(lookup.save.ok()) << lookup.save.message;
  EXPECT_NE(lookup.save.path, store.PathFor("model:basket", HumanoidRightHand().name));
  EXPECT_EQ(builds, 2);
  EXPECT_EQ(FindOrBuildTaskMap(store, "model:basket", HumanoidRightHand().name, build, &lookup), first);
  EXPECT_TRUE(lookup.cache_hit);
  EXPECT_EQ(FindOrBuildTaskMap(store, "model:basket", Arm7Hand().name, build_arm7, &lookup), arm7);
  EXPECT_TRUE(lookup.cache_hit);
  EXPECT_EQ(builds, 2);
  // A map built otherwise than asked for (another seed, here) is stale: rebuilt.
  TaskMapBuildOptions other;
  other.sampler.num_samples = 60;
  other.sampler.seed = 2;
  other.clustering.min_cluster_size = 2;
  FindOrBuildTaskMap(store, "model:basket", HumanoidRightHand().name, build, &lookup, &other);
  EXPECT_FALSE(lookup.cache_hit);
  EXPECT_NE(lookup.load.message.find("seed"), std::string::npos) << lookup.load.message;
  EXPECT_EQ(builds, 3);
  // A flipped byte in the payload: reported, rebuilt, replaced.
  const std::filesystem::path path = store.PathFor("model:basket", HumanoidRightHand().name);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x5a');
  }
  FindOrBuildTaskMap(store, "model:basket", HumanoidRightHand().name, build, &lookup);
  EXPECT_FALSE(lookup.cache_hit);
  EXPECT_EQ(lookup.load.code, TaskMapStoreCode::kChecksumMismatch) << lookup.load.message;
  EXPECT_EQ(builds, 4);
  EXPECT_TRUE(store.Load("model:basket", HumanoidRightHand().name).status.ok());
  // A build that returns another hand's (or object's) map is a caller's error, not stored.
  EXPECT_THROW(FindOrBuildTaskMap(store, "model:basket", "another_hand", build, &lookup), InputError);
  std::filesystem::remove_all(dir);
}

TEST(TaskMapBuilderTest, ModelObjectsHaveRecipesAndOthersAreNamed) {
  for (const std::string& name : ModelObjectNames()) {
    EXPECT_EQ(ModelObjectTaskMapSpec(name).signature, "model:" + name);
  }
  try {
    ModelObjectTaskMapSpec("teapot");
    FAIL() << "no error for an unknown object";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("teapot"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("basket"), std::string::npos);
  }
}

// A grasp placed where the scenario's hand is has the hand task's own values as its feature:
// the map and the task agree on frames, the grasp centre and the polar angles.
TEST(ScenarioTaskMapTest, SampleFeaturesAreTheHandTasksValues) {
  for (const char* placement : {"near", "far", "left"}) {
    const auto scenario = Basket(placement);
    const models::KinematicModel& m = scenario->model;
    models::KinematicState state(m);
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.3);
    std::vector<TaskMapSample> samples;
    std::vector<Eigen::VectorXd> expected;
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::VectorXd q = scenario->q_start;
      for (int i = 0; i < q.size(); ++i) q[i] += noise(rng);
      state.Update(q);
      Eigen::VectorXd x(scenario->task.dim());
      scenario->task.Evaluate(state, x, nullptr);
      const Eigen::Isometry3d X_OH = state.X_WB(scenario->object).inverse() * state.X_WB(scenario->hand);
      TaskMapSample s;
      s.p_OH = X_OH.translation();
      s.q_OH = Eigen::Quaterniond(X_OH.linear()).normalized();
      s.quality = -0.01 * trial;
      samples.push_back(s);
      expected.push_back(x);
    }
    TaskMapHeader header;
    header.object_signature = "test";
    header.hand_name = "test_hand";
    const TaskMap map = TaskMap::Create(header, samples, {});
    const ScenarioTaskMap features = MakeScenarioTaskMap(*scenario, map, Eigen::VectorXd(), false);
    ASSERT_GE(features.features.samples.cols(), 20);
    for (int c = 0; c < features.features.samples.cols(); ++c) {
      const int i = features.source[static_cast<size_t>(c)];
      for (int r = 0; r < 5; ++r) {
        double want = expected[static_cast<size_t>(i)][features.features.rows[static_cast<size_t>(r)]];
        const double got = features.features.samples(r, c);
        if (r == 3 && c >= 20) {
          // A repeated column: the azimuth shifted by 2π across the cut.
          EXPECT_GT(std::abs(want), M_PI / 2);
          want -= std::copysign(2.0 * M_PI, want);
        }
        EXPECT_NEAR(got, want, 1e-9) << placement << " sample " << i << " row " << r;
      }
      EXPECT_EQ(features.features.quality[c], map.samples()[static_cast<size_t>(i)].quality);
    }
    // The closure-only map keeps the stable samples (quality < 0: all but the first).
    const ScenarioTaskMap stable = MakeScenarioTaskMap(*scenario, map, Eigen::VectorXd(), true);
    for (const int i : stable.source) EXPECT_GT(i, 0);
  }
}

TEST(GraspPlannerTest, NearPlacementEndsOnTheMapAtAReachableCluster) {
  auto map = std::make_shared<const TaskMap>(BasketMap());
  PlannerOptions options;
  const GraspPlanResult r = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, TaskMapPlanOptions{}, options);
  std::cout << "near: " << ToString(r.plan.status) << " — " << r.plan.message << "\n";
  EXPECT_EQ(r.plan.status, PlanStatus::kSuccess) << r.plan.message;
  EXPECT_LE(r.map_distance, TaskMapPlanOptions{}.manifold_tolerance);
  EXPECT_GE(r.plan.min_clearance_m, 0.0);
  ASSERT_GE(r.comfort_cluster, 0);
  EXPECT_TRUE(r.clusters[static_cast<size_t>(r.comfort_cluster)].comfort.reachable);
  ASSERT_EQ(static_cast<int>(r.clusters.size()), map->num_clusters());
  for (const ClusterOutcome& c : r.clusters) {
    EXPECT_FALSE(c.comfort.name.empty());
    EXPECT_TRUE(c.comfort.reachable || !c.comfort.why.empty());
  }
  ASSERT_GE(r.grasp_sample, 0);
  EXPECT_EQ(r.cluster, map->samples()[static_cast<size_t>(r.grasp_sample)].cluster);
  EXPECT_EQ(r.grasp_quality, map->samples()[static_cast<size_t>(r.grasp_sample)].quality);
  const auto& names = r.plan.term_names;
  EXPECT_NE(std::find(names.begin(), names.end(), "proximity"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "quality"), names.end());
  // On the manifold: the proximity cost is (nearly) zero at the end.
  const size_t p = static_cast<size_t>(std::find(names.begin(), names.end(), "proximity") - names.begin());
  EXPECT_LT(r.plan.term_values[p], TaskMapPlanOptions{}.proximity_weight * 1e-4);
  // What the final posture grasps was checked, and it holds.
  EXPECT_TRUE(r.final_grasp.checked);
  EXPECT_TRUE(r.final_grasp.force_closure) << r.final_grasp.message;
  EXPECT_LT(r.final_grasp.quality, 0.0);
  EXPECT_GE(r.final_grasp.contacts, 3);
  const ClusterOutcome& chosen = r.clusters[static_cast<size_t>(r.cluster)];
  EXPECT_TRUE(chosen.planned);
  EXPECT_GE(chosen.planned_from, 0);
  EXPECT_EQ(r.motions_planned, 1);
  EXPECT_GE(r.goal_checks, 1);
}

// At left the two most comfortable candidates' goal postures close the fingers beside the
// bar (and so did their motions' final postures, when they were planned first): checked
// before planning, they go last, and the first motion planned grasps.
TEST(GraspPlannerTest, CandidatesWhoseGoalMakesNoGraspArePlannedLast) {
  auto map = std::make_shared<const TaskMap>(BasketMap());
  const GraspPlanResult r = PlanGrasp(MakeTaskMapProblem(Basket("left")), map, TaskMapPlanOptions{}, PlannerOptions{});
  std::cout << "left: " << r.goal_checks << " goal checks, " << r.motions_planned << " motions — " << r.plan.message << "\n";
  EXPECT_EQ(r.plan.status, PlanStatus::kSuccess) << r.plan.message;
  EXPECT_TRUE(r.final_grasp.force_closure) << r.final_grasp.message;
  EXPECT_GE(r.goal_checks, 2);
  EXPECT_EQ(r.motions_planned, 1);
}

// A final posture that does not close in force closure is turned about the roll the 5-D hand
// task leaves free, to where the check holds with a step's margin, and optimized again from its
// own attractors: at near with a weak pull to the sampled roll (orientation weight 3 instead
// of 10) the first motion's final posture does not hold; repaired, it does, where without the
// repair a second candidate had to be planned.
TEST(GraspPlannerTest, RollRepairTurnsAFailedFinalGraspToWhereItHolds) {
  auto map = std::make_shared<const TaskMap>(BasketMap());
  TaskMapPlanOptions o;
  o.orientation_weight = 3.0;
  // The fixture: with the coarse stage at 4 × dt and no detour term the first motion's final
  // posture does not hold (at the defaults it holds without a repair).
  PlannerOptions planner;
  planner.coarse_factor = 4;
  planner.weights.detour = 0.0;
  const GraspPlanResult r = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, o, planner);
  std::cout << "repaired: " << r.motions_planned << " motions, " << r.roll_repairs << " repairs, ended "
            << r.roll_repair_miss_m * 1000.0 << " mm, " << r.roll_repair_miss_rad << " rad from the checked pose — "
            << r.plan.message << "\n";
  EXPECT_EQ(r.plan.status, PlanStatus::kSuccess) << r.plan.message;
  EXPECT_EQ(r.roll_repairs, 1);
  EXPECT_TRUE(r.roll_repaired);
  EXPECT_GT(std::abs(r.roll_repair_rad), 0.0);
  EXPECT_LE(std::abs(r.roll_repair_rad), o.roll_robustness_rad + 1e-12);
  EXPECT_TRUE(r.final_grasp.checked);
  EXPECT_TRUE(r.final_grasp.holds) << r.final_grasp.message;
  EXPECT_EQ(r.motions_planned, 1);
  ASSERT_EQ(r.attempts.size(), 1u);
  EXPECT_TRUE(r.attempts[0].repaired);
  EXPECT_NE(r.plan.message.find("roll repair"), std::string::npos) << r.plan.message;
  // It ends at the pose that was checked: the turn keeps the grasp centre and axis where the
  // failed motion ended, and the repair pulls the hand there (measured 0.9 mm, 0.014 rad).
  EXPECT_LT(r.roll_repair_miss_m, 0.002);
  EXPECT_LT(r.roll_repair_miss_rad, 0.03);
  // The repair's turns are checked ahead of its search on every core: on one thread the same
  // turn is found and the same motion planned.
  TaskMapPlanOptions one = o;
  one.threads = 1;
  const GraspPlanResult serial = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, one, planner);
  EXPECT_EQ(serial.roll_repair_rad, r.roll_repair_rad);
  EXPECT_EQ(serial.plan.cost, r.plan.cost);
  EXPECT_EQ(serial.final_grasp.quality, r.final_grasp.quality);

  o.roll_repair_weight = 0.0;  // off
  const GraspPlanResult plain = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, o, planner);
  std::cout << "not repaired: " << plain.motions_planned << " motions — " << plain.plan.message << "\n";
  EXPECT_EQ(plain.roll_repairs, 0);
  EXPECT_FALSE(plain.roll_repaired);
  EXPECT_GT(plain.motions_planned, 1);  // the first motion's final posture did not hold
}

// The detour term straightens the path; where it pulls every candidate's final posture off its
// grasp (here: weighted 1000 instead of 10), the candidates are planned again without it, and
// that is the plan returned: the one planned without the term from the start.
TEST(GraspPlannerTest, WhereTheDetourTermLosesEveryGraspItIsDropped) {
  auto map = std::make_shared<const TaskMap>(BasketMap());
  PlannerOptions heavy;
  heavy.weights.detour = 1000.0;
  const GraspPlanResult r = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, TaskMapPlanOptions{}, heavy);
  std::cout << r.motions_planned << " motions — " << r.plan.message << "\n";
  EXPECT_TRUE(r.detour_dropped);
  EXPECT_EQ(r.plan.status, PlanStatus::kSuccess) << r.plan.message;
  EXPECT_TRUE(r.final_grasp.holds) << r.final_grasp.message;
  EXPECT_EQ(r.plan.message.find("without the detour term"), 0u) << r.plan.message;
  PlannerOptions none;
  none.weights.detour = 0.0;
  const GraspPlanResult straight = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, TaskMapPlanOptions{}, none);
  EXPECT_FALSE(straight.detour_dropped);
  EXPECT_EQ(r.plan.cost, straight.plan.cost);
  EXPECT_EQ(r.final_grasp.quality, straight.final_grasp.quality);
  EXPECT_GT(r.motions_planned, straight.motions_planned);  // both rounds counted
  // At the default weight the grasp holds with the term: nothing dropped.
  const GraspPlanResult normal = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, TaskMapPlanOptions{}, PlannerOptions{});
  EXPECT_FALSE(normal.detour_dropped);
  EXPECT_TRUE(normal.final_grasp.holds) << normal.final_grasp.message;
}

// A final grasp that holds by less than repair_below_epsilon is repaired too, and the repair is
// kept only if it holds by more: near holds by 0.0362 at its first motion; asked for 0.001 more
// the planner turns it to where the check holds by that and optimizes again, and keeps the
// first motion, since the repaired one holds by less (measured); whatever it keeps holds by no
// less.
TEST(GraspPlannerTest, MarginalGraspsAreRepairedOnlyForTheBetter) {
  auto map = std::make_shared<const TaskMap>(BasketMap());
  TaskMapPlanOptions o;
  const GraspPlanResult plain = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, o, PlannerOptions{});
  ASSERT_EQ(plain.plan.status, PlanStatus::kSuccess) << plain.plan.message;
  ASSERT_TRUE(plain.final_grasp.holds);
  EXPECT_EQ(plain.roll_repairs, 0);
  o.repair_below_epsilon = -plain.final_grasp.quality + 0.001;  // just above what it holds by
  const GraspPlanResult r = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, o, PlannerOptions{});
  std::cout << "marginal: " << r.roll_repairs << " repairs, kept " << r.roll_repaired << " — " << r.final_grasp.message << "\n";
  EXPECT_EQ(r.plan.status, PlanStatus::kSuccess) << r.plan.message;
  EXPECT_EQ(r.roll_repairs, 1);
  EXPECT_TRUE(r.final_grasp.holds);
  EXPECT_LE(r.final_grasp.quality, plain.final_grasp.quality);  // −ε: no weaker
  if (!r.roll_repaired) {
    EXPECT_EQ(r.final_grasp.quality, plain.final_grasp.quality);
  }
  o.repair_below_epsilon = -1.0;
  EXPECT_EQ(PlanGrasp(MakeTaskMapProblem(Basket("near")), map, o, PlannerOptions{}).plan.status,
            PlanStatus::kInvalidOptions);
}

// A margin on ε: a force closure by less than TaskMapPlanOptions::min_grasp_epsilon does not
// count as holding (near holds by about 0.036).
TEST(GraspPlannerTest, FinalGraspsMustHoldByTheRequiredMargin) {
  auto map = std::make_shared<const TaskMap>(BasketMap());
  TaskMapPlanOptions o;
  o.min_grasp_epsilon = 0.5;
  o.max_fallbacks = 0;
  const GraspPlanResult r = PlanGrasp(MakeTaskMapProblem(Basket("near")), map, o, PlannerOptions{});
  EXPECT_EQ(r.plan.status, PlanStatus::kTargetNotReached) << r.plan.message;
  EXPECT_TRUE(r.final_grasp.force_closure) << r.final_grasp.message;
  EXPECT_FALSE(r.final_grasp.holds);
  EXPECT_NE(r.final_grasp.message.find("below the ε 0.5"), std::string::npos) << r.final_grasp.message;
  o.min_grasp_epsilon = -1.0;
  EXPECT_EQ(PlanGrasp(MakeTaskMapProblem(Basket("near")), map, o, PlannerOptions{}).plan.status,
            PlanStatus::kInvalidOptions);
}

// The map without its stored roll checks (as a map from before they were stored).
std::shared_ptr<const TaskMap> WithoutRollChecks(const TaskMap& map) {
  TaskMapHeader header = map.header();
  header.parameters.roll_check = TaskMapRollCheck{};
  std::vector<TaskMapSample> samples = map.samples();
  for (TaskMapSample& s : samples) s.holds_at_roll = -1;
  return std::make_shared<const TaskMap>(TaskMap::Create(header, samples, map.clusters()));
}

// The builder stores the roll checks with the map; the planner takes them instead of checking
// again. Its own check agrees but for grasps at a step boundary: the builder closes the hand on
// the object's URDF shapes, the planner on the scenario's, whose poses differ by rounding
// (5.6e-17 here), and a palm placed on an exact step of the sampler's 2 mm retraction may then
// end a step apart (measured: 10 of the 1000 samples' checks at +0.35 rad differ, 1 of the 48
// force-closure grasps' roll checks).
TEST(GraspPlannerTest, RollChecksStoredWithTheMapAreThePlannersCheck) {
  auto map = std::make_shared<const TaskMap>(BasketMap());
  const TaskMapRollCheck& stored = map->parameters().roll_check;
  EXPECT_EQ(stored.roll_rad, TaskMapPlanOptions{}.roll_robustness_rad);
  int checked = 0, holding = 0;
  for (const TaskMapSample& s : map->samples()) {
    checked += s.holds_at_roll >= 0;
    holding += s.holds_at_roll == 1;
    if (s.holds_at_roll >= 0) {
      EXPECT_LT(s.quality, 0.0) << "only force-closure grasps are checked";
    }
  }
  std::cout << checked << " grasps checked at build, " << holding << " hold at ±" << stored.roll_rad << " rad\n";
  EXPECT_GT(holding, 0);
  PlannerOptions options;
  options.max_iterations = 1;  // the candidates are chosen before the optimization
  TaskMapPlanOptions map_options;
  map_options.check_cache = std::make_shared<GraspCheckCache>();
  const GraspPlanResult from_map = PlanGrasp(MakeTaskMapProblem(Basket("far")), map, map_options, options);
  EXPECT_TRUE(from_map.roll_checks_from_map);
  EXPECT_EQ(from_map.roll_check_ms, 0.0);
  EXPECT_EQ(map_options.check_cache->Find(map, map_options.roll_robustness_rad), nullptr) << "nothing to keep";
  // The planner's own check of the same map without them.
  const auto bare = WithoutRollChecks(*map);
  const GraspPlanResult checked_now = PlanGrasp(MakeTaskMapProblem(Basket("far")), bare, map_options, options);
  EXPECT_FALSE(checked_now.roll_checks_from_map);
  EXPECT_GT(checked_now.roll_check_ms, 0.0);
  const auto flags = map_options.check_cache->Find(bare, map_options.roll_robustness_rad);
  ASSERT_NE(flags, nullptr);
  int differ = 0;
  for (int i = 0; i < map->num_samples(); ++i) {
    differ += ((*flags)[static_cast<size_t>(i)] != 0) != (map->samples()[static_cast<size_t>(i)].holds_at_roll == 1);
  }
  // The map's checks were made on the object's URDF shapes, the planner's on the scenario's
  // (the same shapes moved through the world frame, 1e-17 m apart): rounding decides none.
  EXPECT_EQ(differ, 0) << differ << " of " << checked << " checks differ";
  EXPECT_EQ(from_map.comfort_cluster, checked_now.comfort_cluster);
}

// Without stored roll checks they are kept in the cache: a second plan on the map finds them
// and plans the same.
TEST(GraspPlannerTest, RollChecksAreKeptWithTheMap) {
  auto map = WithoutRollChecks(BasketMap());
  TaskMapPlanOptions map_options;
  map_options.check_cache = std::make_shared<GraspCheckCache>();
  PlannerOptions options;
  options.max_iterations = 1;  // the candidates are chosen before the optimization
  EXPECT_EQ(map_options.check_cache->Find(map, map_options.roll_robustness_rad), nullptr);
  const GraspPlanResult first = PlanGrasp(MakeTaskMapProblem(Basket("far")), map, map_options, options);
  const auto flags = map_options.check_cache->Find(map, map_options.roll_robustness_rad);
  ASSERT_NE(flags, nullptr);
  EXPECT_EQ(static_cast<int>(flags->size()), map->num_samples());
  int robust = 0;
  for (const char f : *flags) robust += f != 0;
  std::cout << robust << " of " << map->num_samples() << " grasps hold at ±"
            << map_options.roll_robustness_rad << " rad\n";
  EXPECT_GT(robust, 0);
  EXPECT_GT(first.roll_check_ms, 0.0);
  const GraspPlanResult again = PlanGrasp(MakeTaskMapProblem(Basket("far")), map, map_options, options);
  EXPECT_EQ(again.roll_check_ms, 0.0) << "found in the cache";
  EXPECT_EQ(again.comfort_cluster, first.comfort_cluster);
  ASSERT_EQ(again.clusters.size(), first.clusters.size());
  for (size_t c = 0; c < first.clusters.size(); ++c) {
    EXPECT_EQ(again.clusters[c].representative, first.clusters[c].representative);
  }
  EXPECT_EQ(map_options.check_cache->Find(std::make_shared<const TaskMap>(*map), 0.35), nullptr)
      << "another map (even an equal copy) is not this one";
}

TEST(GraspPlannerTest, ComfortChoiceChangesWithThePlacement) {
  auto map = std::make_shared<const TaskMap>(BasketMap());
  PlannerOptions options;
  options.max_iterations = 1;  // the comfort choice is made before the optimization
  std::map<std::string, int> choice;
  for (const char* placement : {"near", "far", "left"}) {
    const GraspPlanResult r = PlanGrasp(MakeTaskMapProblem(Basket(placement)), map, TaskMapPlanOptions{}, options);
    ASSERT_GE(r.comfort_cluster, 0) << placement << ": " << r.plan.message;
    choice[placement] = r.comfort_cluster;
    std::cout << placement << ": comfort chooses cluster " << r.comfort_cluster << "\n";
  }
  // As in the paper's Fig. 7 the handle changes with the placement: far in front the top bar,
  // at left the right bar. (Near, where the side bar was chosen before the candidates had to
  // hold at any roll about the grasp axis, the top bar is now as comfortable.)
  EXPECT_NE(choice["far"], choice["left"]);
}

TEST(GraspPlannerTest, BadInputIsAStatusNotACrash) {
  PlannerOptions options;
  const PlanningProblem problem = MakeTaskMapProblem(Basket("near"));
  GraspPlanResult r = PlanGrasp(problem, nullptr, TaskMapPlanOptions{}, options);
  EXPECT_EQ(r.plan.status, PlanStatus::kInvalidInput);
  EXPECT_NE(r.plan.message.find("task map"), std::string::npos);
  TaskMapPlanOptions bad;
  bad.kernel_width = -1.0;
  r = PlanGrasp(problem, std::make_shared<const TaskMap>(BasketMap()), bad, options);
  EXPECT_EQ(r.plan.status, PlanStatus::kInvalidOptions);
  EXPECT_NE(r.plan.message.find("kernel_width"), std::string::npos);
  // A map whose every grasp is an outlier has no cluster to reach.
  ClusteringOptions huge = BasketMap().parameters().clustering;
  huge.min_cluster_size = 100000;
  r = PlanGrasp(problem, std::make_shared<const TaskMap>(ClusterTaskMapByContacts(BasketMap(), huge)), TaskMapPlanOptions{}, options);
  EXPECT_EQ(r.plan.status, PlanStatus::kTargetOutOfReach);
  EXPECT_NE(r.plan.message.find("no cluster"), std::string::npos) << r.plan.message;
  // A start in collision is that, as with a fixed target (the comfort IK called it an
  // unreachable grasp: "the goal posture penetrates …").
  PlanningProblem walked = problem;
  walked.q_start[walked.scenario->model.DofIndex("base_x")] += 0.5;  // into the table
  r = PlanGrasp(walked, std::make_shared<const TaskMap>(BasketMap()), TaskMapPlanOptions{}, options);
  EXPECT_EQ(r.plan.status, PlanStatus::kStartInCollision) << r.plan.message;
  EXPECT_NE(r.plan.message.find("start posture penetrates"), std::string::npos) << r.plan.message;
}

}  // namespace
}  // namespace fg::planning

