// The second robot in planning: the arm7's three-finger hand samples force-closure grasps of
// the mug, and the planner reaches the arm7 scenarios' reference grasp, over the obstacle
// where the straight reach runs into it.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>

#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "fg/models/scenario.h"
#include "fg/models/urdf_loader.h"
#include "fg/planning/grasp_planner.h"
#include "fg/planning/grasp_sampler.h"
#include "fg/planning/planner.h"
#include "fg/planning/task_map_builder.h"

namespace fg::planning {
namespace {

std::shared_ptr<const models::Scenario> Arm7(const char* object, const char* placement) {
  return std::make_shared<const models::Scenario>(models::MakeArm7Scenario(object, placement));
}

TEST(Arm7Test, ScenarioNamesTheArm7Hand) {
  const HandSpec hand = ScenarioHandSpec(*Arm7("mug", "near"));
  const HandSpec arm7 = Arm7Hand();
  EXPECT_EQ(hand.name, arm7.name);
  EXPECT_EQ(hand.urdf, arm7.urdf);
  EXPECT_EQ(hand.root_link, arm7.root_link);
  EXPECT_EQ(hand.palm_link, arm7.palm_link);
  EXPECT_EQ(hand.finger_dof, arm7.finger_dof);
  EXPECT_EQ(hand.palm_body, arm7.palm_body);
  EXPECT_EQ(hand.grasp_point_H, arm7.grasp_point_H);  // the point of the scenario's hand task
  EXPECT_NE(arm7.grasp_point_H, HumanoidRightHand().grasp_point_H);
  const HandSpec humanoid = ScenarioHandSpec(models::MakePaperBasketScenario("near"));
  EXPECT_EQ(humanoid.name, HumanoidRightHand().name);
  EXPECT_EQ(humanoid.grasp_point_H, HumanoidRightHand().grasp_point_H);
}

// A map built for the arm7 hand keeps roll checks about the arm7's grasp centre, so the grasp
// planner reads them instead of checking at its first request (they were about the humanoid's).
TEST(Arm7Test, TaskMapRollChecksAreTheArm7PlannersOwn) {
  TaskMapBuildOptions build = TaskMapBuildOptionsFor(Arm7Hand());
  build.sampler.num_samples = 200;
  build.clustering.min_cluster_size = 5;
  auto map = std::make_shared<const TaskMap>(BuildTaskMap(Arm7Hand(), ModelObjectTaskMapSpec("mug"), build));
  EXPECT_EQ(map->parameters().roll_check.point_H, Arm7Hand().grasp_point_H);
  int checked = 0;
  for (const TaskMapSample& sample : map->samples()) checked += sample.holds_at_roll >= 0;
  EXPECT_GT(checked, 0);
  PlannerOptions options;
  options.max_iterations = 1;  // the candidates are chosen before the optimization
  const GraspPlanResult r = PlanGrasp(MakeTaskMapProblem(Arm7("mug", "near")), map, TaskMapPlanOptions{}, options);
  EXPECT_TRUE(r.roll_checks_from_map) << r.plan.message;
  EXPECT_EQ(r.roll_check_ms, 0.0);
  // A stored map checked about another centre does not fit these options: rebuilt.
  TaskMapBuildOptions humanoid_centre = build;
  humanoid_centre.grasp_point_H = HumanoidRightHand().grasp_point_H;
  std::string why;
  EXPECT_FALSE(TaskMapFits(*map, humanoid_centre, &why));
  EXPECT_NE(why.find("grasp centre"), std::string::npos) << why;
  EXPECT_TRUE(TaskMapFits(*map, build, &why)) << why;
  // Nor one of another hand of the same name, or sampled with other contact settings (a
  // `taskmap build --contact-tolerance 0.05` map was the service's from then on).
  TaskMapBuildOptions other_hand = build;
  other_hand.hand_digest ^= 1;
  EXPECT_FALSE(TaskMapFits(*map, other_hand, &why));
  EXPECT_NE(why.find("another hand"), std::string::npos) << why;
  TaskMapBuildOptions other_contacts = build;
  other_contacts.sampler.contact_tolerance_m = 0.05;
  EXPECT_FALSE(TaskMapFits(*map, other_contacts, &why));
  EXPECT_NE(why.find("sampler settings"), std::string::npos) << why;
}

// Grasps too few for a cluster of the clustering's minimum size make no map (one was stored
// and every later plan of the object failed on it with "no cluster").
TEST(Arm7Test, TooFewGraspsForAClusterMakeNoMap) {
  TaskMapBuildOptions build = TaskMapBuildOptionsFor(Arm7Hand());
  build.sampler.num_samples = 5;  // < min_cluster_size 10
  try {
    BuildTaskMap(Arm7Hand(), ModelObjectTaskMapSpec("mug"), build);
    ADD_FAILURE() << "a map of 5 grasps was made";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too few grasps for a task map"), std::string::npos) << e.what();
  }
}

// More grasps than the clustering's linkage takes are refused before any is sampled (the build
// failed after sampling them all: 24 s for 10 001, minutes for 100 000); single linkage takes them.
TEST(Arm7Test, MoreGraspsThanTheClusteringTakesAreRefusedFirst) {
  TaskMapBuildOptions build = TaskMapBuildOptionsFor(Arm7Hand());
  ASSERT_NE(build.clustering.linkage, Linkage::kSingle);
  build.sampler.num_samples = kMaxPointsForMatrixLinkage + 1;
  int progress_calls = 0;
  try {
    BuildTaskMap(Arm7Hand(), ModelObjectTaskMapSpec("mug"), build, [&](int, int) { ++progress_calls; });
    ADD_FAILURE() << "a map of " << build.sampler.num_samples << " grasps was made";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be clustered with"), std::string::npos) << e.what();
  }
  EXPECT_EQ(progress_calls, 0) << "it sampled first";
  const std::vector<models::Shape> box = {models::Shape::Box(Eigen::Vector3d(0.06, 0.1, 0.16))};
  EXPECT_THROW(BuildTaskMap(Arm7Hand(), box, "box:60x100x160@10mm", build), InputError);
}

// The hand's digest sees the hand's own links (a longer finger) and nothing else of its file
// (the arm's links, comments), nor where the file is.
TEST(Arm7Test, HandDigestSeesTheHandAndOnlyTheHand) {
  std::ifstream in(Arm7Hand().urdf);
  const std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(urdf.empty());
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("fg_hand_digest_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  auto digest_of = [&](const std::string& text, const std::string& name) {
    const std::filesystem::path file = dir / name;
    std::ofstream(file) << text;
    HandSpec hand = Arm7Hand();
    hand.urdf = file.string();
    return HandDigest(hand);
  };
  const std::uint64_t original = HandDigest(Arm7Hand());
  EXPECT_EQ(digest_of(urdf, "copy.urdf"), original);
  // The arm's first mass and a comment changed: the same hand.
  std::string arm_edit = urdf;
  const size_t mass = arm_edit.find("<mass value=\"");
  ASSERT_NE(mass, std::string::npos);
  arm_edit.insert(mass + 13, "1");
  arm_edit.insert(arm_edit.find("<robot"), "<!-- edited -->\n");
  EXPECT_LT(mass, urdf.find("<link name=\"hand\""));  // (the edit is outside the hand)
  EXPECT_EQ(digest_of(arm_edit, "arm_edit.urdf"), original);
  // A distal finger segment's collision cylinder 1 cm longer: another hand.
  std::string finger_edit = urdf;
  const size_t link = finger_edit.find("<link name=\"finger_1_distal\">");
  const size_t collision = finger_edit.find("<collision", link);
  const size_t length = finger_edit.find("length=\"0.04\"", collision);
  ASSERT_TRUE(link != std::string::npos && collision != std::string::npos && length != std::string::npos);
  finger_edit.replace(length, std::string("length=\"0.04\"").size(), "length=\"0.05\"");
  EXPECT_NE(digest_of(finger_edit, "finger_edit.urdf"), original);
  // The same segment's collision a mesh file: edited in place under its name (a longer
  // segment), the URDF unchanged, another hand.
  auto write_mesh = [&](double length) {
    std::ofstream obj(dir / "distal.obj");
    for (const double z : {0.0, length}) {
      obj << "v -0.01 -0.01 " << z << "\nv 0.01 -0.01 " << z << "\nv 0.01 0.01 " << z << "\nv -0.01 0.01 " << z << "\n";
    }
    obj << "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  };
  std::string mesh_edit = urdf;
  const size_t cylinder = mesh_edit.find("<cylinder", collision);
  const size_t end = mesh_edit.find("/>", cylinder);
  ASSERT_TRUE(cylinder != std::string::npos && end != std::string::npos);
  mesh_edit.replace(cylinder, end + 2 - cylinder, "<mesh filename=\"distal.obj\"/>");
  write_mesh(0.04);
  const std::uint64_t with_mesh = digest_of(mesh_edit, "mesh_edit.urdf");
  EXPECT_NE(with_mesh, original);
  EXPECT_EQ(digest_of(mesh_edit, "mesh_edit.urdf"), with_mesh);
  write_mesh(0.05);
  // (A modification time the file system tells apart from the first.)
  std::filesystem::last_write_time(dir / "distal.obj",
                                   std::filesystem::last_write_time(dir / "distal.obj") + std::chrono::seconds(2));
  EXPECT_NE(digest_of(mesh_edit, "mesh_edit.urdf"), with_mesh);
  std::filesystem::remove_all(dir);
}

// Sampling the mug with the arm7 hand (seed 1, 200 grasps): most attempts give a grasp (the
// palm touches and a finger closes on the mug), many of them force closure, and the map of them
// clusters.
TEST(Arm7Test, HandSamplesForceClosureGraspsOfTheMug) {
  GraspSamplerOptions o;
  o.num_samples = 200;
  o.max_attempts = 2000;
  const GraspSamplingResult r = SampleGrasps(Arm7Hand(), models::ModelPath("mug"), o);
  ASSERT_EQ(static_cast<int>(r.samples.size()), o.num_samples);
  int closures = 0;
  for (const GraspSample& s : r.samples) {
    closures += s.quality.force_closure() ? 1 : 0;
    EXPECT_GE(s.contacts.size(), 2u);
    EXPECT_GT(std::count(s.contact_bodies.begin(), s.contact_bodies.end(), "hand"), 0) << "no palm contact";
    EXPECT_GT(s.finger, 0.0);
    EXPECT_LT(s.finger, 1.4);
  }
  const double valid = static_cast<double>(r.samples.size()) / r.attempts;
  const double closure = static_cast<double>(closures) / r.samples.size();
  std::cout << "arm7 hand on the mug: " << r.samples.size() << " grasps of " << r.attempts << " attempts ("
            << valid << "), force closure " << closure << "\n";
  EXPECT_GT(valid, 0.4);
  EXPECT_GT(closure, 0.4);

  TaskMapBuildOptions build;
  build.sampler = o;
  const TaskMap map = MakeTaskMap(Arm7Hand(), "model:mug", r, build);
  EXPECT_EQ(map.hand_name(), "arm7_hand");
  EXPECT_GE(map.num_clusters(), 1);
}

void ExpectReached(const PlanResult& r) {
  std::cout << ToString(r.status) << ": " << r.message << "\n  " << r.iterations << " iterations, "
            << r.plan_time_ms << " ms\n";
  EXPECT_EQ(r.status, PlanStatus::kSuccess) << r.message;
  EXPECT_GT(r.min_clearance_m, 0.0) << r.min_clearance_pair;
  EXPECT_LT(r.target_error, 0.01);
  EXPECT_EQ(r.attractors.rows(), 5);
}

TEST(Arm7Test, FixedTargetPlanReachesTheMug) {
  const PlanResult r = Plan(MakeHandleTargetProblem(Arm7("mug", "near")), PlannerOptions{});
  ExpectReached(r);
}

// With the wall across the reach the straight initialization runs into it; the optimized motion
// comes over it, the palm pointing down onto the mug at the end (the reference grasp's approach
// is horizontal; 23° down measured), and reaches the grasp collision-free.
TEST(Arm7Test, FixedTargetPlanComesOverTheObstacle) {
  const auto scenario = Arm7("mug", "near-obstacle");
  const PlanResult r = Plan(MakeHandleTargetProblem(scenario), PlannerOptions{});
  ExpectReached(r);
  ASSERT_FALSE(r.history.empty());
  EXPECT_LT(r.history.front().min_clearance_m, 0.0) << "the straight reach should run into the wall";
  models::KinematicState state(scenario->model);
  state.Update(r.q_trajectory.rightCols(1));
  const Eigen::Vector3d approach_W = state.X_WB(scenario->hand).linear().col(2);
  std::cout << "  final approach " << approach_W.transpose() << "\n";
  EXPECT_LT(approach_W.z(), -0.25) << "the palm should come down onto the mug over the wall";
}

// Box, left, behind the wall: the motion from the most comfortable cluster ends 1.3 cm from the
// map's nearest sample (beyond the manifold tolerance), where the hand holds the box with force
// closure by the grasp check; the check decides, so the plan succeeds (it used to fail as "off
// the map" in every run of the evaluation).
TEST(Arm7Test, GraspThatHoldsOffTheMapSucceeds) {
  auto map = std::make_shared<const TaskMap>(
      BuildTaskMap(Arm7Hand(), ModelObjectTaskMapSpec("box"), TaskMapBuildOptionsFor(Arm7Hand())));
  const GraspPlanResult r = PlanGrasp(MakeTaskMapProblem(Arm7("box", "left-obstacle")), map, TaskMapPlanOptions{},
                                      PlannerOptions{});
  std::cout << ToString(r.plan.status) << ": " << r.plan.message << "\n";
  EXPECT_EQ(r.plan.status, PlanStatus::kSuccess) << r.plan.message;
  ASSERT_TRUE(r.final_grasp.checked);
  EXPECT_TRUE(r.final_grasp.force_closure) << r.final_grasp.message;
  EXPECT_GT(r.plan.min_clearance_m, 0.0) << r.plan.min_clearance_pair;
  if (r.map_distance > TaskMapPlanOptions{}.manifold_tolerance) {
    EXPECT_NE(r.plan.message.find("off the map"), std::string::npos) << r.plan.message;
  }
}

}  // namespace
}  // namespace fg::planning
