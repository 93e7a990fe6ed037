// The DDS side of fg::client::RobotClient: an execute writer, report, state and camera
// readers; pending executions keyed by request id; a watchdog that times them out and declares
// a silent robot lost.

#include "fg/client/robot_client.h"

#include "cloud_translation.h"

#include <fastdds/rtps/common/WriteParams.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <map>
#include <set>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "fg/idl/fluentgraspPubSubTypes.h"
#include "fg/idl/wire.h"
#include "fg/models/error.h"

namespace fg::client {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

std::atomic<int> g_robot_client_count{0};

}  // namespace

PointCloud CloudFromWire(sensor_msgs::msg::PointCloud2* w) {
  PointCloud c;
  c.frame_id = w->header().frame_id();
  c.stamp_sec = w->header().stamp().sec();
  c.stamp_nanosec = w->header().stamp().nanosec();
  c.height = w->height();
  c.width = w->width();
  for (const auto& f : w->fields()) c.fields.push_back({f.name(), f.offset(), f.datatype(), f.count()});
  c.is_bigendian = w->is_bigendian();
  c.point_step = w->point_step();
  c.row_step = w->row_step();
  c.data = std::move(w->data());
  c.is_dense = w->is_dense();
  return c;
}

const char* ToString(ExecutionStatus status) {
  switch (status) {
    case ExecutionStatus::kSuccess:
      return "success";
    case ExecutionStatus::kFailed:
      return "failed";
    case ExecutionStatus::kRobotLost:
      return "robot_lost";
    case ExecutionStatus::kNoRobot:
      return "no_robot";
    case ExecutionStatus::kReportTimeout:
      return "report_timeout";
    case ExecutionStatus::kClientClosed:
      return "client_closed";
    case ExecutionStatus::kSendFailed:
      return "send_failed";
  }
  return "unknown";
}

ExecuteOrder OrderFromPlan(const ClientPlanReply& plan) {
  ExecuteOrder o;
  o.robot = plan.robot;
  o.task_layout = plan.task_layout;
  o.attractors = plan.attractors;
  o.dt_s = plan.dt_s;
  o.duration_s = plan.duration_s;
  if (plan.q_trajectory.cols() > 0 &&
      static_cast<Eigen::Index>(plan.dof_names.size()) == plan.q_trajectory.rows()) {
    o.dof_names = plan.dof_names;
    o.q_start = plan.q_trajectory.col(0);
  }
  return o;
}

bool RobotClientOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (domain_id < 0 || domain_id > 232) {
    return fail("domain id " + std::to_string(domain_id) + " is outside [0, 232]");
  }
  if (!(liveliness_lease_s > 0.0 && liveliness_lease_s <= 60.0)) {
    return fail("liveliness lease must be in (0, 60] s, got " + std::to_string(liveliness_lease_s));
  }
  if (!(robot_silence_s > 0.0 && robot_silence_s <= 600.0)) {
    return fail("robot silence must be in (0, 600] s, got " + std::to_string(robot_silence_s));
  }
  if (shm_segment_bytes != 0 && shm_segment_bytes < 65536) {
    return fail("the shared-memory segment must be 0 (the profile's) or at least 65536 bytes, got " +
                std::to_string(shm_segment_bytes));
  }
  return true;
}

class RobotClient::Impl {
 public:
  explicit Impl(RobotClientOptions options);
  ~Impl();
  bool WaitForRobot(std::chrono::milliseconds timeout);
  bool WaitForCloud(std::chrono::milliseconds timeout);
  std::optional<RobotStateInfo> LatestState() const;
  std::string IncompatibleRobot() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return incompatible_;
  }
  void Incompatible(dds::QosPolicyId_t policy) {
    const std::string why = idl::IncompatibleQosWhy("fluentgrasp-robot-sim", options_.domain_id,
                                                    options_.liveliness_lease_s, static_cast<int>(policy),
                                                    "RobotClientOptions::liveliness_lease_s");
    std::lock_guard<std::mutex> lock(mutex_);
    incompatible_ = why;
  }
  std::vector<RobotStateInfo> Robots() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<RobotStateInfo> out;
    for (const auto& [prefix, seen] : domain_) {
      out.push_back(seen.state);
      out.back().age_s = std::chrono::duration<double>(Clock::now() - seen.time).count();
    }
    return out;
  }
  std::optional<PointCloud> LatestCloud() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return cloud_;
  }
  std::future<ExecutionResult> Execute(const ExecuteOrder& order, std::chrono::milliseconds timeout);
  bool Cancel(const std::string& request_id);
  // Whether the cancel writer is matched to a robot's cancel reader, waiting up to `wait`.
  bool CancelMatched(std::chrono::milliseconds wait);
  int pending() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(pending_.size());
  }
  const std::string& name() const { return name_; }

 private:
  enum Endpoint { kExecute, kReport, kState, kCamera, kEndpoints };

  class WriterListener : public dds::DataWriterListener {
   public:
    explicit WriterListener(Impl* impl) : impl_(impl) {}
    void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
      impl_->Matched(kExecute, s.current_count);
      impl_->Participant(kExecute, rtps::iHandle2GUID(s.last_subscription_handle).guidPrefix, s.current_count_change);
    }

   private:
    Impl* impl_;
  };

  class ReaderListener : public dds::DataReaderListener {
   public:
    ReaderListener(Impl* impl, Endpoint endpoint) : impl_(impl), endpoint_(endpoint) {}
    void on_data_available(dds::DataReader* reader) override { impl_->Take(endpoint_, reader); }
    void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
      impl_->Matched(endpoint_, s.current_count);
      if (endpoint_ == kReport) {  // (a bound robot that leaves is lost there)
        impl_->Participant(kReport, rtps::iHandle2GUID(s.last_publication_handle).guidPrefix, s.current_count_change);
      }
    }
    void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
      if (endpoint_ == kReport && (s.not_alive_count_change > 0 || s.alive_count_change < 0)) {
        impl_->Lost(rtps::iHandle2GUID(s.last_publication_handle).guidPrefix, "its liveliness was lost");
      }
    }
    void on_requested_incompatible_qos(dds::DataReader*, const dds::RequestedIncompatibleQosStatus& s) override {
      if (s.total_count_change > 0 && endpoint_ == kReport) impl_->Incompatible(s.last_policy_id);
    }

   private:
    Impl* impl_;
    Endpoint endpoint_;
  };

  struct Pending {
    std::promise<ExecutionResult> promise;
    Clock::time_point sent;
    Clock::time_point deadline;
    // The order's sample, once written: a report related to another (an earlier order of the
    // same id, timed out, that the robot went on to execute) is not this order's.
    rtps::SampleIdentity identity = rtps::SampleIdentity::unknown();
    std::string address;  // the robot it was sent to
    bool written = false;  // the write has returned (identity known): the timeout may cancel it
    // Reports of this id that came while the order was being written, by the sample they
    // answer: the order's own is taken once its identity is known, the others dropped.
    std::vector<std::pair<rtps::SampleIdentity, ExecutionResult>> early;
  };

  void CreateEntities();
  void DeleteEntities();
  void Take(Endpoint endpoint, dds::DataReader* reader);
  void Matched(Endpoint endpoint, int count);
  // A robot participant's execute reader or report writer matched (change > 0) or left.
  void Participant(Endpoint endpoint, const rtps::GuidPrefix_t& prefix, int change);
  // Whether the robot of participant `prefix` can take orders and report (with mutex_ held).
  bool ReachableLocked(const rtps::GuidPrefix_t& prefix) const {
    return execute_readers_.count(prefix) > 0 && report_writers_.count(prefix) > 0;
  }
  // The robot of participant `prefix` was lost: ours only if it is the one bound to.
  void Lost(const rtps::GuidPrefix_t& prefix, const std::string& why);
  void LostLocked(const std::string& why);
  // Whether a sample from participant `prefix` is of the robot this client is bound to (the
  // first whose state arrived); with mutex_ held.
  bool OursLocked(const rtps::GuidPrefix_t& prefix) const { return bound_.has_value() && *bound_ == prefix; }
  void ResolveLocked(std::map<std::string, Pending>::iterator it, ExecutionResult result);
  ExecutionResult Local(ExecutionStatus status, const std::string& id, std::string message) const;
  bool ReadyLocked() const;
  void Watch();

  RobotClientOptions options_;
  std::string name_;
  std::atomic<std::uint64_t> next_id_{0};

  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::DataWriter* execute_writer_ = nullptr;
  dds::DataWriter* cancel_writer_ = nullptr;
  dds::DataReader* readers_[kEndpoints] = {nullptr, nullptr, nullptr, nullptr};
  rtps::GUID_t writer_guid_;
  WriterListener writer_listener_{this};
  ReaderListener report_listener_{this, kReport};
  ReaderListener state_listener_{this, kState};
  ReaderListener camera_listener_{this, kCamera};

  mutable std::mutex mutex_;
  std::string incompatible_;  // why a robot heard could not be matched (IncompatibleRobot)
  std::condition_variable changed_;
  int matched_[kEndpoints] = {0, 0, 0, 0};
  std::optional<RobotStateInfo> state_;
  std::optional<rtps::GuidPrefix_t> bound_;  // the robot's participant, from its first state
  std::set<rtps::GuidPrefix_t> execute_readers_, report_writers_;  // robots matched, by participant
  std::map<rtps::GuidPrefix_t, RobotStateInfo> heard_;  // last states of robots not bound (yet)
  struct Seen {
    RobotStateInfo state;
    Clock::time_point time;
  };
  std::map<rtps::GuidPrefix_t, Seen> domain_;  // every robot's last state (Robots())
  Clock::time_point state_time_;
  std::optional<PointCloud> cloud_;
  Clock::time_point cloud_time_;
  bool lost_ = false;  // since the last state
  std::map<std::string, Pending> pending_;
  bool stop_ = false;
  std::thread watchdog_;
};

RobotClient::Impl::Impl(RobotClientOptions options) : options_(std::move(options)) {
  std::string why;
  FG_THROW_UNLESS(options_.IsValid(&why), "robot client options: ", why);
  name_ = !options_.name.empty() ? options_.name
                                 : "robot-client-" + std::to_string(getpid()) + "-" +
                                       std::to_string(g_robot_client_count++);
  try {
    CreateEntities();
  } catch (...) {
    DeleteEntities();
    throw;
  }
  watchdog_ = std::thread([this] { Watch(); });
}

RobotClient::Impl::~Impl() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
  // The orders still pending are cancelled at the robot (their client is gone), the cancels
  // acknowledged (up to half a second) before the participant goes.
  std::vector<idl::ExecuteCancel> cancels;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, p] : pending_) {
      if (!p.written) continue;
      idl::ExecuteCancel c;
      c.request_id(id);
      c.robot(p.address);
      c.request_sequence(p.identity.sequence_number().to64long());
      cancels.push_back(std::move(c));
    }
  }
  if (!cancels.empty() && cancel_writer_ != nullptr && CancelMatched(std::chrono::milliseconds(0))) {
    for (idl::ExecuteCancel& c : cancels) cancel_writer_->write(&c);
    cancel_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 500000000));
  }
  DeleteEntities();
  std::lock_guard<std::mutex> lock(mutex_);
  while (!pending_.empty()) {
    const std::string id = pending_.begin()->first;
    ResolveLocked(pending_.begin(), Local(ExecutionStatus::kClientClosed, id,
                                          "the client was closed before the report came"));
  }
}

void RobotClient::Impl::CreateEntities() {
  const idl::Participant p = idl::CreateParticipant(options_.domain_id, options_.profile_file,
                                                    options_.participant_profile, "fluentgrasp robot client " + name_,
                                                    options_.shm_segment_bytes);
  participant_ = p.participant;
  publisher_ = p.publisher;
  subscriber_ = p.subscriber;
  const idl::RobotTopics topics = idl::CreateRobotTopics(participant_);
  dds::StatusMask mask = dds::StatusMask::data_available();
  mask << dds::StatusMask::subscription_matched() << dds::StatusMask::liveliness_changed()
       << dds::StatusMask::requested_incompatible_qos();
  const dds::DataReaderQos base = subscriber_->get_default_datareader_qos();
  readers_[kReport] = idl::Require(subscriber_->create_datareader(
                               topics.report, idl::ReportReaderQos(base, options_.liveliness_lease_s),
                               &report_listener_, mask),
                           "report reader");
  readers_[kState] = idl::Require(subscriber_->create_datareader(topics.state, idl::RobotStateReaderQos(base),
                                                         &state_listener_, mask),
                          "state reader");
  if (options_.subscribe_camera) {
    readers_[kCamera] = idl::Require(subscriber_->create_datareader(topics.camera, idl::CameraReaderQos(base),
                                                            &camera_listener_, mask),
                             "camera reader");
  }
  execute_writer_ = idl::Require(
      publisher_->create_datawriter(topics.execute,
                                    idl::ExecuteWriterQos(publisher_->get_default_datawriter_qos()),
                                    &writer_listener_, dds::StatusMask::publication_matched()),
      "execute writer");
  cancel_writer_ = idl::Require(
      publisher_->create_datawriter(topics.cancel, idl::ExecuteWriterQos(publisher_->get_default_datawriter_qos())),
      "cancel writer");
  std::lock_guard<std::mutex> lock(mutex_);  // (the readers' listeners run already)
  writer_guid_ = execute_writer_->guid();
}

void RobotClient::Impl::DeleteEntities() {
  if (participant_ == nullptr) return;
  if (execute_writer_ != nullptr) execute_writer_->set_listener(nullptr);
  for (dds::DataReader* reader : readers_) {
    if (reader != nullptr) reader->set_listener(nullptr);
  }
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

bool RobotClient::Impl::ReadyLocked() const {
  return bound_.has_value() && ReachableLocked(*bound_) && state_.has_value() && !lost_;
}

bool RobotClient::Impl::WaitForRobot(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, timeout, [this] { return ReadyLocked(); });
}

bool RobotClient::Impl::WaitForCloud(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  const Clock::time_point since = Clock::now();
  return changed_.wait_for(lock, timeout, [&] { return cloud_.has_value() && cloud_time_ >= since; });
}

std::optional<RobotStateInfo> RobotClient::Impl::LatestState() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<RobotStateInfo> s = state_;
  if (s) s->age_s = std::chrono::duration<double>(Clock::now() - state_time_).count();
  return s;
}

ExecutionResult RobotClient::Impl::Local(ExecutionStatus status, const std::string& id,
                                         std::string message) const {
  ExecutionResult r;
  r.status = status;
  r.request_id = id;
  r.message = std::move(message);
  return r;
}

std::future<ExecutionResult> RobotClient::Impl::Execute(const ExecuteOrder& order,
                                                        std::chrono::milliseconds timeout) {
  const Clock::time_point sent = Clock::now();
  const std::string id =
      !order.request_id.empty() ? order.request_id : name_ + "-exec-" + std::to_string(++next_id_);
  std::future<ExecutionResult> future;
  std::string address;  // the bound robot's: the order reaches it only
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::promise<ExecutionResult> immediate;
    if (!ReadyLocked()) {
      immediate.set_value(Local(ExecutionStatus::kNoRobot, id,
                                "no live robot is matched on domain " +
                                    std::to_string(options_.domain_id) +
                                    (incompatible_.empty() ? " (start fluentgrasp-robot-sim, or WaitForRobot() first)"
                                                           : " (" + incompatible_ + ")")));
      return immediate.get_future();
    }
    if (pending_.count(id) > 0) {
      immediate.set_value(Local(ExecutionStatus::kSendFailed, id, "request id \"" + id + "\" is already pending"));
      return immediate.get_future();
    }
    if (!order.robot.empty() && order.robot != state_->robot && order.robot != state_->address) {
      immediate.set_value(Local(ExecutionStatus::kNoRobot, id,
                                "the order is for robot \"" + order.robot + "\"; this client's robot is \"" +
                                    state_->robot + "\" (" + state_->address + ")"));
      return immediate.get_future();
    }
    address = state_->address;
    Pending& p = pending_[id];
    p.sent = sent;
    p.address = address;
    // A timeout too long to add (milliseconds::max() for "no limit") waits without one.
    p.deadline = timeout >= std::chrono::duration_cast<std::chrono::milliseconds>(Clock::time_point::max() - sent)
                     ? Clock::time_point::max()
                     : sent + std::max(timeout, std::chrono::milliseconds(0));
    future = p.promise.get_future();
  }
  idl::ExecuteRequest wire;
  wire.request_id(id);
  wire.client_id(name_);
  wire.robot(address);
  wire.task_layout(order.task_layout);
  wire.num_attractors(static_cast<int32_t>(order.attractors.cols()));
  wire.dt_s(order.dt_s);
  wire.duration_s(order.duration_s);
  wire.attractors(std::vector<double>(order.attractors.data(),
                                      order.attractors.data() + order.attractors.size()));
  wire.dof_names(order.dof_names);
  wire.q_start(std::vector<double>(order.q_start.data(), order.q_start.data() + order.q_start.size()));
  wire.target_object(order.target_object);
  rtps::WriteParams params;
  const bool written = execute_writer_->write(&wire, params);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = pending_.find(id);
    if (it != pending_.end() && !written) {
      ResolveLocked(it, Local(ExecutionStatus::kSendFailed, id, "the execute request could not be written"));
    } else if (it != pending_.end()) {
      it->second.identity = params.sample_identity();
      it->second.written = true;
      std::vector<std::pair<rtps::SampleIdentity, ExecutionResult>> early;
      early.swap(it->second.early);
      for (auto& [related, result] : early) {
        if (related == it->second.identity) {
          ResolveLocked(it, std::move(result));
          break;
        }
      }
    }
  }
  return future;
}

bool RobotClient::Impl::Cancel(const std::string& request_id) {
  idl::ExecuteCancel cancel;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = pending_.find(request_id);
    if (it == pending_.end()) return false;  // resolved already, or never sent
    cancel.request_id(request_id);
    cancel.robot(it->second.address);
    // (So that the robot keeps a cancel that overtakes its order.)
    if (it->second.identity != rtps::SampleIdentity::unknown()) {
      cancel.request_sequence(it->second.identity.sequence_number().to64long());
    }
  }
  // The cancel topic's endpoints match at discovery, as the order's do; a cancel written
  // before that would be lost (the topic keeps no history), so wait for it, up to a second.
  if (!CancelMatched(std::chrono::seconds(1))) return false;
  return cancel_writer_->write(&cancel);
}

bool RobotClient::Impl::CancelMatched(std::chrono::milliseconds wait) {
  const auto until = Clock::now() + wait;
  dds::PublicationMatchedStatus matched;
  while (cancel_writer_->get_publication_matched_status(matched) == ReturnCode_t::RETCODE_OK &&
         matched.current_count == 0 && Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return matched.current_count > 0;
}

void RobotClient::Impl::ResolveLocked(std::map<std::string, Pending>::iterator it,
                                      ExecutionResult result) {
  result.round_trip_ms = Ms(Clock::now() - it->second.sent);
  if (result.request_id.empty()) result.request_id = it->first;
  it->second.promise.set_value(std::move(result));
  pending_.erase(it);
}

void RobotClient::Impl::Take(Endpoint endpoint, dds::DataReader* reader) {
  try {
    for (;;) {
      dds::SampleInfo info;
      if (endpoint == kReport) {
        idl::ExecutionReport w;
        if (reader->take_next_sample(&w, &info) != ReturnCode_t::RETCODE_OK) return;
        if (!info.valid_data) continue;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          // Another client's execution, or another robot's answer: not ours to resolve.
          if (info.related_sample_identity.writer_guid() != writer_guid_ &&
              info.related_sample_identity != rtps::SampleIdentity::unknown()) {
            continue;
          }
          if (!OursLocked(info.sample_identity.writer_guid().guidPrefix)) continue;
        }
        ExecutionResult r;
        r.status = w.success() ? ExecutionStatus::kSuccess : ExecutionStatus::kFailed;
        r.message = w.message();
        r.request_id = w.request_id();
        r.robot = w.robot();
        r.collisions = w.collisions();
        r.min_clearance_m = w.min_clearance_m();
        r.min_clearance_pair = w.min_clearance_pair();
        r.grasped = w.grasped();
        r.force_closure = w.force_closure();
        r.execution_time_s = w.execution_time_s();
        r.final_q = Eigen::Map<const Eigen::VectorXd>(w.final_q().data(),
                                                      static_cast<Eigen::Index>(w.final_q().size()));
        std::lock_guard<std::mutex> lock(mutex_);
        const auto it = pending_.find(w.request_id());
        if (it == pending_.end()) continue;
        const rtps::SampleIdentity& related = info.related_sample_identity;
        if (related != rtps::SampleIdentity::unknown() && it->second.identity == rtps::SampleIdentity::unknown()) {
          // The order is still being written (its identity not known yet): this may be the
          // report of an earlier order of this id (cancelled at once), kept until it is known.
          it->second.early.emplace_back(related, std::move(r));
          continue;
        }
        if (related != rtps::SampleIdentity::unknown() && related != it->second.identity) {
          continue;  // the report of an earlier order of this id
        }
        ResolveLocked(it, std::move(r));
      } else if (endpoint == kState) {
        idl::RobotState w;
        if (reader->take_next_sample(&w, &info) != ReturnCode_t::RETCODE_OK) return;
        if (!info.valid_data) continue;
        RobotStateInfo s;
        s.robot = w.robot();
        s.dof_names = w.dof_names();
        s.q = Eigen::Map<const Eigen::VectorXd>(w.q().data(), static_cast<Eigen::Index>(w.q().size()));
        s.qd = Eigen::Map<const Eigen::VectorXd>(w.qd().data(), static_cast<Eigen::Index>(w.qd().size()));
        s.executing = w.executing();
        s.request_id = w.request_id();
        const rtps::GuidPrefix_t prefix = info.sample_identity.writer_guid().guidPrefix;
        s.address = idl::RobotAddress(prefix);
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (domain_.count(prefix) > 0 || domain_.size() < 64) domain_[prefix] = Seen{s, Clock::now()};
          if (!options_.robot.empty() && s.robot != options_.robot) continue;  // another kind of robot
          // The first robot heard that can take orders and report is this client's (again
          // after the one it had was lost).
          if (!bound_ && ReachableLocked(prefix)) {
            bound_ = prefix;
            heard_.clear();
          }
          if (!OursLocked(prefix)) {
            // Kept for when its endpoints match (a robot that publishes seldom binds then,
            // not a period later); a few robots at most.
            if (!bound_ && (heard_.count(prefix) > 0 || heard_.size() < 16)) heard_[prefix] = std::move(s);
            continue;
          }
          state_ = std::move(s);
          state_time_ = Clock::now();
          lost_ = false;
        }
        changed_.notify_all();
      } else if (endpoint == kCamera) {
        sensor_msgs::msg::PointCloud2 w;
        if (reader->take_next_sample(&w, &info) != ReturnCode_t::RETCODE_OK) return;
        if (!info.valid_data) continue;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (!OursLocked(info.sample_identity.writer_guid().guidPrefix)) continue;
        }
        PointCloud c = CloudFromWire(&w);
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (!OursLocked(info.sample_identity.writer_guid().guidPrefix)) continue;  // (lost meanwhile)
          cloud_ = std::move(c);
          cloud_time_ = Clock::now();
        }
        changed_.notify_all();
      } else {
        return;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fg::client %s: %s\n", name_.c_str(), e.what());
  } catch (...) {  // (a user's state callback may throw anything; not through DDS's thread)
    std::fprintf(stderr, "fg::client %s: a callback threw\n", name_.c_str());
  }
}

void RobotClient::Impl::Matched(Endpoint endpoint, int count) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    matched_[endpoint] = count;
    if (endpoint == kReport && count == 0) LostLocked("it left (its report writer is gone)");
  }
  changed_.notify_all();
}

void RobotClient::Impl::Participant(Endpoint endpoint, const rtps::GuidPrefix_t& prefix, int change) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::set<rtps::GuidPrefix_t>& set = endpoint == kExecute ? execute_readers_ : report_writers_;
    if (change > 0) set.insert(prefix);
    // A robot heard before it could take orders is bound once it can, with its last state.
    const auto heard = heard_.find(prefix);
    if (change > 0 && !bound_ && ReachableLocked(prefix) && heard != heard_.end()) {
      bound_ = prefix;
      state_ = std::move(heard->second);
      state_time_ = Clock::now();
      lost_ = false;
      heard_.clear();
    }
    if (change < 0) {
      set.erase(prefix);
      heard_.erase(prefix);
      domain_.erase(prefix);
      if (bound_.has_value() && *bound_ == prefix) LostLocked("it left (its endpoints are gone)");
    }
  }
  changed_.notify_all();
}

void RobotClient::Impl::Lost(const rtps::GuidPrefix_t& prefix, const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (bound_.has_value() && *bound_ != prefix) return;  // another robot of the domain
    LostLocked(why);
  }
  changed_.notify_all();
}

void RobotClient::Impl::LostLocked(const std::string& why) {
  lost_ = true;
  // Unbound: the next robot heard that can take orders is this client's (a restarted robot-sim
  // has a new participant).
  if (bound_) heard_.erase(*bound_);
  bound_.reset();
  state_.reset();
  cloud_.reset();
  while (!pending_.empty()) {
    const auto it = pending_.begin();
    const std::string id = it->first;
    const int ms = static_cast<int>(Ms(Clock::now() - it->second.sent));
    ResolveLocked(it, Local(ExecutionStatus::kRobotLost, id,
                            "the robot was lost: " + why + " (" + std::to_string(ms) +
                                " ms after the request)"));
  }
}

void RobotClient::Impl::Watch() {
  const auto silence = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.robot_silence_s));
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    changed_.wait_for(lock, std::chrono::milliseconds(20));
    if (stop_) break;
    const Clock::time_point now = Clock::now();
    // Silent since the last state or the last order, whichever is later: a robot of a slow
    // state rate is not lost the moment an order goes out.
    Clock::time_point heard = state_time_;
    for (const auto& [id, p] : pending_) heard = std::max(heard, p.sent);
    if (!pending_.empty() && state_ && !lost_ && now - heard > silence) {
      LostLocked("its state has been silent for " + std::to_string(static_cast<int>(Ms(now - state_time_))) +
                 " ms, " + std::to_string(static_cast<int>(Ms(now - heard))) + " ms since the last order");
    }
    // An order given up on is cancelled at the robot (ExecuteCancel: a queued one is not
    // started, a running one stops), the cancel written before the caller hears of the timeout,
    // so that an order sent again under the same id is not the one cancelled.
    struct GivenUp {
      idl::ExecuteCancel cancel;
      std::promise<ExecutionResult> promise;
      ExecutionResult result;
    };
    std::vector<GivenUp> given_up;
    for (auto it = pending_.begin(); it != pending_.end();) {
      const auto next = std::next(it);
      // (Not while its write is under way: the cancel names the order's sample; next round.)
      if (now >= it->second.deadline && it->second.written) {
        Pending& p = it->second;
        GivenUp g;
        g.result = Local(ExecutionStatus::kReportTimeout, it->first,
                         "no execution report within " + std::to_string(static_cast<int>(Ms(p.deadline - p.sent))) +
                             " ms");
        g.result.round_trip_ms = Ms(now - p.sent);
        g.result.request_id = it->first;
        g.cancel.request_id(it->first);
        g.cancel.robot(p.address);
        if (p.identity != rtps::SampleIdentity::unknown()) {
          g.cancel.request_sequence(p.identity.sequence_number().to64long());
        }
        g.promise = std::move(p.promise);
        pending_.erase(it);
        given_up.push_back(std::move(g));
      }
      it = next;
    }
    if (!given_up.empty()) {
      lock.unlock();  // (a write may deliver in this process: the listeners take the lock)
      const bool can_cancel = CancelMatched(std::chrono::milliseconds(0));
      for (GivenUp& g : given_up) {
        const bool cancelled = can_cancel && cancel_writer_->write(&g.cancel);
        g.result.message += cancelled ? " (the order is cancelled at the robot)"
                                      : " (the order could not be cancelled: the robot takes no cancels)";
        g.promise.set_value(std::move(g.result));
      }
      lock.lock();
    }
  }
}

RobotClient::RobotClient(RobotClientOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
RobotClient::~RobotClient() = default;
bool RobotClient::WaitForRobot(std::chrono::milliseconds timeout) { return impl_->WaitForRobot(timeout); }
bool RobotClient::Cancel(const std::string& request_id) { return impl_->Cancel(request_id); }
bool RobotClient::WaitForCloud(std::chrono::milliseconds timeout) { return impl_->WaitForCloud(timeout); }
std::optional<RobotStateInfo> RobotClient::LatestState() const { return impl_->LatestState(); }
std::string RobotClient::IncompatibleRobot() const { return impl_->IncompatibleRobot(); }
std::optional<PointCloud> RobotClient::LatestCloud() const { return impl_->LatestCloud(); }
std::vector<RobotStateInfo> RobotClient::Robots() const { return impl_->Robots(); }
std::future<ExecutionResult> RobotClient::Execute(const ExecuteOrder& order,
                                                  std::chrono::milliseconds timeout) {
  return impl_->Execute(order, timeout);
}
int RobotClient::pending() const { return impl_->pending(); }
const std::string& RobotClient::name() const { return impl_->name(); }

}  // namespace fg::client
