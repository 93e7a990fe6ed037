#pragma once
// One planning job of the service, in the planner's terms: what a PlanRequest asks for after
// the DDS adapter has checked its structure (sizes, finite values, strings), and what comes
// back. No wire type appears here; request_translation.h and reply_translation.h convert.

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fg/models/robot_description.h"
#include "fg/planning/grasp_planner.h"
#include "fg/planning/planner.h"

namespace fg::service {

/// The outcome of a job: the planner's statuses, then the service's own.
enum class JobStatus {
  kSuccess,
  kTimeout,
  kNotConverged,
  kTargetNotReached,
  kInCollision,
  kStartInCollision,
  kTargetOutOfReach,
  kInvalidOptions,
  kInvalidInput,
  kCancelled,
  kMalformedRequest,  ///< the request's structure is broken (sizes, NaN, empty id, cloud)
  kInvalidRequest,    ///< well-formed, but names something the service does not know
  kBusy,              ///< the queue is full
  kInternalError,     ///< a bug: an exception escaped the planner or the adapter
  kShuttingDown,      ///< the service stopped before the job ran
};
const char* ToString(JobStatus status);
JobStatus FromPlanStatus(planning::PlanStatus status);

using Clock = std::chrono::steady_clock;

/// An object of the scenario moved to a pose in the world frame.
struct ObjectPlacement {
  std::string name;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
};

/// A request's point cloud as it came (little-endian bytes, FLOAT32 x, y, z at the given
/// offsets), checked: every size consistent, at least one finite point.
struct SceneCloud {
  std::string frame_id;
  int width = 0, height = 0;
  int point_step = 0, row_step = 0;  ///< [bytes]
  int offset[3] = {0, 0, 0};         ///< of x, y, z in a point [bytes]
  std::vector<std::uint8_t> data;    ///< row_step × height bytes
  int finite_points = 0;
  /// The finite points, 3 × finite_points [m], in the cloud's frame C.
  Eigen::Matrix3Xf FinitePoints() const;
};

/// The scenario of a described robot (PlanJob::robot, JobRunner::AddRobot) in the scene its
/// camera saw: the request's cloud, the object nearest its target hint.
inline constexpr const char* kPerceivedScenario = "perceived";

struct PlanJob {
  std::string request_id;
  std::string client_id;
  std::string robot;      ///< "" = the scenario's
  std::string robot_digest;  ///< the requester's RobotDescription::digest; "" = unchecked
  std::string scenario;   ///< non-empty
  std::string placement;  ///< non-empty
  std::vector<ObjectPlacement> objects;
  std::optional<SceneCloud> cloud;
  /// Explicit target: task component names, goal values and weights (same sizes; weights
  /// may be empty).
  std::vector<std::string> target_components;
  Eigen::VectorXd target_values, target_weights;
  std::optional<Eigen::Vector3d> target_hint_W;  ///< [m] world frame
  /// Start: named coordinates (then start_q has one value per name), or all of them in
  /// model order (names empty), or the scenario's (both empty).
  std::vector<std::string> start_dof_names;
  Eigen::VectorXd start_q;
  planning::PlannerOptions options;  ///< time_budget_s counts from `received`
  /// The grasp from the object's task map (default) or the scenario's reference grasp;
  /// explicit target components are always a fixed target.
  bool use_task_map = true;
  bool all_clusters = false;
  bool progress = false;
  Clock::time_point received = Clock::now();  ///< the request taken from the reader
  Clock::time_point accepted = received;      ///< checked and converted, queued
};

struct StageTime {
  std::string stage;
  double ms = 0.0;
};

struct JobOutcome {
  JobStatus status = JobStatus::kInternalError;
  std::string message;
  std::string scenario, placement, robot;
  planning::PlanResult result;         ///< meaningful when the planner ran
  bool planned = false;                ///< the planner ran
  std::vector<std::string> dof_names;  ///< rows of result.q_trajectory
  std::vector<std::string> target_components;
  int num_attractors = 0;
  double duration_s = 0.0;
  bool cache_hit = false;
  std::vector<StageTime> timings_ms;
  /// With a task map: the grasp chosen and every cluster's outcome.
  std::optional<planning::GraspPlanResult> grasp;
  std::string taskmap_signature;
  bool taskmap_hit = false;
  double taskmap_build_ms = 0.0;
  /// With a cloud: what perception made of it (fg::perception), seen from the scenario's body
  /// named by the cloud's frame at the start posture.
  struct Perception {
    std::string status;   ///< PerceptionStatus name ("success", "no_plane", ...)
    std::string message;
    double table_height_m = 0.0;
    int num_objects = 0;
    bool target_found = false;
    std::string target_primitive;
    Eigen::Vector3d target_center_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d target_dims_m = Eigen::Vector3d::Zero();
    std::string target_signature;
    std::string target_alternative_signature;  ///< of a close choice's other primitive, or ""
    double target_offset_m = 0.0;  ///< perceived target centre to the modelled object's
    int obstacle_voxels = 0;
    /// Obstacle cells the scene model does not explain (3 cm outside every modelled shape's
    /// box): added to this request's collision model, watched by the hand and forearm.
    int unmodelled_voxels = 0;
    double time_ms = 0.0;
  };
  std::optional<Perception> perception;
};

/// An outcome without a plan (rejections, errors).
JobOutcome Rejection(JobStatus status, std::string message);

class SceneCache;
class TaskMapCache;

/// Runs jobs: builds (or fetches) the scene, turns the job into a planning problem, plans.
/// Thread-safe; one per service, shared by the workers.
class JobRunner {
 public:
  /// `cache` and `task_maps` must outlive the runner.
  JobRunner(SceneCache* cache, TaskMapCache* task_maps);

  /// Never throws: every problem becomes a status and message. `cancel` is polled once per
  /// iteration; `progress` is called per iteration.
  JobOutcome Run(const PlanJob& job, const planning::CancelCallback& cancel,
                 const planning::ProgressCallback& progress) const;

  /// A robot given by a description file, for scenario kPerceivedScenario (before any Run;
  /// a robot of the same name is replaced).
  void AddRobot(std::shared_ptr<const models::RobotDescription> robot);
  std::vector<std::string> RobotNames() const;

 private:
  std::map<std::string, std::shared_ptr<const models::RobotDescription>> robots_;
  SceneCache* cache_;
  TaskMapCache* task_maps_;
  /// The maps' roll checks, kept with the maps (shared by the workers).
  std::shared_ptr<planning::GraspCheckCache> grasp_checks_ = std::make_shared<planning::GraspCheckCache>();
};

}  // namespace fg::service
