// The DDS side of fg::client: one participant with a request writer and reply, progress and
// status readers; pending requests keyed by the request id and by the request's sample
// identity; a watchdog that times requests out and declares silent services lost.

#include "fg/client/planning_client.h"

#include <fastdds/rtps/common/WriteParams.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "fg/idl/fluentgraspPubSubTypes.h"
#include "fg/idl/wire.h"
#include "fg/models/error.h"
#include "translation.h"

namespace fg::client {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

rtps::GuidPrefix_t PrefixOf(const rtps::InstanceHandle_t& handle) {
  return rtps::iHandle2GUID(handle).guidPrefix;
}

std::atomic<int> g_client_count{0};

}  // namespace

const char* ToString(ReplyStatus status) {
  switch (status) {
    case ReplyStatus::kSuccess:
      return "success";
    case ReplyStatus::kTimeout:
      return "timeout";
    case ReplyStatus::kNotConverged:
      return "not_converged";
    case ReplyStatus::kTargetNotReached:
      return "target_not_reached";
    case ReplyStatus::kInCollision:
      return "in_collision";
    case ReplyStatus::kStartInCollision:
      return "start_in_collision";
    case ReplyStatus::kTargetOutOfReach:
      return "target_out_of_reach";
    case ReplyStatus::kInvalidOptions:
      return "invalid_options";
    case ReplyStatus::kInvalidInput:
      return "invalid_input";
    case ReplyStatus::kCancelled:
      return "cancelled";
    case ReplyStatus::kMalformedRequest:
      return "malformed_request";
    case ReplyStatus::kInvalidRequest:
      return "invalid_request";
    case ReplyStatus::kBusy:
      return "busy";
    case ReplyStatus::kInternalError:
      return "internal_error";
    case ReplyStatus::kShuttingDown:
      return "shutting_down";
    case ReplyStatus::kServiceLost:
      return "service_lost";
    case ReplyStatus::kNoService:
      return "no_service";
    case ReplyStatus::kReplyTimeout:
      return "reply_timeout";
    case ReplyStatus::kClientClosed:
      return "client_closed";
    case ReplyStatus::kSendFailed:
      return "send_failed";
    case ReplyStatus::kProtocolError:
      return "protocol_error";
  }
  return "unknown";
}

PointCloud MakeXyzCloud(const Eigen::Ref<const Eigen::Matrix3Xf>& p_C,
                        const std::string& frame_id) {
  PointCloud c;
  c.frame_id = frame_id;
  c.height = 1;
  c.width = static_cast<std::uint32_t>(p_C.cols());
  c.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
  c.point_step = 16;
  c.row_step = c.point_step * c.width;
  c.data.assign(static_cast<size_t>(c.row_step), 0);
  bool dense = true;
  for (Eigen::Index i = 0; i < p_C.cols(); ++i) {
    const float p[3] = {p_C(0, i), p_C(1, i), p_C(2, i)};
    std::memcpy(c.data.data() + i * c.point_step, p, sizeof(p));
    dense = dense && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  }
  c.is_dense = dense;
  return c;
}

bool ClientOptions::IsValid(std::string* why) const {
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
  if (!(service_silence_s > 0.0 && service_silence_s <= 600.0)) {
    return fail("service silence must be in (0, 600] s, got " + std::to_string(service_silence_s));
  }
  if (shm_segment_bytes != 0 && shm_segment_bytes < 65536) {
    return fail("the shared-memory segment must be 0 (the profile's) or at least 65536 bytes, got " +
                std::to_string(shm_segment_bytes));
  }
  return true;
}

class PlanningClient::Impl {
 public:
  explicit Impl(ClientOptions options);
  ~Impl();

  bool WaitForService(std::chrono::milliseconds timeout);
  std::future<ClientPlanReply> Plan(const ClientPlanRequest& request,
                                    std::chrono::milliseconds timeout, ProgressCallback progress);
  std::vector<ServiceInfo> Services() const;
  bool Cancel(const std::string& request_id);
  int pending() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(pending_.size());
  }
  const std::string& name() const { return name_; }
  ClientStats stats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stats_;
  }

 private:
  enum Endpoint { kRequest, kReply, kProgress, kStatus, kEndpoints };

  class WriterListener : public dds::DataWriterListener {
   public:
    explicit WriterListener(Impl* impl) : impl_(impl) {}
    void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
      impl_->Matched(kRequest, s.current_count_change, s.current_count, s.last_subscription_handle);
    }

   private:
    Impl* impl_;
  };

  class ReaderListener : public dds::DataReaderListener {
   public:
    ReaderListener(Impl* impl, Endpoint endpoint) : impl_(impl), endpoint_(endpoint) {}
    void on_data_available(dds::DataReader* reader) override { impl_->Take(endpoint_, reader); }
    void on_subscription_matched(dds::DataReader*,
                                 const dds::SubscriptionMatchedStatus& s) override {
      impl_->Matched(endpoint_, s.current_count_change, s.current_count, s.last_publication_handle);
    }
    void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
      if (s.not_alive_count_change > 0 || s.alive_count_change < 0) {
        impl_->Lost(PrefixOf(s.last_publication_handle), "its liveliness was lost");
      }
    }
    void on_requested_incompatible_qos(dds::DataReader*, const dds::RequestedIncompatibleQosStatus& s) override {
      if (s.total_count_change > 0 && endpoint_ == kStatus) impl_->Incompatible(s.last_policy_id);
    }

   private:
    Impl* impl_;
    Endpoint endpoint_;
  };
  void Incompatible(dds::QosPolicyId_t policy) {
    const std::string why = idl::IncompatibleQosWhy("fluentgrasp-service", options_.domain_id, options_.liveliness_lease_s,
                                                    static_cast<int>(policy), "ClientOptions::liveliness_lease_s");
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.incompatible_services;
    stats_.incompatible_why = why;
  }

  struct Instance {
    ServiceInfo info;
    Clock::time_point last_heard;
    bool lost = false;  // (forgotten a minute after it was lost: restarts do not pile up)
  };

  struct Pending {
    std::promise<ClientPlanReply> promise;
    Clock::time_point sent;
    Clock::time_point deadline;
    rtps::GuidPrefix_t service;
    std::string service_id;
    ProgressCallback progress;
    bool has_identity = false;
    rtps::SampleIdentity identity;
  };

  void CreateEntities();
  void DeleteEntities();
  void Take(Endpoint endpoint, dds::DataReader* reader);
  void TakeReplies(dds::DataReader* reader);
  void TakeProgress(dds::DataReader* reader);
  void TakeStatus(dds::DataReader* reader);
  void Matched(Endpoint endpoint, int change, int count, const rtps::InstanceHandle_t& handle);
  void Lost(const rtps::GuidPrefix_t& prefix, const std::string& why);
  void LostLocked(const rtps::GuidPrefix_t& prefix, const std::string& why);
  void Watch();
  // With mutex_ held: resolves and forgets a pending request.
  void ResolveLocked(std::map<std::string, Pending>::iterator it, ClientPlanReply reply);
  ClientPlanReply Local(ReplyStatus status, const std::string& request_id,
                        std::string message) const;
  bool ReadyLocked(const rtps::GuidPrefix_t& prefix, const Instance& instance) const;

  ClientOptions options_;
  std::string name_;
  std::atomic<std::uint64_t> next_id_{0};

  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::DataWriter* request_writer_ = nullptr;
  dds::DataWriter* cancel_writer_ = nullptr;
  dds::DataReader* readers_[kEndpoints] = {nullptr, nullptr, nullptr, nullptr};
  rtps::GUID_t writer_guid_;
  WriterListener writer_listener_{this};
  ReaderListener reply_listener_{this, kReply};
  ReaderListener progress_listener_{this, kProgress};
  ReaderListener status_listener_{this, kStatus};

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::map<rtps::GuidPrefix_t, Instance> instances_;
  std::set<rtps::GuidPrefix_t> matched_[kEndpoints];  // remote participants per endpoint
  std::map<std::string, Pending> pending_;
  std::map<rtps::SampleIdentity, std::string> by_identity_;
  // The highest sequence number of a request whose identity was recorded: a reply to one at or
  // below it that is not in by_identity_ answers a request resolved already.
  rtps::SequenceNumber_t last_recorded_;
  std::mutex write_mutex_;  // request writes one at a time (taken before mutex_)
  ClientStats stats_;

  bool stop_ = false;
  std::thread watchdog_;
};

PlanningClient::Impl::Impl(ClientOptions options) : options_(std::move(options)) {
  std::string why;
  FG_THROW_UNLESS(options_.IsValid(&why), "client options: ", why);
  name_ = !options_.name.empty()
              ? options_.name
              : "client-" + std::to_string(getpid()) + "-" + std::to_string(g_client_count++);
  try {
    CreateEntities();
  } catch (...) {
    DeleteEntities();
    throw;
  }
  watchdog_ = std::thread([this] { Watch(); });
}

PlanningClient::Impl::~Impl() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
  DeleteEntities();  // no callback runs after this
  std::lock_guard<std::mutex> lock(mutex_);
  while (!pending_.empty()) {
    const std::string id = pending_.begin()->first;
    ResolveLocked(pending_.begin(), Local(ReplyStatus::kClientClosed, id,
                                          "the client was closed before the reply came"));
  }
}

void PlanningClient::Impl::CreateEntities() {
  const idl::Participant p = idl::CreateParticipant(options_.domain_id, options_.profile_file,
                                                    options_.participant_profile, "fluentgrasp client " + name_,
                                                    options_.shm_segment_bytes);
  participant_ = p.participant;
  publisher_ = p.publisher;
  subscriber_ = p.subscriber;
  const idl::PlanTopics topics = idl::CreatePlanTopics(participant_);
  dds::Topic* request_topic = topics.request;
  dds::Topic* reply_topic = topics.reply;
  dds::Topic* progress_topic = topics.progress;
  dds::Topic* status_topic = topics.status;

  const double lease = options_.liveliness_lease_s;
  dds::StatusMask reader_mask = dds::StatusMask::data_available();
  reader_mask << dds::StatusMask::subscription_matched() << dds::StatusMask::liveliness_changed()
              << dds::StatusMask::requested_incompatible_qos();
  readers_[kReply] =
      idl::Require(subscriber_->create_datareader(
               reply_topic, idl::ReplyReaderQos(subscriber_->get_default_datareader_qos(), lease),
               &reply_listener_, reader_mask),
           "reply reader");
  readers_[kProgress] = idl::Require(
      subscriber_->create_datareader(
          progress_topic, idl::ProgressReaderQos(subscriber_->get_default_datareader_qos(), lease),
          &progress_listener_, reader_mask),
      "progress reader");
  readers_[kStatus] =
      idl::Require(subscriber_->create_datareader(
               status_topic, idl::StatusReaderQos(subscriber_->get_default_datareader_qos(), lease),
               &status_listener_, reader_mask),
           "status reader");
  request_writer_ =
      idl::Require(publisher_->create_datawriter(
               request_topic, idl::RequestWriterQos(publisher_->get_default_datawriter_qos()),
               &writer_listener_, dds::StatusMask::publication_matched()),
           "request writer");
  {
    std::lock_guard<std::mutex> lock(mutex_);  // (the readers' listeners run already)
    writer_guid_ = request_writer_->guid();
  }
  cancel_writer_ = idl::Require(
      publisher_->create_datawriter(topics.cancel, idl::RequestWriterQos(publisher_->get_default_datawriter_qos())),
      "cancel writer");
}

bool PlanningClient::Impl::Cancel(const std::string& request_id) {
  idl::PlanCancel cancel;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = pending_.find(request_id);
    if (it == pending_.end()) return false;  // resolved already, or never sent
    cancel.request_id(request_id);
    cancel.service_id(it->second.service_id);
    // (So that the service keeps a cancel that overtakes its request.)
    if (it->second.has_identity) cancel.request_sequence(it->second.identity.sequence_number().to64long());
  }
  // The cancel topic's endpoints match at discovery, as the request's do; a cancel written
  // before that would be lost (the topic keeps no history), so wait for it, up to a second.
  const auto until = Clock::now() + std::chrono::seconds(1);
  dds::PublicationMatchedStatus matched;
  while (cancel_writer_->get_publication_matched_status(matched) == ReturnCode_t::RETCODE_OK &&
         matched.current_count == 0 && Clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (matched.current_count == 0) return false;
  return cancel_writer_->write(&cancel);
}

void PlanningClient::Impl::DeleteEntities() {
  if (participant_ == nullptr) return;
  if (request_writer_ != nullptr) request_writer_->set_listener(nullptr);
  for (dds::DataReader* reader : readers_) {
    if (reader != nullptr) reader->set_listener(nullptr);
  }
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

bool PlanningClient::Impl::ReadyLocked(const rtps::GuidPrefix_t& prefix,
                                       const Instance& instance) const {
  if (instance.lost) return false;
  for (const auto& matched : matched_) {
    if (matched.count(prefix) == 0) return false;
  }
  return true;
}

bool PlanningClient::Impl::WaitForService(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, timeout, [this] {
    for (const auto& [prefix, instance] : instances_) {
      if (ReadyLocked(prefix, instance)) return true;
    }
    return false;
  });
}

std::vector<ServiceInfo> PlanningClient::Impl::Services() const {
  std::lock_guard<std::mutex> lock(mutex_);
  const Clock::time_point now = Clock::now();
  std::vector<ServiceInfo> out;
  for (const auto& [prefix, instance] : instances_) {
    if (!ReadyLocked(prefix, instance)) continue;
    ServiceInfo info = instance.info;
    info.last_heard_s = std::chrono::duration<double>(now - instance.last_heard).count();
    out.push_back(std::move(info));
  }
  std::sort(out.begin(), out.end(), [](const ServiceInfo& a, const ServiceInfo& b) {
    return a.load < b.load || (a.load == b.load && a.queue_length < b.queue_length);
  });
  return out;
}

ClientPlanReply PlanningClient::Impl::Local(ReplyStatus status, const std::string& request_id,
                                            std::string message) const {
  ClientPlanReply reply;
  reply.status = status;
  reply.status_name = ToString(status);
  reply.request_id = request_id;
  reply.message = std::move(message);
  return reply;
}

std::future<ClientPlanReply> PlanningClient::Impl::Plan(const ClientPlanRequest& request,
                                                        std::chrono::milliseconds timeout,
                                                        ProgressCallback progress) {
  const Clock::time_point sent = Clock::now();
  const std::string request_id =
      !request.request_id.empty() ? request.request_id : name_ + "-" + std::to_string(++next_id_);
  std::future<ClientPlanReply> future;
  std::string service_id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // The least loaded live instance.
    const std::pair<const rtps::GuidPrefix_t, Instance>* best = nullptr;
    for (const auto& entry : instances_) {
      if (!ReadyLocked(entry.first, entry.second)) continue;
      const ServiceInfo& i = entry.second.info;
      const double load = (i.busy_workers + i.queue_length) / std::max(1.0, double(i.workers));
      const double best_load =
          best ? (best->second.info.busy_workers + best->second.info.queue_length) /
                     std::max(1.0, double(best->second.info.workers))
               : 0.0;
      if (best == nullptr || load < best_load) best = &entry;
    }
    std::promise<ClientPlanReply> immediate;
    if (best == nullptr) {
      immediate.set_value(Local(ReplyStatus::kNoService, request_id,
                                "no live fluentgrasp-service is matched on domain " +
                                    std::to_string(options_.domain_id) +
                                    (stats_.incompatible_why.empty() ? " (start one, or WaitForService() first)"
                                                                     : " (" + stats_.incompatible_why + ")")));
      return immediate.get_future();
    }
    if (pending_.count(request_id) > 0) {
      immediate.set_value(Local(ReplyStatus::kInvalidRequest, request_id,
                                "request id \"" + request_id + "\" is already pending"));
      return immediate.get_future();
    }
    Pending& p = pending_[request_id];
    p.sent = sent;
    // A timeout too long to add (milliseconds::max() for "no limit") waits without one.
    p.deadline = timeout >= std::chrono::duration_cast<std::chrono::milliseconds>(Clock::time_point::max() - sent)
                     ? Clock::time_point::max()
                     : sent + std::max(timeout, std::chrono::milliseconds(0));
    p.service = best->first;
    p.service_id = best->second.info.instance_id;
    p.progress = std::move(progress);
    service_id = p.service_id;
    future = p.promise.get_future();
    progress = p.progress;  // for the flag below
  }
  try {
    idl::PlanRequest wire;
    TranslateRequest(request, request_id, name_, service_id, static_cast<bool>(progress), &wire);
    rtps::WriteParams params;
    // One write at a time, its sequence number recorded before the next: a reply to a sequence
    // number at or below the last recorded that is not pending answers a request resolved
    // already; only the one write in flight can be answered before it is recorded.
    std::lock_guard<std::mutex> one_write(write_mutex_);
    const bool written = request_writer_->write(&wire, params);
    std::lock_guard<std::mutex> lock(mutex_);
    if (written && last_recorded_ < params.sample_identity().sequence_number()) {
      last_recorded_ = params.sample_identity().sequence_number();
    }
    const auto it = pending_.find(request_id);
    if (it == pending_.end()) return future;  // already resolved (reply, loss, timeout)
    if (!written) {
      ResolveLocked(
          it, Local(ReplyStatus::kSendFailed, request_id, "the request could not be written"));
    } else {
      ++stats_.requests_sent;
      it->second.has_identity = true;
      it->second.identity = params.sample_identity();
      by_identity_[params.sample_identity()] = request_id;
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = pending_.find(request_id);
    if (it != pending_.end()) {
      ResolveLocked(it, Local(ReplyStatus::kSendFailed, request_id,
                              std::string("the request could not be written: ") + e.what()));
    }
  }
  return future;
}

void PlanningClient::Impl::ResolveLocked(std::map<std::string, Pending>::iterator it,
                                         ClientPlanReply reply) {
  Pending& p = it->second;
  reply.round_trip_ms = Ms(Clock::now() - p.sent);
  if (reply.request_id.empty()) reply.request_id = it->first;
  if (reply.service_id.empty()) reply.service_id = p.service_id;
  if (p.has_identity) by_identity_.erase(p.identity);
  p.promise.set_value(std::move(reply));
  pending_.erase(it);
}

void PlanningClient::Impl::Take(Endpoint endpoint, dds::DataReader* reader) {
  try {
    switch (endpoint) {
      case kReply:
        TakeReplies(reader);
        break;
      case kProgress:
        TakeProgress(reader);
        break;
      case kStatus:
        TakeStatus(reader);
        break;
      default:
        break;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fg::client %s: %s\n", name_.c_str(), e.what());
  } catch (...) {  // (a user's progress callback may throw anything; not through DDS's thread)
    std::fprintf(stderr, "fg::client %s: a callback threw\n", name_.c_str());
  }
}

void PlanningClient::Impl::TakeReplies(dds::DataReader* reader) {
  for (;;) {
    idl::PlanReply wire;
    dds::SampleInfo info;
    if (reader->take_next_sample(&wire, &info) != ReturnCode_t::RETCODE_OK) return;
    if (!info.valid_data) continue;
    const rtps::SampleIdentity& related = info.related_sample_identity;
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = pending_.end();
    if (related.writer_guid() == writer_guid_) {
      const auto by_id = by_identity_.find(related);
      if (by_id == by_identity_.end() && !(last_recorded_ < related.sequence_number())) {
        // A request of ours that is resolved already (timed out, lost): a late reply, not one
        // for a newer request that reuses its id (the write in flight, if any, has a higher
        // sequence number).
        ++stats_.unmatched_replies;
        continue;
      }
      // Not recorded yet: the reply overtook the bookkeeping after write(); use the payload.
      it = pending_.find(by_id != by_identity_.end() ? by_id->second : wire.request_id());
    } else if (related == rtps::SampleIdentity::unknown()) {
      it = pending_.find(wire.request_id());
    } else {
      ++stats_.others_replies;
      continue;  // another client's reply
    }
    if (it == pending_.end()) {
      ++stats_.unmatched_replies;  // resolved already (timeout, loss), or a duplicate: drop
      continue;
    }
    if (wire.request_id() != it->first ||
        (it->second.has_identity && related != rtps::SampleIdentity::unknown() &&
         related != it->second.identity)) {
      ResolveLocked(it, Local(ReplyStatus::kProtocolError, it->first,
                              "the reply to request \"" + it->first + "\" carries request id \"" +
                                  wire.request_id() + "\" or another sample identity"));
      continue;
    }
    ++stats_.replies;
    // (A reply that cannot be taken in still resolves its request, naming why.)
    ClientPlanReply reply;
    try {
      reply = TranslateReply(wire);
    } catch (const std::exception& e) {
      reply = Local(ReplyStatus::kProtocolError, it->first, std::string("the reply could not be read: ") + e.what());
    }
    ResolveLocked(it, std::move(reply));
  }
}

void PlanningClient::Impl::TakeProgress(dds::DataReader* reader) {
  for (;;) {
    idl::PlanProgress wire;
    dds::SampleInfo info;
    if (reader->take_next_sample(&wire, &info) != ReturnCode_t::RETCODE_OK) return;
    if (!info.valid_data) continue;
    ProgressCallback callback;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // Progress names the request's sample as its reply does: another client's request of the
      // same id is not ours (a service that does not relate it is matched by the id alone).
      const rtps::SampleIdentity& related = info.related_sample_identity;
      if (related != rtps::SampleIdentity::unknown() && related.writer_guid() != writer_guid_) continue;
      const auto by_id = by_identity_.find(related);
      // (Of an earlier request of ours resolved already, not of a newer one reusing its id.)
      if (related != rtps::SampleIdentity::unknown() && by_id == by_identity_.end() &&
          !(last_recorded_ < related.sequence_number())) {
        continue;
      }
      const auto it = pending_.find(by_id != by_identity_.end() ? by_id->second : wire.request_id());
      if (it == pending_.end() || !it->second.progress) continue;
      if (PrefixOf(info.publication_handle) != it->second.service) continue;
      callback = it->second.progress;
      ++stats_.progress;
    }
    PlanProgress p;
    p.request_id = wire.request_id();
    p.iteration = wire.iteration();
    p.max_iterations = wire.max_iterations();
    p.total = wire.total();
    p.terms = wire.terms();
    p.time_ms = wire.time_ms();
    callback(p);  // outside the lock; on the thread that takes the replies too (kept short)
  }
}

void PlanningClient::Impl::TakeStatus(dds::DataReader* reader) {
  for (;;) {
    idl::ServiceStatus wire;
    dds::SampleInfo info;
    if (reader->take_next_sample(&wire, &info) != ReturnCode_t::RETCODE_OK) return;
    if (!info.valid_data) continue;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      Instance& instance = instances_[PrefixOf(info.publication_handle)];
      instance.info = TranslateStatus(wire);
      instance.last_heard = Clock::now();
      instance.lost = false;
    }
    changed_.notify_all();
  }
}

void PlanningClient::Impl::Matched(Endpoint endpoint, int change, int count,
                                   const rtps::InstanceHandle_t& handle) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Fast DDS 2.9 names the remote endpoint only when a match is added.
    if (change > 0) matched_[endpoint].insert(PrefixOf(handle));
    if (change < 0 && count == 0) matched_[endpoint].clear();
    if (change < 0 && count == 0 && endpoint == kReply) {
      // No reply writer left: nothing can answer the pending requests. (A request reader that
      // goes first is a service stopping: its replies may still come.)
      std::vector<rtps::GuidPrefix_t> all;
      for (const auto& entry : instances_) all.push_back(entry.first);
      for (const auto& prefix : all) LostLocked(prefix, "it left (its reply writer is gone)");
    }
  }
  changed_.notify_all();
}

void PlanningClient::Impl::Lost(const rtps::GuidPrefix_t& prefix, const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    LostLocked(prefix, why);
  }
  changed_.notify_all();
}

void PlanningClient::Impl::LostLocked(const rtps::GuidPrefix_t& prefix, const std::string& why) {
  auto instance = instances_.find(prefix);
  std::string id = "(unknown instance)";
  if (instance != instances_.end()) {
    instance->second.lost = true;
    id = instance->second.info.instance_id;
  }
  for (auto it = pending_.begin(); it != pending_.end();) {
    auto next = std::next(it);
    if (it->second.service == prefix) {
      ResolveLocked(it,
                    Local(ReplyStatus::kServiceLost, it->first,
                          "service " + id + " was lost: " + why + " (" +
                              std::to_string(static_cast<int>(Ms(Clock::now() - it->second.sent))) +
                              " ms after the request)"));
    }
    it = next;
  }
}

void PlanningClient::Impl::Watch() {
  const auto silence = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.service_silence_s));
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    changed_.wait_for(lock, std::chrono::milliseconds(20));
    if (stop_) break;
    const Clock::time_point now = Clock::now();
    for (auto it = instances_.begin(); it != instances_.end();) {
      it = it->second.lost && now - it->second.last_heard > std::chrono::minutes(1) ? instances_.erase(it)
                                                                                      : std::next(it);
    }
    for (auto& [prefix, instance] : instances_) {
      if (!instance.lost && now - instance.last_heard > silence) {
        LostLocked(prefix, "its heartbeat has been silent for " +
                               std::to_string(static_cast<int>(Ms(now - instance.last_heard))) +
                               " ms");
      }
    }
    // A request given up on is cancelled at the service too (its worker is freed at the next
    // iteration): the cancel is written before the caller hears of the timeout, so that a
    // request the caller sends again under the same id is not the one cancelled.
    struct GivenUp {
      idl::PlanCancel cancel;
      std::promise<ClientPlanReply> promise;
      ClientPlanReply reply;
    };
    std::vector<GivenUp> given_up;
    for (auto it = pending_.begin(); it != pending_.end();) {
      auto next = std::next(it);
      if (now >= it->second.deadline) {
        Pending& p = it->second;
        GivenUp g;
        g.reply = Local(ReplyStatus::kReplyTimeout, it->first,
                        "no reply from " + p.service_id + " within " +
                            std::to_string(static_cast<int>(Ms(p.deadline - p.sent))) +
                            " ms (the request is cancelled at the service)");
        g.reply.round_trip_ms = Ms(now - p.sent);
        g.reply.service_id = p.service_id;
        g.cancel.request_id(it->first);
        g.cancel.service_id(p.service_id);
        if (p.has_identity) g.cancel.request_sequence(p.identity.sequence_number().to64long());
        g.promise = std::move(p.promise);
        if (p.has_identity) by_identity_.erase(p.identity);
        pending_.erase(it);
        given_up.push_back(std::move(g));
      }
      it = next;
    }
    if (!given_up.empty()) {
      lock.unlock();  // (a write may deliver in this process: the listeners take the lock)
      for (GivenUp& g : given_up) {
        cancel_writer_->write(&g.cancel);
        g.promise.set_value(std::move(g.reply));
      }
      lock.lock();
    }
  }
}

PlanningClient::PlanningClient(ClientOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}

PlanningClient::~PlanningClient() = default;

bool PlanningClient::WaitForService(std::chrono::milliseconds timeout) {
  return impl_->WaitForService(timeout);
}

std::future<ClientPlanReply> PlanningClient::Plan(const ClientPlanRequest& request,
                                                  std::chrono::milliseconds timeout,
                                                  ProgressCallback progress) {
  return impl_->Plan(request, timeout, std::move(progress));
}

std::vector<ServiceInfo> PlanningClient::Services() const { return impl_->Services(); }

bool PlanningClient::Cancel(const std::string& request_id) { return impl_->Cancel(request_id); }

int PlanningClient::pending() const { return impl_->pending(); }

ClientStats PlanningClient::stats() const { return impl_->stats(); }

const std::string& PlanningClient::name() const { return impl_->name(); }

}  // namespace fg::client
