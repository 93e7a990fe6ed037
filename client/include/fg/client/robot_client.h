#pragma once
/// @file
/// fg::client::RobotClient — talk to a (simulated) robot over DDS: its latest state and camera
/// cloud, and the execution of a plan.
///
///   fg::client::RobotClient robot;                        // one DDS participant
///   if (!robot.WaitForRobot(std::chrono::seconds(5))) { ... no robot ... }
///   std::optional<fg::client::RobotStateInfo> s = robot.LatestState();
///   ... plan from s->q with a PlanningClient ...
///   fg::client::ExecutionResult r = robot.Execute(reply, std::chrono::seconds(30)).get();
///
/// Every future resolves exactly once: with the robot's ExecutionReport, or with a client-side
/// status (the robot was lost, no robot, no report in time, the client closed). Only plain C++
/// and Eigen types appear here.

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fg/client/planning_client.h"

namespace fg::client {

/// Why an execution ended.
enum class ExecutionStatus {
  kSuccess,       ///< the robot reports success (grasped, lifted, no penetration)
  kFailed,        ///< the robot executed or rejected it and reports failure; see message
  kRobotLost,     ///< the robot died or left while executing (liveliness or state silence)
  kNoRobot,       ///< no robot was matched when Execute() was called
  kReportTimeout, ///< no report within the timeout given to Execute(); the order is cancelled at the robot
  kClientClosed,  ///< the client was destroyed first
  kSendFailed,    ///< the request could not be written
};
/// "success", "failed", "robot_lost", "no_robot", "report_timeout", "client_closed", "send_failed".
const char* ToString(ExecutionStatus status);

/// The robot's joint state as it last published it.
struct RobotStateInfo {
  std::string robot;
  std::vector<std::string> dof_names;
  Eigen::VectorXd q;   ///< [rad] or [m], one per name
  Eigen::VectorXd qd;  ///< empty if unknown
  bool executing = false;
  std::string request_id;  ///< the plan being executed, "" if none
  /// The robot's address on the domain ("guid:" and its participant's GUID prefix): orders
  /// this client sends go to it alone.
  std::string address;
  double age_s = 0.0;      ///< since it arrived
};

/// A plan for the robot, in the form of ClientPlanReply's movement.
struct ExecuteOrder {
  std::string request_id;  ///< "" = the client makes a unique one
  std::string robot;       ///< "" = the client's robot; else its name or address, checked
  std::vector<std::string> task_layout;  ///< d components
  Eigen::MatrixXd attractors;            ///< d × K
  double dt_s = 0.0;
  double duration_s = 0.0;
  std::vector<std::string> dof_names;  ///< optional, with q_start
  Eigen::VectorXd q_start;
  std::string target_object;  ///< "" = the scenario's object
};
/// The movement of a plan reply, starting where its trajectory starts.
ExecuteOrder OrderFromPlan(const ClientPlanReply& plan);

struct ExecutionResult {
  ExecutionStatus status = ExecutionStatus::kFailed;
  std::string message;
  std::string request_id;
  std::string robot;
  // The robot's report (meaningful for kSuccess and kFailed)
  int collisions = 0;
  double min_clearance_m = 0.0;
  std::string min_clearance_pair;
  bool grasped = false;
  double force_closure = 0.0;  ///< Ferrari–Canny ε of the grasp, [0, 1]; 0 without closure
  double execution_time_s = 0.0;
  Eigen::VectorXd final_q;
  double round_trip_ms = 0.0;  ///< Execute() to resolution

  bool ok() const { return status == ExecutionStatus::kSuccess; }
};

struct RobotClientOptions {
  int domain_id = 0;  ///< [0, 232]
  std::string profile_file;         ///< Fast DDS XML profiles; "" = none
  std::string participant_profile;  ///< "" = "fluentgrasp" with a profile file
  std::string name;                 ///< client id; "" = "robot-client-<pid>-<n>"
  /// The report reader's requested liveliness lease [s], ≥ the robot's (1 s by default).
  double liveliness_lease_s = 1.0;
  /// A robot whose state is silent this long [s] while executing counts as lost, > 0.
  double robot_silence_s = 1.0;
  bool subscribe_camera = true;  ///< keep the latest camera cloud
  /// Bind only to a robot of this name (RobotState::robot, e.g. "arm7"); "" = the first robot
  /// heard, whatever it is. Robots of other names on the domain are not heard.
  std::string robot;
  /// The shared-memory segment this client's execute requests are written into [bytes], as
  /// ClientOptions::shm_segment_bytes (0 = the profile's).
  std::uint32_t shm_segment_bytes = 0;
  bool IsValid(std::string* why) const;
};

/// A client of one robot, the first whose state arrives: its state, camera and reports only,
/// and orders addressed to it alone (other robots on the domain are not heard and ignore them).
/// Thread-safe.
class RobotClient {
 public:
  /// @throws InputError for invalid options or profiles; std::runtime_error if a DDS entity
  ///         cannot be created.
  explicit RobotClient(RobotClientOptions options = {});
  /// Resolves pending futures with kClientClosed, then deletes the participant.
  ~RobotClient();
  RobotClient(const RobotClient&) = delete;
  RobotClient& operator=(const RobotClient&) = delete;

  /// Waits until a robot is matched on the execute and report endpoints and its state has
  /// arrived. @returns false on timeout.
  bool WaitForRobot(std::chrono::milliseconds timeout);
  /// Waits for a camera cloud newer than the call. @returns false on timeout.
  bool WaitForCloud(std::chrono::milliseconds timeout);

  std::optional<RobotStateInfo> LatestState() const;
  /// Why a robot heard on the domain cannot be matched ("" if none was): its report writer's
  /// QoS is incompatible with this client's reader (e.g. a liveliness lease longer than
  /// RobotClientOptions::liveliness_lease_s); such a robot is never bound.
  std::string IncompatibleRobot() const;
  std::optional<PointCloud> LatestCloud() const;
  /// Every robot heard on the domain, this client's or not and whatever its name
  /// (RobotClientOptions::robot), each with its latest state (address order); a robot whose
  /// endpoints left is dropped. At most 64.
  std::vector<RobotStateInfo> Robots() const;

  /// Sends the order; the future resolves with the robot's report, kNoRobot at once if no
  /// robot is matched, kRobotLost within about liveliness_lease_s (≤ robot_silence_s + 0.1 s)
  /// if it dies, kReportTimeout after `timeout` — and the order is then cancelled at the robot
  /// (ExecuteCancel: not started if it is still queued, stopped where the robot is if it runs).
  std::future<ExecutionResult> Execute(const ExecuteOrder& order, std::chrono::milliseconds timeout);
  std::future<ExecutionResult> Execute(const ClientPlanReply& plan, std::chrono::milliseconds timeout) {
    return Execute(OrderFromPlan(plan), timeout);
  }

  /// Asks the robot to stop a pending order (ExecuteCancel): not started if it is still queued,
  /// stopped where the robot is if it runs. Its future then resolves with the robot's report
  /// (success false, the message beginning "cancelled by the client"), or as it would have
  /// (the robot lost, the timeout). @returns false if no order of that id is pending.
  bool Cancel(const std::string& request_id);
  int pending() const;
  const std::string& name() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fg::client
