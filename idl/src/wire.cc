#include "fg/idl/wire.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "fg/idl/fluentgraspPubSubTypes.h"
#include "fg/idl/sensor_msgsPubSubTypes.h"
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "fg/models/error.h"

namespace fg::idl {
namespace {

using eprosima::fastdds::dds::AUTOMATIC_LIVELINESS_QOS;
using eprosima::fastdds::dds::KEEP_LAST_HISTORY_QOS;
using eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS;
using eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS;
using eprosima::fastdds::dds::VOLATILE_DURABILITY_QOS;
using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;

template <typename Qos>
void Common(Qos* qos, int depth, bool transient_local) {
  qos->reliability().kind = RELIABLE_RELIABILITY_QOS;
  qos->history().kind = KEEP_LAST_HISTORY_QOS;
  qos->history().depth = depth;
  qos->durability().kind =
      transient_local ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
  // Unbounded sequences (clouds, trajectories): preallocate the typical size, grow beyond it.
  qos->endpoint().history_memory_policy = PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // KEEP_LAST bounds the history; the resource limits must not be tighter.
  qos->resource_limits().max_samples = std::max(qos->resource_limits().max_samples, depth);
  qos->resource_limits().max_samples_per_instance = depth;
  qos->resource_limits().allocated_samples = std::min(depth, 16);
}

void OfferLiveliness(DataWriterQos* qos, const Liveliness& liveliness) {
  qos->liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
  qos->liveliness().lease_duration = Duration_t(liveliness.lease_s);
  qos->liveliness().announcement_period = Duration_t(liveliness.announcement_s);
}

void RequestLiveliness(DataReaderQos* qos, double lease_s) {
  qos->liveliness().kind = AUTOMATIC_LIVELINESS_QOS;
  qos->liveliness().lease_duration = Duration_t(lease_s);
}

}  // namespace

std::string IncompatibleQosWhy(const std::string& peer, int domain_id, double lease_s, int policy_id,
                               const std::string& lease_option) {
  const std::string who = "a " + peer + " on domain " + std::to_string(domain_id);
  if (policy_id != eprosima::fastdds::dds::LIVELINESS_QOS_POLICY_ID) {
    return who + " offers QoS this client's readers cannot match (policy id " + std::to_string(policy_id) +
           "; another version?)";
  }
  std::ostringstream lease;
  lease << lease_s;
  return who + " offers a liveliness lease longer than this client's " + lease.str() + " s: start it with --lease ≤ " +
         lease.str() + ", or raise " + lease_option;
}

DataWriterQos RequestWriterQos(DataWriterQos base) {
  Common(&base, kRequestReplyDepth, false);
  return base;
}

DataReaderQos RequestReaderQos(DataReaderQos base) {
  Common(&base, kRequestReplyDepth, false);
  return base;
}

DataWriterQos ReplyWriterQos(DataWriterQos base, const Liveliness& liveliness) {
  Common(&base, kRequestReplyDepth, false);
  OfferLiveliness(&base, liveliness);
  return base;
}

DataReaderQos ReplyReaderQos(DataReaderQos base, double lease_s) {
  Common(&base, kRequestReplyDepth, false);
  RequestLiveliness(&base, lease_s);
  return base;
}

DataWriterQos ProgressWriterQos(DataWriterQos base, const Liveliness& liveliness) {
  Common(&base, kProgressDepth, false);
  OfferLiveliness(&base, liveliness);
  return base;
}

DataReaderQos ProgressReaderQos(DataReaderQos base, double lease_s) {
  Common(&base, kProgressDepth, false);
  RequestLiveliness(&base, lease_s);
  return base;
}

DataWriterQos StatusWriterQos(DataWriterQos base, const Liveliness& liveliness) {
  Common(&base, 1, true);
  OfferLiveliness(&base, liveliness);
  return base;
}

DataReaderQos StatusReaderQos(DataReaderQos base, double lease_s) {
  Common(&base, 1, true);
  RequestLiveliness(&base, lease_s);
  return base;
}

DataWriterQos RobotStateWriterQos(DataWriterQos base) {
  Common(&base, 1, true);
  return base;
}

DataReaderQos RobotStateReaderQos(DataReaderQos base) {
  Common(&base, 1, true);
  return base;
}

int DomainFromEnvironment(int fallback, std::string* error) {
  const char* text = std::getenv("FG_DOMAIN_ID");
  if (text == nullptr || *text == '\0') return fallback;
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || value < 0 || value > 232) {
    if (error != nullptr) {
      *error = std::string("FG_DOMAIN_ID='") + text + "' is not a DDS domain id (an integer in [0, 232]); unset it or give --domain";
    }
    return fallback;
  }
  return static_cast<int>(value);
}

const char* StatusName(StatusCode code) {
  switch (code) {
    case STATUS_SUCCESS:
      return "success";
    case STATUS_TIMEOUT:
      return "timeout";
    case STATUS_NOT_CONVERGED:
      return "not_converged";
    case STATUS_TARGET_NOT_REACHED:
      return "target_not_reached";
    case STATUS_IN_COLLISION:
      return "in_collision";
    case STATUS_START_IN_COLLISION:
      return "start_in_collision";
    case STATUS_TARGET_OUT_OF_REACH:
      return "target_out_of_reach";
    case STATUS_INVALID_OPTIONS:
      return "invalid_options";
    case STATUS_INVALID_INPUT:
      return "invalid_input";
    case STATUS_CANCELLED:
      return "cancelled";
    case STATUS_MALFORMED_REQUEST:
      return "malformed_request";
    case STATUS_INVALID_REQUEST:
      return "invalid_request";
    case STATUS_BUSY:
      return "busy";
    case STATUS_INTERNAL_ERROR:
      return "internal_error";
    case STATUS_SHUTTING_DOWN:
      return "shutting_down";
  }
  return "unknown";
}

eprosima::fastdds::dds::DomainParticipantQos ParticipantQos(const std::string& profile_file,
                                                             const std::string& participant_profile,
                                                             const std::string& name,
                                                             std::uint32_t shm_segment_bytes) {
  using eprosima::fastrtps::types::ReturnCode_t;
  // Fast DDS opens a FIFO or device named as a profiles file and waits on it for ever.
  auto require_readable = [](const std::string& file, const char* given_by) {
    const std::string why = file.empty() ? "" : UnreadableFileReason(file);
    FG_THROW_UNLESS(why.empty(), "cannot read the Fast DDS profiles file \"", file, "\" (", given_by, "): ", why);
  };
  const char* env_file = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  require_readable(env_file != nullptr ? env_file : "", "FASTRTPS_DEFAULT_PROFILES_FILE");
  require_readable(profile_file, "the profile option");
  auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  factory->load_profiles();  // FASTRTPS_DEFAULT_PROFILES_FILE, before any default QoS is read
  eprosima::fastdds::dds::DomainParticipantQos qos = factory->get_default_participant_qos();
  if (!profile_file.empty()) {
    FG_THROW_UNLESS(factory->load_XML_profiles_file(profile_file) == ReturnCode_t::RETCODE_OK,
                    "could not load Fast DDS profiles from \"", profile_file, "\"");
  }
  const std::string profile = !participant_profile.empty() ? participant_profile
                              : !profile_file.empty()      ? "fluentgrasp"
                                                           : "";
  if (!profile.empty()) {
    FG_THROW_UNLESS(factory->get_participant_qos_from_profile(profile, qos) == ReturnCode_t::RETCODE_OK,
                    "no participant profile \"", profile, "\" in the loaded Fast DDS profiles");
  }
  qos.name(name);
  if (shm_segment_bytes > 0) {
    using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
    for (auto& transport : qos.transport().user_transports) {
      if (const auto shm = std::dynamic_pointer_cast<SharedMemTransportDescriptor>(transport)) {
        auto resized = std::make_shared<SharedMemTransportDescriptor>(*shm);
        resized->segment_size(shm_segment_bytes);
        resized->max_message_size(std::min(shm->max_message_size(), shm_segment_bytes));
        transport = resized;
      }
    }
  }
  return qos;
}

Participant CreateParticipant(int domain_id, const std::string& profile_file,
                              const std::string& participant_profile, const std::string& name,
                              std::uint32_t shm_segment_bytes) {
  namespace dds = eprosima::fastdds::dds;
  auto* factory = dds::DomainParticipantFactory::get_instance();
  const dds::DomainParticipantQos qos =
      ParticipantQos(profile_file, participant_profile, name, shm_segment_bytes);
  Participant p;
  p.participant = factory->create_participant(domain_id, qos);
  if (p.participant == nullptr) {
    throw std::runtime_error("could not create a DDS participant on domain " + std::to_string(domain_id));
  }
  p.publisher = p.participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  p.subscriber = p.participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (p.publisher == nullptr || p.subscriber == nullptr) {
    p.participant->delete_contained_entities();
    factory->delete_participant(p.participant);
    throw std::runtime_error(std::string("could not create the ") + (p.publisher == nullptr ? "publisher" : "subscriber"));
  }
  return p;
}

PlanTopics CreatePlanTopics(eprosima::fastdds::dds::DomainParticipant* participant) {
  namespace dds = eprosima::fastdds::dds;
  using eprosima::fastrtps::types::ReturnCode_t;
  dds::TypeSupport types[5] = {dds::TypeSupport(new PlanRequestPubSubType()),
                               dds::TypeSupport(new PlanReplyPubSubType()),
                               dds::TypeSupport(new PlanProgressPubSubType()),
                               dds::TypeSupport(new ServiceStatusPubSubType()),
                               dds::TypeSupport(new PlanCancelPubSubType())};
  const char* names[5] = {kPlanRequestTopic, kPlanReplyTopic, kPlanProgressTopic, kServiceStatusTopic,
                          kPlanCancelTopic};
  dds::Topic* topics[5] = {};
  for (int i = 0; i < 5; ++i) {
    if (types[i].register_type(participant) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("could not register type " + types[i].get_type_name());
    }
    topics[i] = participant->create_topic(names[i], types[i].get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (topics[i] == nullptr) throw std::runtime_error(std::string("could not create topic ") + names[i]);
  }
  return {topics[0], topics[1], topics[2], topics[3], topics[4]};
}

DataWriterQos ExecuteWriterQos(DataWriterQos base) { return RequestWriterQos(std::move(base)); }

DataReaderQos ExecuteReaderQos(DataReaderQos base) { return RequestReaderQos(std::move(base)); }

DataWriterQos ReportWriterQos(DataWriterQos base, const Liveliness& liveliness) {
  return ReplyWriterQos(std::move(base), liveliness);
}

DataReaderQos ReportReaderQos(DataReaderQos base, double lease_s) {
  return ReplyReaderQos(std::move(base), lease_s);
}

DataWriterQos CameraWriterQos(DataWriterQos base) {
  Common(&base, 1, false);
  return base;
}

DataReaderQos CameraReaderQos(DataReaderQos base) {
  Common(&base, 1, false);
  return base;
}

// One type registered (if it is not yet) and its topic created.
static eprosima::fastdds::dds::Topic* CreateTopic(eprosima::fastdds::dds::DomainParticipant* participant,
                                           eprosima::fastdds::dds::TypeSupport type,
                                           const char* name) {
  using eprosima::fastrtps::types::ReturnCode_t;
  if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("could not register type " + type.get_type_name());
  }
  eprosima::fastdds::dds::Topic* topic = participant->create_topic(
      name, type.get_type_name(), eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error(std::string("could not create topic ") + name);
  return topic;
}

RobotTopics CreateRobotTopics(eprosima::fastdds::dds::DomainParticipant* participant) {
  using eprosima::fastdds::dds::TypeSupport;
  RobotTopics topics;
  topics.state = CreateTopic(participant, TypeSupport(new RobotStatePubSubType()), kRobotStateTopic);
  topics.execute =
      CreateTopic(participant, TypeSupport(new ExecuteRequestPubSubType()), kExecuteRequestTopic);
  topics.cancel =
      CreateTopic(participant, TypeSupport(new ExecuteCancelPubSubType()), kExecuteCancelTopic);
  topics.report =
      CreateTopic(participant, TypeSupport(new ExecutionReportPubSubType()), kExecutionReportTopic);
  topics.camera = CreateTopic(
      participant, TypeSupport(new sensor_msgs::msg::PointCloud2PubSubType()), kCameraTopic);
  return topics;
}

std::string RobotAddress(const eprosima::fastrtps::rtps::GuidPrefix_t& participant) {
  static const char* kHex = "0123456789abcdef";
  std::string out = "guid:";
  for (const auto byte : participant.value) {
    out += kHex[(byte >> 4) & 0xf];
    out += kHex[byte & 0xf];
  }
  return out;
}

bool IsRobotAddress(const std::string& robot) { return robot.rfind("guid:", 0) == 0; }

}  // namespace fg::idl
