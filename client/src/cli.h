#pragma once
// The `fluentgrasp` command line: one function per subcommand, each returning an exit code.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "finite_range.h"

namespace fg::cli {

/// The shared-memory segment of a command's DDS client that sends at most `cloud_bytes` of
/// point cloud: 4 MiB for the small samples, plus twice the cloud (the profile's 32 MiB is
/// touched whole at start-up, about 90 ms; see client::ClientOptions::shm_segment_bytes).
inline std::uint32_t SegmentFor(std::size_t cloud_bytes) {
  const std::size_t bytes = (std::size_t{4} << 20) + 2 * cloud_bytes;
  return static_cast<std::uint32_t>(std::min<std::size_t>(bytes, std::size_t{1} << 31));
}

/// Options of `fluentgrasp models`.
struct ModelsCommand {
  std::string scenario = "paper-basket";
  std::string placement = "near";
  std::string urdf;          // a user's URDF instead of a scenario
  bool floating_base = false;
  bool json = false;
};
void AddModelsCommand(CLI::App* app, ModelsCommand* options);
int RunModels(const ModelsCommand& options);

/// Help texts of --scenario and --placement: the scenarios and each one's placements
/// (models::ScenarioNames, models::ScenarioPlacements).
std::string ScenarioHelp();
std::string PlacementHelp();

}  // namespace fg::cli

namespace fg::cli {

/// Options of `fluentgrasp plan`: asks a running fluentgrasp-service, or with --local runs
/// the planner in this process; both print the same JSON.
struct PlanCommand {
  std::string scenario = "paper-basket";
  std::string placement = "near";
  std::string optimizer = "lbfgs";
  std::string gradient = "exact";
  int max_iterations = 150;
  int num_attractors = 12;     // K attractors along the movement
  double duration_s = 3.0;     // the movement's time [s]
  double tolerance = -1.0;     // --local: the planner's convergence tolerance; < 0 = its default
  double absolute_tolerance = -1.0;  // --local: the same, absolute; < 0 = its default
  int coarse_factor = 0;       // --local: the coarse stage's step factor; 0 = the default
  double time_budget_s = 10.0;
  bool local = false;
  int domain = 0;              // DDS domain id
  std::string profile;         // Fast DDS XML profile file
  double wait_s = 5.0;         // for the service to be matched
  bool json = false;
  bool history = false;
  bool progress = true;        // a progress bar on stderr (not with --json)
  std::string trajectory_csv;  // write q_t per step
  std::string goal = "taskmap";  // "taskmap" or "fixed"
  bool all_clusters = false;
  std::string taskmap_dir;     // --local: the task-map store; empty = the default
  std::string cloud;           // a PCD or PLY file of the scene, perceived by the service
  std::string cloud_frame = "camera";  // the scenario body whose frame the cloud's points are in
  std::vector<double> hint;    // X,Y,Z [m] in the world, near the object to grasp
  std::vector<std::string> start;  // NAME=VALUE [rad or m]: start coordinates (the rest: the scenario's)
  std::string robot_file;      // a robot description: plan for it in the --cloud's scene (scenario "perceived")
  std::vector<std::string> weights;  // NAME=VALUE: cost-term weights overriding the planner's
};
void AddPlanCommand(CLI::App* app, PlanCommand* options);
int RunPlan(const PlanCommand& options);

}  // namespace fg::cli

namespace fg::cli {

/// Options of `fluentgrasp perceive`: a point cloud file to the support plane and the
/// objects on it (fg::perception).
struct PerceiveCommand {
  std::string cloud;                // a PCD or PLY file, points in the sensor frame
  std::vector<double> hint;         // X,Y,Z [m], world: the target is the object nearest it
  std::vector<double> sensor_pose;  // x,y,z [m], roll,pitch,yaw [rad]: the sensor in the world
  bool json = false;
};
void AddPerceiveCommand(CLI::App* app, PerceiveCommand* options);
int RunPerceive(const PerceiveCommand& options);

}  // namespace fg::cli

namespace fg::cli {

/// Options of `fluentgrasp taskmap build|list|show`: the task-map store (fg::planning).
struct TaskMapCommand {
  std::string action;        // "build", "list" or "show"
  std::string object = "basket";
  std::string hand = "humanoid";  // build: the hand that grasps, "humanoid" (right) or "arm7"
  std::string signature;     // show: instead of --object
  std::string directory;     // the store; empty = the default (DefaultTaskMapDirectory)
  int samples = 1000;
  unsigned seed = 1;
  int threads = 0;
  bool force = false;        // build even if the store has a map
  bool json = false;
  bool progress = true;
  bool list_samples = false;  // show: every sample too
  std::string linkage = "ward";  // build: clustering (defaults: planning::DefaultTaskMapClustering)
  std::string feature = "contacts";  // contacts | hand-pose
  double cut_m = 0.0;                // 0: in the hierarchy's largest gap
  double axis_weight = 0.15 * 0.15;  // weight of the line (contacts) or hand axis (hand-pose) [m²]
  int min_cluster_size = 10;
  double soft_finger_m = 0.0;  // build: torsional friction γ of the contacts
  double contact_tolerance_m = 0.002;  // build: a finger segment this close touches
};
void AddTaskMapCommand(CLI::App* app, TaskMapCommand* options);
int RunTaskMap(const TaskMapCommand& options);

}  // namespace fg::cli

namespace fg::cli {

/// Options of `fluentgrasp status`: the live services (from their heartbeats) and robots on a
/// DDS domain.
struct StatusCommand {
  int domain = 0;
  std::string profile;
  double wait_s = 2.0;   // listen this long for heartbeats and robot states
  bool json = false;
};
void AddStatusCommand(CLI::App* app, StatusCommand* options);
int RunStatus(const StatusCommand& options);

}  // namespace fg::cli
