#pragma once
/// @file
/// fg::client — plan grasp-and-reach motions with a running fluentgrasp-service over DDS.
///
///   fg::client::PlanningClient client;              // one DDS participant
///   if (!client.WaitForService(std::chrono::seconds(5))) { ... no service ... }
///   fg::client::ClientPlanRequest request;          // paper-basket, near, defaults
///   std::future<fg::client::ClientPlanReply> f = client.Plan(request, std::chrono::seconds(30));
///   fg::client::ClientPlanReply reply = f.get();    // always resolves, see ReplyStatus
///
/// Every future resolves exactly once: with the service's reply, or with a client-side status
/// (the service was lost, no service, no reply in time, the client closed). Only plain C++ and
/// Eigen types appear here; the wire types stay inside the client's DDS adapter.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fg::client {

/// Why a plan ended, or why there is none.
enum class ReplyStatus {
  // From the planner (fg::planning::PlanStatus)
  kSuccess,
  kTimeout,  ///< the request's time budget ran out; best so far returned
  kNotConverged,
  kTargetNotReached,
  kInCollision,
  kStartInCollision,
  kTargetOutOfReach,
  kInvalidOptions,
  kInvalidInput,
  kCancelled,
  // From the service
  kMalformedRequest,  ///< sizes, NaN, empty id, a broken cloud; the message names the field
  kInvalidRequest,    ///< unknown scenario, placement, robot, object, DoF or task component
                      ///< (and, from this client, a request id that is pending here already)
  kBusy,              ///< all workers busy and the queue full: retry later
  kInternalError,
  kShuttingDown,
  // From the client
  kServiceLost,    ///< the service that had the request died or left (liveliness lost)
  kNoService,      ///< no live service was matched when the request was made
  kReplyTimeout,   ///< no reply within the timeout given to Plan()
  kClientClosed,   ///< the client was destroyed before the reply came
  kSendFailed,     ///< the request could not be written
  kProtocolError,  ///< a reply that does not fit its request (a bug)
};
/// "success", "timeout", ..., "service_lost", "no_service", "reply_timeout", ... (snake case).
const char* ToString(ReplyStatus status);

/// A point cloud in the layout of sensor_msgs/PointCloud2, byte for byte (see MakeXyzCloud()).
struct PointCloud {
  struct Field {
    std::string name;           ///< "x", "y", "z", ...
    std::uint32_t offset = 0;   ///< bytes from the start of a point
    std::uint8_t datatype = 7;  ///< sensor_msgs PointField constants: 7 = FLOAT32
    std::uint32_t count = 1;
  };
  std::string frame_id;
  std::int32_t stamp_sec = 0;
  std::uint32_t stamp_nanosec = 0;
  std::uint32_t height = 1;
  std::uint32_t width = 0;
  std::vector<Field> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;  ///< bytes per point
  std::uint32_t row_step = 0;    ///< bytes per row
  std::vector<std::uint8_t> data;
  bool is_dense = false;
};

/// An unorganized (height 1) cloud of FLOAT32 x, y, z (point_step 16, as ROS 2 drivers pad)
/// from the columns of `p_C` (3 × N, metres, in frame `frame_id`).
PointCloud MakeXyzCloud(const Eigen::Ref<const Eigen::Matrix3Xf>& p_C, const std::string& frame_id);

/// A scenario object (a body fixed to the world, e.g. "basket") moved to a pose.
struct ObjectPose {
  std::string name;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  ///< object O in world W
};

struct PlanRequestOptions {
  double time_budget_s = 10.0;      ///< wall clock from the request's arrival [s], (0, 600]
  int max_iterations = 150;         ///< [1, 100000]
  std::string optimizer = "lbfgs";  ///< "lbfgs" or "rprop"
  std::string gradient = "exact";   ///< "exact" or "first_order"
  int num_attractors = 12;          ///< K, [1, 100]
  double duration_s = 3.0;          ///< movement time [s], (0, 60]
  /// "taskmap": the grasp is chosen from the object's task map with the motion (paper §III-C);
  /// "fixed": the scenario's reference grasp (or the request's explicit target) as the target.
  std::string goal = "taskmap";
  bool all_clusters = false;        ///< optimize from every reachable cluster, keep the best
  /// The planner's convergence test and coarse stage (fg::planning::PlannerOptions); 0 = its
  /// default (tolerance 0.01, absolute 0.1, coarse factor 5; a factor of 1 = no coarse stage).
  double tolerance = 0.0;           ///< [0, 1]
  double absolute_tolerance = 0.0;  ///< ≥ 0 [cost units]
  int coarse_factor = 0;            ///< [0, 100]
  /// Cost-term weights overriding the planner's (fg::planning::CostWeights), by name: target,
  /// collision, joint_limits, length, final_velocity, detour; each ≥ 0.
  std::vector<std::pair<std::string, double>> weights;
};

/// What to plan. The defaults ask for the paper's scenario, basket near the robot, the
/// scenario's reference grasp, from its start posture. The client checks nothing here: the
/// service validates every field and answers with the offending one named.
struct ClientPlanRequest {
  std::string request_id;  ///< "" = the client makes a unique one
  std::string robot;       ///< "" = the scenario's robot
  /// With a described robot: its RobotDescription::digest, checked by the service against its
  /// own description of the robot ("" = not checked).
  std::string robot_digest;
  std::string scenario = "paper-basket";
  std::string placement = "near";  ///< "near", "far", "left"
  std::vector<ObjectPose> objects;
  std::optional<PointCloud> cloud;
  /// Explicit target: task component names (ClientPlanReply::task_layout, e.g.
  /// "hand_position.x"), one goal value each, optional weights (empty = 1 each).
  std::vector<std::string> target_components;
  Eigen::VectorXd target_values;
  Eigen::VectorXd target_weights;
  /// Or a point [m] in the world frame near the object to grasp.
  std::optional<Eigen::Vector3d> target_hint_W;
  /// Start: the named DoF set (one value each, the rest as the scenario has them), or every
  /// DoF in model order (names empty), or the scenario's start posture (both empty).
  std::vector<std::string> start_dof_names;
  Eigen::VectorXd q_start;
  PlanRequestOptions options;
};

struct IterationRecord {
  int iteration = 0;
  double total = 0.0;
  std::vector<double> terms;  ///< in the order of ClientPlanReply::term_names
  double time_ms = 0.0;
  bool coarse = false;           ///< an iteration of the coarse stage
  double min_clearance_m = 0.0;  ///< this iteration's motion (see fg::planning::IterationRecord)
  double target_error = 0.0;
  double limit_excess = 0.0;
  bool feasible = false;
};

struct StageTime {
  /// "accept", "queue", "setup", "optimize", "forward_pass", "backward_pass", "reply", "total"
  std::string stage;
  double ms = 0.0;
};

/// One cluster of the task map as the planner saw it (grasp_planner.h ClusterOutcome).
struct ClusterReport {
  int index = -1;
  bool reachable = false;   ///< the IK to its representative grasp converged within limits
  std::string why;          ///< why not, empty otherwise
  double comfort = 0.0;     ///< Σ q² of the goal posture [rad²]
  int representative = -1;  ///< the map sample whose goal posture stands for the cluster
  double goal_clearance_m = 0.0;  ///< of that goal posture
  bool planned = false;
  std::string status;       ///< the optimization's status if planned
  double cost = 0.0;
  int iterations = 0;
  double map_distance_m = 0.0;
};

/// The grasp a plan chose from the object's task map.
struct GraspReport {
  bool used_task_map = false;     ///< false: a fixed target (PlanOptions goal "fixed")
  std::string taskmap_signature;
  bool taskmap_cache_hit = false;  ///< the map came from the store (not built for this request)
  double taskmap_build_ms = 0.0;
  int cluster = -1;               ///< the cluster of the grasp reached
  int comfort_cluster = -1;       ///< the end-state comfort choice
  int grasp_sample = -1;          ///< the map sample nearest to the final hand pose
  double grasp_quality = 0.0;     ///< its quality: −ε < 0 for force closure
  bool force_closure = false;
  double smoothed_quality = 0.0;  ///< the quality cost's mixture at the final pose
  double map_distance_m = 0.0;    ///< final hand pose to the map (W_map distance)
  double palm_offset_m = 0.0;     ///< final palm frame to the grasp sample's: origin distance
  double palm_rotation_rad = 0.0; ///< and rotation angle (the roll about the grasp axis is free)
  /// What the final posture grasps: the hand closed from its final palm pose on the object.
  bool final_grasp_checked = false;
  bool final_force_closure = false;
  double final_quality = 0.0;  ///< −ε < 0 for force closure
  int final_contacts = 0;
  std::string final_grasp_message;
  bool all_clusters = false;      ///< every reachable cluster was optimized
  bool beat_comfort_choice = false;
  double comfort_ms = 0.0;  ///< end-state comfort (the IK to every cluster's candidates)
  double roll_check_ms = 0.0;  ///< the candidates' roll checks (0: kept from earlier)
  double optimize_ms = 0.0;    ///< every motion's optimization, repairs included (summed over threads)
  double grasp_check_ms = 0.0; ///< grasp checks: goal and final postures, the roll repair's turns
  int goal_checks = 0;      ///< candidates' goal postures checked for a grasp before planning
  int motions_planned = 0;  ///< optimizations run (fallbacks and all-clusters included)
  /// Motions optimized again about the free roll of the hand task (not in motions_planned);
  /// roll_repaired: the chosen one is such a repair, its final palm turned by roll_repair_rad.
  int roll_repairs = 0;
  bool roll_repaired = false;
  double roll_repair_rad = 0.0;
  /// How far the repaired motion's final palm pose ended from the turned pose checked [m], [rad].
  double roll_repair_miss_m = 0.0, roll_repair_miss_rad = 0.0;
  double total_ms = 0.0;    ///< comfort + every optimization run
  std::vector<ClusterReport> clusters;
};

/// What the service's perception made of the request's cloud (PlanReply.perception).
struct PerceptionReport {
  bool present = false;  ///< the request had a cloud
  std::string status, message;
  double table_height_m = 0.0;
  int num_objects = 0;
  bool target_found = false;
  std::string target_primitive;
  Eigen::Vector3d target_center_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_dims_m = Eigen::Vector3d::Zero();
  std::string target_signature;
  /// A close choice of primitive: the other one's signature ("" without one); its stored map is
  /// taken when the estimate's own has none, the object then modelled as it (target_primitive).
  std::string target_alternative_signature;
  double target_offset_m = 0.0;
  int obstacle_voxels = 0;
  int unmodelled_voxels = 0;  ///< obstacle cells the model does not explain: planned around
  double time_ms = 0.0;
};

struct ClientPlanReply {
  ReplyStatus status = ReplyStatus::kInternalError;
  std::string status_name;  ///< ToString(status), or the service's name for a code this client does
                            ///< not know
  std::string message;
  std::string request_id;
  std::string service_id;  ///< the instance that answered (or had the request)

  std::string scenario, placement, robot;
  int iterations = 0;
  double plan_time_ms = 0.0;  ///< the optimizer's own wall time
  double cost = 0.0;
  std::vector<std::string> term_names;
  std::vector<double> term_values;
  std::vector<IterationRecord> history;

  std::vector<std::string> task_layout;  ///< the d task components
  Eigen::MatrixXd attractors;            ///< d × K, column k = x*_{k+1}
  double dt_s = 0.0;
  double duration_s = 0.0;
  std::vector<std::string> dof_names;  ///< the n DoF
  Eigen::MatrixXd q_trajectory;        ///< n × (T+1), column t = q_t

  double min_clearance_m = 0.0;
  std::string min_clearance_pair;
  double target_error = 0.0;
  std::vector<std::string> target_components;
  Eigen::VectorXd target_residual;
  std::vector<StageTime> timings_ms;
  int forward_passes = 0;          ///< the final (fine) stage's rollouts
  int backward_passes = 0;
  int coarse_forward_passes = 0;   ///< the coarse stage's (0 without one)
  int coarse_backward_passes = 0;
  int cost_helper_passes = 0;      ///< forward passes whose cost terms ran on a second core
  bool cache_hit = false;
  GraspReport grasp;
  PerceptionReport perception;
  double round_trip_ms = 0.0;  ///< Plan() call to resolution, measured by the client

  bool ok() const { return status == ReplyStatus::kSuccess; }
};

/// One optimizer iteration of a pending request.
struct PlanProgress {
  std::string request_id;
  int iteration = 0;
  int max_iterations = 0;
  double total = 0.0;
  std::vector<double> terms;  ///< in the order of the reply's term_names
  double time_ms = 0.0;
};
/// Called on a DDS thread: keep it short, and do not call back into the client from it.
using ProgressCallback = std::function<void(const PlanProgress&)>;

/// What the client knows of a live service instance (from its heartbeat).
struct ServiceInfo {
  std::string instance_id;
  std::string hostname;
  int pid = 0;
  int workers = 0;
  int busy_workers = 0;
  double load = 0.0;
  int queue_length = 0;
  int queue_capacity = 0;
  std::vector<std::string> scenarios;
  std::vector<std::string> cached_maps;
  double last_heard_s = 0.0;  ///< seconds since its last heartbeat
};

/// Counters of a client since it was made (for tests and monitoring).
struct ClientStats {
  std::uint64_t requests_sent = 0;
  std::uint64_t replies = 0;            ///< replies that resolved a pending request
  std::uint64_t others_replies = 0;     ///< replies to other clients' requests (ignored)
  std::uint64_t unmatched_replies = 0;  ///< replies to this client matching no pending request
                                        ///< (late after a timeout or loss, or duplicates)
  std::uint64_t progress = 0;           ///< progress samples delivered to callbacks
  /// Services heard whose writers this client's readers cannot match (an incompatible QoS,
  /// e.g. a liveliness lease longer than ClientOptions::liveliness_lease_s), and why, for the
  /// last one ("" if none): such a service is never matched.
  std::uint64_t incompatible_services = 0;
  std::string incompatible_why;
};

struct ClientOptions {
  int domain_id = 0;  ///< DDS domain id, [0, 232]
  /// Fast DDS XML profiles to load besides FASTRTPS_DEFAULT_PROFILES_FILE; "" = none.
  std::string profile_file;
  /// Participant profile; "" = "fluentgrasp" when profile_file is given, else the default QoS.
  std::string participant_profile;
  std::string name;  ///< client id in requests and logs; "" = "client-<pid>-<n>"
  /// The readers' requested liveliness lease [s], ≥ the service's (1 s by default): a dead
  /// service is reported this long after its last assertion.
  double liveliness_lease_s = 1.0;
  /// A service whose heartbeat is silent this long [s] counts as lost too (a second path,
  /// independent of DDS liveliness), > 0.
  double service_silence_s = 1.5;
  /// The shared-memory segment this client's requests are written into [bytes]: 0 = the
  /// profile's (the localhost profile's 32 MiB, room for camera clouds), else ≥ 64 KiB and
  /// larger than twice the largest request. Fast DDS touches the whole segment when the client
  /// starts (32 MiB: about 90 ms), so a client of small requests starts faster with a small one.
  std::uint32_t shm_segment_bytes = 0;

  bool IsValid(std::string* why) const;
};

/// A client of fluentgrasp-service: one DDS participant, thread-safe. Plan() may be called
/// from any number of threads; each call's future resolves exactly once.
class PlanningClient {
 public:
  /// Creates the participant and endpoints (discovery starts at once).
  /// @throws InputError for invalid options or profiles; std::runtime_error if a DDS entity
  ///         cannot be created.
  explicit PlanningClient(ClientOptions options = {});
  /// Resolves every pending future with kClientClosed, then deletes the participant.
  ~PlanningClient();
  PlanningClient(const PlanningClient&) = delete;
  PlanningClient& operator=(const PlanningClient&) = delete;

  /// Waits until a live service is matched on every endpoint (request, reply, progress,
  /// status) and has sent a heartbeat — only then is a first request safe from the
  /// discovery race. @returns false on timeout.
  bool WaitForService(std::chrono::milliseconds timeout);

  /// Sends the request to the least loaded live service and returns the reply's future. It
  /// resolves with kNoService at once if no live service is matched, with kServiceLost within
  /// about liveliness_lease_s (≤ service_silence_s) if that service dies, and with
  /// kReplyTimeout after `timeout` (the request is then cancelled at the service, which stops
  /// planning it at its next iteration). `progress`, if given, is called per optimizer
  /// iteration, for this request only.
  std::future<ClientPlanReply> Plan(const ClientPlanRequest& request,
                                    std::chrono::milliseconds timeout,
                                    ProgressCallback progress = nullptr);

  /// Asks the service that has the request to stop it: its future then resolves with
  /// kCancelled and the best motion so far (none if planning had not begun). `request_id` is
  /// the one the request was sent with (ClientPlanRequest::request_id: give one to be able to
  /// cancel). A cancel that reaches the service before its request (a large cloud's is still
  /// arriving) is kept there until the request comes. @returns false if the request is not
  /// pending here (already resolved, or unknown) or the cancel could not be written.
  bool Cancel(const std::string& request_id);

  /// The live service instances, least loaded first.
  std::vector<ServiceInfo> Services() const;
  /// Requests sent and not yet resolved.
  int pending() const;
  ClientStats stats() const;
  const std::string& name() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fg::client
