#pragma once
/// @file
/// The wire contract the service's and the client's DDS adapters share: topic names, the QoS
/// each endpoint needs for request/reply and for noticing a dead service (DESIGN.md §6), and
/// the names of the status codes. Internal to those adapters (fg::idl is linked PRIVATE).

#include <cstdint>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/common/GuidPrefix_t.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <stdexcept>
#include <string>

#include "fg/idl/fluentgrasp.h"

namespace fg::idl {

inline constexpr char kPlanRequestTopic[] = "fg/plan/request";
inline constexpr char kPlanReplyTopic[] = "fg/plan/reply";
inline constexpr char kPlanProgressTopic[] = "fg/plan/progress";
inline constexpr char kPlanCancelTopic[] = "fg/plan/cancel";
inline constexpr char kServiceStatusTopic[] = "fg/service/status";
inline constexpr char kRobotStateTopic[] = "fg/robot/state";
inline constexpr char kExecutionReportTopic[] = "fg/robot/execution_report";

/// History depth of the request and reply endpoints (RELIABLE, KEEP_LAST): more than this many
/// samples unacknowledged by a reader and the oldest is dropped.
inline constexpr int kRequestReplyDepth = 256;
/// History depth of the progress endpoints (RELIABLE, KEEP_LAST): progress may be thinned.
inline constexpr int kProgressDepth = 64;

/// Liveliness the service offers on its writers: AUTOMATIC, asserted every `announcement_s`,
/// lost after `lease_s` of silence. Fast DDS 2.9 times a writer's loss by the *reader's*
/// requested lease, so the client's readers request a finite lease too (≥ the writer's).
struct Liveliness {
  double lease_s = 1.0;          ///< > 0 [s]
  double announcement_s = 0.25;  ///< (0, 0.7 · lease_s) [s]
};

/// Why a reader requesting `lease_s` could not match a `peer`'s writer on `domain_id` (a
/// requested-incompatible-QoS status's last policy), and what to change: for LIVELINESS the
/// peer's `--lease` or the client's `lease_option`.
std::string IncompatibleQosWhy(const std::string& peer, int domain_id, double lease_s, int policy_id,
                               const std::string& lease_option);

using eprosima::fastdds::dds::DataReaderQos;
using eprosima::fastdds::dds::DataWriterQos;

/// Requests, client → service: RELIABLE, KEEP_LAST kRequestReplyDepth, VOLATILE, payloads
/// reallocated when larger than preallocated (clouds). Only the fields that the protocol
/// depends on are set; the rest (publish mode, flow control) stay as `base` has them.
DataWriterQos RequestWriterQos(DataWriterQos base);
DataReaderQos RequestReaderQos(DataReaderQos base);
/// Replies, service → client, with the service's liveliness.
DataWriterQos ReplyWriterQos(DataWriterQos base, const Liveliness& liveliness);
DataReaderQos ReplyReaderQos(DataReaderQos base, double lease_s);
/// Progress, service → client (RELIABLE, KEEP_LAST kProgressDepth).
DataWriterQos ProgressWriterQos(DataWriterQos base, const Liveliness& liveliness);
DataReaderQos ProgressReaderQos(DataReaderQos base, double lease_s);
/// The service's heartbeat: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1, so a new client gets
/// every live instance's latest status at once.
DataWriterQos StatusWriterQos(DataWriterQos base, const Liveliness& liveliness);
DataReaderQos StatusReaderQos(DataReaderQos base, double lease_s);
/// The robot's state: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1.
DataWriterQos RobotStateWriterQos(DataWriterQos base);
DataReaderQos RobotStateReaderQos(DataReaderQos base);

/// "success", "timeout", ..., as listed in fluentgrasp.idl; "unknown" for a value outside.
const char* StatusName(StatusCode code);

/// The DDS domain id in $FG_DOMAIN_ID, every executable's --domain default: `fallback` if the
/// variable is unset or empty; if it is set but not an integer in [0, 232], `fallback` and
/// *error names the variable and its value (for the caller to refuse unless --domain is given).
int DomainFromEnvironment(int fallback, std::string* error);

/// The four request/reply topics, with their types registered on the participant.
struct PlanTopics {
  eprosima::fastdds::dds::Topic* request = nullptr;
  eprosima::fastdds::dds::Topic* reply = nullptr;
  eprosima::fastdds::dds::Topic* progress = nullptr;
  eprosima::fastdds::dds::Topic* status = nullptr;
  eprosima::fastdds::dds::Topic* cancel = nullptr;  ///< PlanCancel, QoS as the requests'
};
/// Registers PlanRequest, PlanReply, PlanProgress, ServiceStatus and PlanCancel and creates
/// their topics.
/// @throws std::runtime_error naming the type or topic that could not be created.
PlanTopics CreatePlanTopics(eprosima::fastdds::dds::DomainParticipant* participant);

/// The participant QoS both sides start from: the default profiles (FASTRTPS_DEFAULT_PROFILES_FILE)
/// loaded first, then `profile_file` if given, then the participant profile named
/// `participant_profile` (or "fluentgrasp" when a file is given), named `name`.
/// With `shm_segment_bytes` > 0, every shared-memory transport of the profile gets a segment of
/// that size instead of its own. A participant's segment holds what its writers send, and Fast DDS
/// touches all of it when the participant starts (the localhost profile's 32 MiB, room for
/// camera clouds: about 90 ms), so a participant that sends small samples only starts faster
/// with a small one.
/// @throws InputError if the file cannot be loaded or has no such profile.
eprosima::fastdds::dds::DomainParticipantQos ParticipantQos(const std::string& profile_file,
                                                             const std::string& participant_profile,
                                                             const std::string& name,
                                                             std::uint32_t shm_segment_bytes = 0);

/// A participant with its one publisher and one subscriber: what service, robot-sim and clients
/// all start with.
struct Participant {
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Publisher* publisher = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;
};
/// Creates the participant on `domain_id` with ParticipantQos(profile_file, participant_profile,
/// name, shm_segment_bytes), and its publisher and subscriber (default QoS).
/// @throws InputError as ParticipantQos; std::runtime_error naming the entity that could not be
///         created (then nothing is left behind).
Participant CreateParticipant(int domain_id, const std::string& profile_file,
                              const std::string& participant_profile, const std::string& name,
                              std::uint32_t shm_segment_bytes = 0);

/// `entity` if not null; else throws std::runtime_error("could not create the <what>").
template <class Entity>
Entity* Require(Entity* entity, const char* what) {
  if (entity == nullptr) throw std::runtime_error(std::string("could not create the ") + what);
  return entity;
}

// ---- The simulated robot's side (fluentgrasp-robot-sim and fg::client::RobotClient) ----

inline constexpr char kExecuteRequestTopic[] = "fg/robot/execute";
inline constexpr char kExecuteCancelTopic[] = "fg/robot/cancel";
/// The robot's depth camera as a ROS 2 topic (sensor_msgs/PointCloud2, x y z FLOAT32, organized,
/// header.frame_id the camera's optical frame): a ROS 2 node sees it as /fluentgrasp/camera/points.
inline constexpr char kCameraTopic[] = "rt/fluentgrasp/camera/points";

/// Execute requests and their cancels, client → robot: as RequestWriterQos / RequestReaderQos.
DataWriterQos ExecuteWriterQos(DataWriterQos base);
DataReaderQos ExecuteReaderQos(DataReaderQos base);
/// Execution reports, robot → client, with the robot's liveliness (a dead robot is noticed by
/// the client's report reader, as a dead service by its reply reader).
DataWriterQos ReportWriterQos(DataWriterQos base, const Liveliness& liveliness);
DataReaderQos ReportReaderQos(DataReaderQos base, double lease_s);
/// Camera clouds: RELIABLE (a cloud is fragmented; a lost fragment would lose the whole cloud),
/// KEEP_LAST 1, VOLATILE, payload reallocated to the cloud's size. A reader that is slower
/// than the camera gets the latest cloud, not a queue of old ones.
DataWriterQos CameraWriterQos(DataWriterQos base);
DataReaderQos CameraReaderQos(DataReaderQos base);

/// The robot's five topics, with their types registered on the participant.
struct RobotTopics {
  eprosima::fastdds::dds::Topic* state = nullptr;    ///< RobotState
  eprosima::fastdds::dds::Topic* execute = nullptr;  ///< ExecuteRequest
  eprosima::fastdds::dds::Topic* cancel = nullptr;   ///< ExecuteCancel
  eprosima::fastdds::dds::Topic* report = nullptr;   ///< ExecutionReport
  eprosima::fastdds::dds::Topic* camera = nullptr;   ///< sensor_msgs::msg::PointCloud2
};
/// @throws std::runtime_error naming the type or topic that could not be created.
RobotTopics CreateRobotTopics(eprosima::fastdds::dds::DomainParticipant* participant);

/// The address of one robot in an ExecuteRequest's `robot` field: "guid:" and its participant's
/// GUID prefix in hex. A robot executes an order addressed to it, to its name, or to "" (any),
/// and ignores one addressed to another robot's GUID (so a client bound to one robot of several
/// on a domain reaches that one only).
std::string RobotAddress(const eprosima::fastrtps::rtps::GuidPrefix_t& participant);
/// Whether `robot` (an ExecuteRequest's field) is a RobotAddress.
bool IsRobotAddress(const std::string& robot);

}  // namespace fg::idl
