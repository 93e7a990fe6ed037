// The DDS side of fluentgrasp-service: the participant, the four topics, the request listener,
// the reply/progress/status writers, and the worker pool that plans.

#include "fg/service/planning_service.h"

#include <fastdds/rtps/common/WriteParams.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <map>
#include <memory>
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
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include "fg/idl/fluentgraspPubSubTypes.h"
#include "fg/idl/wire.h"
#include "fg/models/error.h"
#include "fg/models/scenario.h"
#include "plan_job.h"
#include "scene_cache.h"
#include "task_map_cache.h"
#include "translation.h"
#include "worker_pool.h"

namespace fg::service {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {

constexpr char kVersion[] = "0.1.0";

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

std::string MakeInstanceId() {
  char host[256] = "host";
  gethostname(host, sizeof(host) - 1);
  std::random_device random;
  char buffer[320];
  std::snprintf(buffer, sizeof(buffer), "%s-%d-%06x", host, static_cast<int>(getpid()),
                random() & 0xffffffu);
  return buffer;
}

std::string Hostname() {
  char host[256] = "";
  gethostname(host, sizeof(host) - 1);
  return host;
}

}  // namespace

bool ServiceOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (domain_id < 0 || domain_id > 232) {
    return fail("domain id " + std::to_string(domain_id) + " is outside [0, 232]");
  }
  if (workers < 0 || workers > 256) {
    return fail("workers is " + std::to_string(workers) + "; it must be in [0, 256] (0 = cores)");
  }
  if (queue_capacity < 1 || queue_capacity > 100000) {
    return fail("queue capacity is " + std::to_string(queue_capacity) +
                "; it must be in [1, 100000]");
  }
  if (!(liveliness_lease_s > 0.0 && liveliness_lease_s <= 60.0)) {
    return fail("liveliness lease is " + std::to_string(liveliness_lease_s) +
                " s; it must be in (0, 60]");
  }
  if (!(heartbeat_period_s > 0.0 && heartbeat_period_s <= liveliness_lease_s / 2.0)) {
    return fail("heartbeat period is " + std::to_string(heartbeat_period_s) +
                " s; it must be in (0, lease / 2 = " + std::to_string(liveliness_lease_s / 2.0) +
                "] s");
  }
  if (!(max_time_budget_s > 0.0) || !std::isfinite(max_time_budget_s)) {
    return fail("max time budget is " + std::to_string(max_time_budget_s) + " s; it must be finite and > 0");
  }
  return true;
}

class PlanningService::Impl {
 public:
  Impl(ServiceOptions options, const std::atomic<bool>* stop);
  ~Impl();

  void Run(const std::atomic<bool>& stop);
  void Shutdown();

  const std::string& instance_id() const { return instance_id_; }
  int workers() const { return pool_ ? pool_->workers() : 0; }
  const std::filesystem::path& taskmap_directory() const { return task_maps_.directory(); }

 private:
  // Takes requests as they arrive (on a Fast DDS thread).
  class RequestListener : public dds::DataReaderListener {
   public:
    explicit RequestListener(Impl* impl) : impl_(impl) {}
    void on_data_available(dds::DataReader* reader) override { impl_->TakeRequests(reader); }

   private:
    Impl* impl_;
  };
  // Takes cancels as they arrive (on a Fast DDS thread).
  class CancelListener : public dds::DataReaderListener {
   public:
    explicit CancelListener(Impl* impl) : impl_(impl) {}
    void on_data_available(dds::DataReader* reader) override { impl_->TakeCancels(reader); }

   private:
    Impl* impl_;
  };
  // Records which participants' readers the reply writer has matched.
  class ReplyWriterListener : public dds::DataWriterListener {
   public:
    explicit ReplyWriterListener(Impl* impl) : impl_(impl) {}
    void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
      if (s.current_count_change > 0) impl_->ReplyReaderMatched(s.last_subscription_handle);
      if (s.current_count_change < 0) impl_->ReplyReaderUnmatched(s.last_subscription_handle);
    }

   private:
    Impl* impl_;
  };

  void CreateEntities();
  void TakeRequests(dds::DataReader* reader);
  void TakeCancels(dds::DataReader* reader);
  void TakeCancelsUnguarded(dds::DataReader* reader);
  void Accept(idl::PlanRequest* request, const dds::SampleInfo& info);
  // A queued or running request, by its sender's participant and request id. A cancel answers
  // a queued one at once (the worker then skips it) and sets the flag a running one's cancel
  // check reads.
  using JobKey = std::pair<rtps::GuidPrefix_t, std::string>;
  struct LiveJob {
    enum State { kQueued, kRunning, kAnswered };
    std::atomic<int> state{kQueued};
    std::atomic<bool> cancelled{false};
    std::shared_ptr<const PlanJob> job;
    rtps::SampleIdentity identity;
    // Leaves kQueued for `next`; false if it had left it already (run, or answered).
    bool Leave(State next) {
      int queued = kQueued;
      return state.compare_exchange_strong(queued, next);
    }
  };
  std::shared_ptr<LiveJob> Register(const JobKey& key, std::shared_ptr<const PlanJob> job,
                                    const rtps::SampleIdentity& identity);
  void Unregister(const JobKey& key, const std::shared_ptr<LiveJob>& live);
  void RunJob(const PlanJob& job, const rtps::SampleIdentity& identity, const std::atomic<bool>& cancelled);
  // Who answers: a worker may wait for the requester's reply reader to be matched; the DDS
  // listener (a rejection) must not, so its answer to a requester not matched yet is written
  // by the late replier (RunLateReplies) instead.
  enum class From { kWorker, kListener };
  void Answer(JobOutcome outcome, const std::string& request_id,
              const rtps::SampleIdentity& identity, Clock::time_point received, From from = From::kWorker);
  // Waits up to `wait` for the requester's reply reader, then writes.
  void WriteReply(idl::PlanReply* reply, const rtps::SampleIdentity& identity, JobStatus status,
                  const std::string& message, Clock::time_point received,
                  std::chrono::milliseconds wait = std::chrono::milliseconds(1000));
  void RunLateReplies();
  struct LateReply {
    idl::PlanReply reply;
    rtps::SampleIdentity identity;
    JobStatus status;
    std::string message;
    Clock::time_point received;
    Clock::time_point until;  // its reader is waited for up to here (kLateReplyWait after it was queued)
  };
  // How long a listener's answer waits for its requester's reply reader (one discovered after
  // the request writer, e.g. over a slow network's discovery): beyond, it is written anyway.
  static constexpr std::chrono::seconds kLateReplyWait{5};
  std::mutex late_mutex_;
  std::condition_variable late_changed_;
  std::deque<LateReply> late_;
  bool late_stop_ = false;
  std::thread late_replier_;
  void PublishProgress(const PlanJob& job, const rtps::SampleIdentity& identity,
                       const planning::IterationRecord& record);
  void PublishStatus();
  void ReplyReaderMatched(const rtps::InstanceHandle_t& handle);
  void ReplyReaderUnmatched(const rtps::InstanceHandle_t& handle);
  bool WaitForReplyReader(const rtps::GuidPrefix_t& prefix, std::chrono::milliseconds timeout);

  ServiceOptions options_;
  std::string instance_id_;
  RequestLimits limits_;
  RequestDefaults defaults_;
  Clock::time_point started_ = Clock::now();

  SceneCache cache_;
  TaskMapCache task_maps_{options_.taskmap_directory};
  JobRunner runner_{&cache_, &task_maps_};
  std::unique_ptr<WorkerPool> pool_;

  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::DataReader* request_reader_ = nullptr;
  dds::DataReader* cancel_reader_ = nullptr;
  dds::DataWriter* reply_writer_ = nullptr;
  dds::DataWriter* progress_writer_ = nullptr;
  dds::DataWriter* status_writer_ = nullptr;
  RequestListener request_listener_{this};
  CancelListener cancel_listener_{this};
  std::mutex jobs_mutex_;
  std::map<JobKey, std::shared_ptr<LiveJob>> jobs_;
  // A cancel can overtake its request (a large cloud still arriving): one that names a
  // request sequence number beyond the participant's latest request is kept (a minute, 4096 at
  // most) until the request comes, which is then answered cancelled. One that comes while its
  // request is between arrival and Register marks it in arriving_.
  struct EarlyCancel {
    int64_t sequence = 0;
    Clock::time_point when;
  };
  std::map<JobKey, EarlyCancel> early_cancels_;
  std::map<rtps::GuidPrefix_t, int64_t> request_sequence_;  // the latest request's, per participant
  std::map<JobKey, bool> arriving_;                          // cancelled while arriving?
  ReplyWriterListener reply_listener_{this};

  std::mutex match_mutex_;
  std::condition_variable matched_;
  std::map<rtps::GuidPrefix_t, int> reply_readers_;  // participants with matched reply readers: how many
  std::set<rtps::GuidPrefix_t> departed_;       // whose reply reader left (bounded, oldest first out)
  std::deque<rtps::GuidPrefix_t> departed_order_;

  std::atomic<std::uint64_t> received_{0}, answered_{0}, rejected_{0};
  std::atomic<bool> stopping_{false};
  std::once_flag shutdown_once_;
};

PlanningService::Impl::Impl(ServiceOptions options, const std::atomic<bool>* stop) : options_(std::move(options)) {
  for (const std::string& file : options_.robot_files) {
    runner_.AddRobot(std::make_shared<const models::RobotDescription>(models::LoadRobotDescription(file)));
  }
  std::string why;
  FG_THROW_UNLESS(options_.IsValid(&why), "service options: ", why);
  instance_id_ = options_.instance_id.empty() ? MakeInstanceId() : options_.instance_id;
  limits_.max_time_budget_s = options_.max_time_budget_s;
  const int workers = options_.workers > 0
                          ? options_.workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  pool_ = std::make_unique<WorkerPool>(workers, options_.queue_capacity);
  for (const std::string& entry : options_.preload) {
    const size_t slash = entry.find('/');
    FG_THROW_UNLESS(slash != std::string::npos && slash > 0 && slash + 1 < entry.size(), "preload entry \"", entry,
                    "\" is not scenario/placement (e.g. paper-basket/near)");
    if (stop != nullptr && stop->load()) break;  // stopped while preloading: the rest on first use
    const SceneCache::Entry scene = cache_.Get(entry.substr(0, slash), entry.substr(slash + 1), {});
    const models::Scenario& s = *scene.scenario;
    TaskMapCache::GiveUp give_up;
    if (stop != nullptr) give_up = [stop] { return stop->load(); };
    task_maps_.Get(planning::ModelObjectTaskMapSpec(s.model.body(s.object).name), planning::ScenarioHandSpec(s), give_up);
  }
  try {
    CreateEntities();
    late_replier_ = std::thread([this] { RunLateReplies(); });
  } catch (...) {
    Shutdown();
    throw;
  }
}

PlanningService::Impl::~Impl() { Shutdown(); }

void PlanningService::Impl::CreateEntities() {
  const idl::Participant p = idl::CreateParticipant(options_.domain_id, options_.profile_file,
                                                    options_.participant_profile,
                                                    "fluentgrasp-service " + instance_id_);
  participant_ = p.participant;
  publisher_ = p.publisher;
  subscriber_ = p.subscriber;
  const idl::PlanTopics topics = idl::CreatePlanTopics(participant_);
  dds::Topic* request_topic = topics.request;
  dds::Topic* reply_topic = topics.reply;
  dds::Topic* progress_topic = topics.progress;
  dds::Topic* status_topic = topics.status;

  const idl::Liveliness liveliness{options_.liveliness_lease_s, options_.heartbeat_period_s};
  reply_writer_ = idl::Require(
      publisher_->create_datawriter(
          reply_topic, idl::ReplyWriterQos(publisher_->get_default_datawriter_qos(), liveliness),
          &reply_listener_, dds::StatusMask::publication_matched()),
      "reply writer");
  progress_writer_ =
      idl::Require(publisher_->create_datawriter(
               progress_topic,
               idl::ProgressWriterQos(publisher_->get_default_datawriter_qos(), liveliness)),
           "progress writer");
  status_writer_ = idl::Require(
      publisher_->create_datawriter(
          status_topic, idl::StatusWriterQos(publisher_->get_default_datawriter_qos(), liveliness)),
      "status writer");
  PublishStatus();
  cancel_reader_ =
      idl::Require(subscriber_->create_datareader(
               topics.cancel, idl::RequestReaderQos(subscriber_->get_default_datareader_qos()),
               &cancel_listener_, dds::StatusMask::data_available()),
           "cancel reader");
  // Last: from here on requests arrive.
  request_reader_ =
      idl::Require(subscriber_->create_datareader(
               request_topic, idl::RequestReaderQos(subscriber_->get_default_datareader_qos()),
               &request_listener_, dds::StatusMask::data_available()),
           "request reader");
}

void PlanningService::Impl::Shutdown() {
  std::call_once(shutdown_once_, [this] {
    // New requests are answered "shutting_down" (the reader stays matched, so clients keep
    // seeing the service until their replies are out); the queued ones likewise, and the
    // running ones see the stop through their cancel check and answer "cancelled".
    stopping_.store(true);
    if (pool_) pool_->Stop();
    {
      std::lock_guard<std::mutex> lock(late_mutex_);
      late_stop_ = true;  // what is queued is still written, then the replier ends
    }
    late_changed_.notify_all();
    if (late_replier_.joinable()) late_replier_.join();
    if (participant_ != nullptr) {
      // The request and cancel readers go first: a request written from here on is not
      // acknowledged unanswered (the clients see the reader leave), then the last replies
      // reach their readers before the writers go.
      for (dds::DataReader** reader : {&request_reader_, &cancel_reader_}) {
        if (*reader == nullptr) continue;
        (*reader)->set_listener(nullptr);
        subscriber_->delete_datareader(*reader);
        *reader = nullptr;
      }
      if (reply_writer_ != nullptr)
        reply_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1.0));
      participant_->delete_contained_entities();
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
      participant_ = nullptr;
    }
  });
}

void PlanningService::Impl::Run(const std::atomic<bool>& stop) {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.heartbeat_period_s));
  auto next = Clock::now() + period;
  while (!stop.load()) {
    const auto now = Clock::now();
    if (now >= next) {
      PublishStatus();
      next += period;
      if (next < now) next = now + period;  // fell behind: do not burst
    }
    std::this_thread::sleep_for(
        std::min<Clock::duration>(next - Clock::now(), std::chrono::milliseconds(50)));
  }
  Shutdown();
}

void PlanningService::Impl::TakeRequests(dds::DataReader* reader) {
  for (;;) {
    idl::PlanRequest request;
    dds::SampleInfo info;
    if (reader->take_next_sample(&request, &info) != ReturnCode_t::RETCODE_OK) return;
    if (!info.valid_data) continue;
    try {
      Accept(&request, info);
    } catch (const std::exception& e) {
      Answer(Rejection(JobStatus::kInternalError,
                       std::string("internal error while accepting the request: ") + e.what()),
             request.request_id(), info.sample_identity, Clock::now(), From::kListener);
    } catch (...) {
      Answer(Rejection(JobStatus::kInternalError, "internal error while accepting the request"),
             request.request_id(), info.sample_identity, Clock::now(), From::kListener);
    }
  }
}

void PlanningService::Impl::TakeCancels(dds::DataReader* reader) {
  // Nothing may escape into the DDS listener's thread (std::terminate): a cancel that cannot
  // be handled (out of memory) is logged and dropped; the request runs on.
  try {
    TakeCancelsUnguarded(reader);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluentgrasp-service: a cancel was dropped: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "fluentgrasp-service: a cancel was dropped\n");
  }
}

void PlanningService::Impl::TakeCancelsUnguarded(dds::DataReader* reader) {
  for (;;) {
    idl::PlanCancel cancel;
    dds::SampleInfo info;
    if (reader->take_next_sample(&cancel, &info) != ReturnCode_t::RETCODE_OK) return;
    if (!info.valid_data) continue;
    if (!cancel.service_id().empty() && cancel.service_id() != instance_id_) continue;  // not ours
    const rtps::GuidPrefix_t& prefix = info.sample_identity.writer_guid().guidPrefix;
    const JobKey key{prefix, cancel.request_id()};
    std::shared_ptr<LiveJob> live;
    {
      std::lock_guard<std::mutex> lock(jobs_mutex_);
      const auto it = jobs_.find(key);
      const int64_t sequence = cancel.request_sequence();  // 0: unknown, any request of the id
      const int64_t live_sequence =
          it != jobs_.end() ? static_cast<int64_t>(it->second->identity.sequence_number().to64long()) : 0;
      if (it != jobs_.end() && sequence > 0 && live_sequence > sequence) {
        continue;  // an earlier request's cancel: the one under way is a resend
      }
      if (it != jobs_.end() && (sequence == 0 || live_sequence == sequence)) {
        live = it->second;
      } else if (const auto a = arriving_.find(key); a != arriving_.end()) {
        a->second = true;  // Register answers it
      } else if (const auto s = request_sequence_.find(prefix);
                 sequence > 0 && (s == request_sequence_.end() || sequence > s->second)) {
        // Before its request (or a resend of an id under way): kept, a minute, 64 a participant.
        const Clock::time_point now = Clock::now();
        int of_participant = 0;
        for (auto e = early_cancels_.begin(); e != early_cancels_.end();) {
          if (now - e->second.when > std::chrono::minutes(1)) {
            e = early_cancels_.erase(e);
          } else {
            of_participant += e->first.first == prefix ? 1 : 0;
            ++e;
          }
        }
        if (of_participant < 64 && early_cancels_.size() < 4096) {
          early_cancels_[key] = EarlyCancel{sequence, now};
        } else {
          std::fprintf(stderr, "fluentgrasp-service: an early cancel of \"%s\" was dropped (too many kept)\n",
                       cancel.request_id().c_str());
        }
      }
    }
    if (!live) continue;  // not queued or running (answered already, or another's; or kept)
    live->cancelled.store(true);
    if (live->Leave(LiveJob::kAnswered)) {
      Answer(Rejection(JobStatus::kCancelled, "cancelled by the client before planning began"),
             live->job->request_id, live->identity, live->job->received, From::kListener);
      Unregister(key, live);
      pool_->Purge();  // its place in the queue is free again
    }
  }
}

std::shared_ptr<PlanningService::Impl::LiveJob> PlanningService::Impl::Register(
    const JobKey& key, std::shared_ptr<const PlanJob> job, const rtps::SampleIdentity& identity) {
  auto live = std::make_shared<LiveJob>();
  live->job = std::move(job);
  live->identity = identity;
  std::lock_guard<std::mutex> lock(jobs_mutex_);
  // The same id again from the same participant: its client gave up on the first (a timeout),
  // so that one is stopped — a cancel of the id reaches the newest only.
  std::shared_ptr<LiveJob>& slot = jobs_[key];
  if (slot) slot->cancelled.store(true);
  slot = live;
  // Cancelled while it arrived: answered as a queued one is (the caller does not queue it).
  const auto a = arriving_.find(key);
  if (a != arriving_.end()) {
    if (a->second) live->cancelled.store(true);
    arriving_.erase(a);
  }
  return live;
}

void PlanningService::Impl::Unregister(const JobKey& key, const std::shared_ptr<LiveJob>& live) {
  std::lock_guard<std::mutex> lock(jobs_mutex_);
  const auto it = jobs_.find(key);
  if (it != jobs_.end() && it->second == live) jobs_.erase(it);  // (a resent request has its own)
}

void PlanningService::Impl::Accept(idl::PlanRequest* request_in, const dds::SampleInfo& info) {
  const Clock::time_point received = Clock::now();
  const idl::PlanRequest& request = *request_in;
  if (!request.service_id().empty() && request.service_id() != instance_id_) return;  // not ours
  ++received_;
  const rtps::SampleIdentity identity = info.sample_identity;
  // Its cancel may have come first; else it is arriving (until Register or its rejection).
  const JobKey key{identity.writer_guid().guidPrefix, request.request_id()};
  bool cancelled_first = false;
  {
    std::lock_guard<std::mutex> lock(jobs_mutex_);
    const int64_t sequence = static_cast<int64_t>(identity.sequence_number().to64long());
    int64_t& latest = request_sequence_[key.first];
    latest = std::max(latest, sequence);
    const auto early = early_cancels_.find(key);
    if (early != early_cancels_.end() && early->second.sequence == sequence) {
      early_cancels_.erase(early);
      cancelled_first = true;
    } else {
      arriving_[key] = false;
    }
  }
  // However Accept ends (answered, rejected, thrown): no longer arriving (Register consumes it).
  struct NotArriving {
    Impl* impl;
    const JobKey& key;
    ~NotArriving() {
      std::lock_guard<std::mutex> lock(impl->jobs_mutex_);
      impl->arriving_.erase(key);
    }
  } not_arriving{this, key};
  if (cancelled_first) {
    Answer(Rejection(JobStatus::kCancelled, "cancelled by the client before the request arrived"),
           request.request_id(), identity, received, From::kListener);
    return;
  }
  if (stopping_.load()) {
    Answer(Rejection(JobStatus::kShuttingDown, "the service is stopping"), request.request_id(),
           identity, received, From::kListener);
    return;
  }
  Translation translation = TranslateRequest(request_in, limits_, defaults_, received);
  if (translation.status != JobStatus::kSuccess) {
    Answer(Rejection(translation.status, translation.message), request.request_id(), identity,
           received, From::kListener);
    return;
  }
  translation.job.accepted = Clock::now();
  auto job = std::make_shared<const PlanJob>(std::move(translation.job));
  // Cancels come from the requester's participant (its cancel writer), under the request's id.
  const std::shared_ptr<LiveJob> live = Register(key, job, identity);
  if (live->cancelled.load() && live->Leave(LiveJob::kAnswered)) {  // cancelled while it arrived
    Answer(Rejection(JobStatus::kCancelled, "cancelled by the client before planning began"), job->request_id,
           identity, received, From::kListener);
    Unregister(key, live);
    return;
  }
  WorkerPool::Task task;
  task.run = [this, job, identity, key, live] {
    if (live->Leave(LiveJob::kRunning)) RunJob(*job, identity, live->cancelled);
    Unregister(key, live);  // (a cancelled queued job was answered by the cancel)
  };
  task.dropped = [live] { return live->state.load() == LiveJob::kAnswered; };
  task.abandon = [this, job, identity, key, live] {
    Unregister(key, live);
    if (!live->Leave(LiveJob::kAnswered)) return;
    Answer(Rejection(JobStatus::kShuttingDown, "the service stopped before planning this request"),
           job->request_id, identity, job->received, From::kListener);
  };
  bool submitted = false;
  try {
    submitted = pool_->TrySubmit(std::move(task));
  } catch (...) {  // (out of memory): the caller answers it, unless a cancel has
    Unregister(key, live);
    if (!live->Leave(LiveJob::kAnswered)) return;
    throw;
  }
  if (!submitted) {
    Unregister(key, live);
    if (!live->Leave(LiveJob::kAnswered)) return;  // cancelled meanwhile
    if (pool_->stopping()) {
      Answer(Rejection(JobStatus::kShuttingDown, "the service is stopping"), job->request_id,
             identity, received, From::kListener);
      return;
    }
    ++rejected_;
    Answer(Rejection(JobStatus::kBusy, "all " + std::to_string(pool_->workers()) +
                                           " workers are busy and the queue is full (" +
                                           std::to_string(pool_->capacity()) + " requests)"),
           job->request_id, identity, received, From::kListener);
  }
}

void PlanningService::Impl::RunJob(const PlanJob& job, const rtps::SampleIdentity& identity,
                                   const std::atomic<bool>& cancelled) {
  JobOutcome outcome;
  try {
    const planning::CancelCallback cancel = [this, &cancelled] { return pool_->stopping() || cancelled.load(); };
    planning::ProgressCallback progress;
    if (job.progress) {
      progress = [this, &job, &identity](const planning::IterationRecord& r) { PublishProgress(job, identity, r); };
    }
    outcome = runner_.Run(job, cancel, progress);
    if (pool_->stopping() && !cancelled.load() && outcome.status == JobStatus::kCancelled) {
      outcome.message = "stopped, the service is shutting down: " + outcome.message;
    } else if (cancelled.load() && outcome.status == JobStatus::kCancelled) {
      const std::string planner = "cancelled";  // the planner's "cancelled, best so far: …"
      outcome.message = outcome.message.compare(0, planner.size(), planner) == 0
                            ? "cancelled by the client" + outcome.message.substr(planner.size())
                            : "cancelled by the client; " + outcome.message;
    }
  } catch (const std::exception& e) {
    outcome = Rejection(JobStatus::kInternalError, std::string("internal error: ") + e.what());
  } catch (...) {
    outcome = Rejection(JobStatus::kInternalError, "internal error: an unknown exception");
  }
  Answer(std::move(outcome), job.request_id, identity, job.received);
}

void PlanningService::Impl::Answer(JobOutcome outcome, const std::string& request_id,
                                   const rtps::SampleIdentity& identity,
                                   Clock::time_point received, From from) {
  try {
    idl::PlanReply reply;
    const Clock::time_point translate_start = Clock::now();
    TranslateReply(outcome, request_id, instance_id_, &reply);
    reply.timings_ms().push_back([&] {
      idl::NamedValue v;
      v.name("reply");
      v.value(Ms(Clock::now() - translate_start));
      return v;
    }());
    reply.timings_ms().push_back([&] {
      idl::NamedValue v;
      v.name("total");
      v.value(Ms(Clock::now() - received));
      return v;
    }());
    if (from == From::kListener && !WaitForReplyReader(identity.writer_guid().guidPrefix, std::chrono::milliseconds(0))) {
      {
        std::lock_guard<std::mutex> lock(late_mutex_);
        if (!late_stop_ && late_.size() < 1024) {  // (beyond that, written at once)
          late_.push_back(LateReply{std::move(reply), identity, outcome.status, outcome.message, received,
                                    Clock::now() + kLateReplyWait});
          late_changed_.notify_one();
          return;
        }
      }
    }
    // (The listener never waits here: its reader is matched, or the service stops, or the late
    // queue is full.)
    WriteReply(&reply, identity, outcome.status, outcome.message, received,
               from == From::kListener ? std::chrono::milliseconds(0) : std::chrono::milliseconds(1000));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fluentgrasp-service: could not answer \"%s\": %s\n", request_id.c_str(),
                 e.what());
  } catch (...) {
    std::fprintf(stderr, "fluentgrasp-service: could not answer \"%s\"\n", request_id.c_str());
  }
}

void PlanningService::Impl::WriteReply(idl::PlanReply* reply, const rtps::SampleIdentity& identity,
                                       JobStatus status, const std::string& message, Clock::time_point received,
                                       std::chrono::milliseconds wait) {
  const std::string& request_id = reply->request_id();
  // The requester's reply reader may be discovered a moment after its request writer.
  if (!WaitForReplyReader(identity.writer_guid().guidPrefix, wait) && wait.count() > 0) {
    std::fprintf(stderr,
                 "fluentgrasp-service: no reply reader of the requester of \"%s\" "
                 "matched; replying anyway\n",
                 request_id.c_str());
  }
  rtps::WriteParams params;
  params.related_sample_identity(identity);
  if (!reply_writer_->write(reply, params)) {
    std::fprintf(stderr, "fluentgrasp-service: could not write the reply to \"%s\"\n", request_id.c_str());
  }
  ++answered_;
  if (options_.verbose) {
    std::fprintf(stderr, "fluentgrasp-service: %s -> %s (%.1f ms) %s\n", request_id.c_str(), ToString(status),
                 Ms(Clock::now() - received), message.c_str());
  }
}

// The listener's answers to requesters whose reply reader was not matched yet: each written
// once its reader is (looked at every 10 ms, none waiting behind another), at the latest
// kLateReplyWait after it was queued, or at once when the service stops.
void PlanningService::Impl::RunLateReplies() {
  std::unique_lock<std::mutex> lock(late_mutex_);
  for (;;) {
    late_changed_.wait(lock, [this] { return late_stop_ || !late_.empty(); });
    if (late_.empty()) return;  // stopped, all written
    std::vector<LateReply> ready;
    for (auto it = late_.begin(); it != late_.end();) {
      if (late_stop_ || Clock::now() >= it->until ||
          WaitForReplyReader(it->identity.writer_guid().guidPrefix, std::chrono::milliseconds(0))) {
        ready.push_back(std::move(*it));
        it = late_.erase(it);
      } else {
        ++it;
      }
    }
    lock.unlock();
    for (LateReply& late : ready) {
      try {
        if (!WaitForReplyReader(late.identity.writer_guid().guidPrefix, std::chrono::milliseconds(0))) {
          std::fprintf(stderr,
                       "fluentgrasp-service: no reply reader of the requester of \"%s\" matched; replying anyway\n",
                       late.reply.request_id().c_str());
        }
        WriteReply(&late.reply, late.identity, late.status, late.message, late.received, std::chrono::milliseconds(0));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "fluentgrasp-service: could not answer \"%s\": %s\n", late.reply.request_id().c_str(),
                     e.what());
      }
    }
    lock.lock();
    if (!late_.empty() && !late_stop_) late_changed_.wait_for(lock, std::chrono::milliseconds(10));
  }
}

void PlanningService::Impl::PublishProgress(const PlanJob& job, const rtps::SampleIdentity& identity,
                                            const planning::IterationRecord& record) {
  idl::PlanProgress p;
  p.request_id(job.request_id);
  p.service_id(instance_id_);
  p.iteration(record.iteration);
  p.max_iterations(job.options.max_iterations);
  p.total(record.total);
  p.terms(record.terms);
  p.time_ms(record.time_ms);
  // Related to the request's sample, as the reply: two clients may use the same request id.
  rtps::WriteParams params;
  params.related_sample_identity(identity);
  progress_writer_->write(&p, params);
}

void PlanningService::Impl::PublishStatus() {
  if (status_writer_ == nullptr) return;
  idl::ServiceStatus s;
  s.instance_id(instance_id_);
  s.hostname(Hostname());
  s.pid(static_cast<int32_t>(getpid()));
  s.version(kVersion);
  const auto since_epoch = std::chrono::system_clock::now().time_since_epoch();
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(since_epoch).count();
  s.stamp().sec(static_cast<int32_t>(ns / 1000000000));
  s.stamp().nanosec(static_cast<uint32_t>(ns % 1000000000));
  s.uptime_s(std::chrono::duration<double>(Clock::now() - started_).count());
  s.workers(pool_->workers());
  s.busy_workers(pool_->busy());
  s.load(static_cast<double>(pool_->busy()) / pool_->workers());
  s.queue_length(pool_->queue_length());
  s.queue_capacity(pool_->capacity());
  s.requests_received(received_.load());
  s.requests_answered(answered_.load());
  s.requests_rejected(rejected_.load());
  s.scenarios(models::ScenarioNames());
  std::vector<std::string> cached = cache_.Keys();
  for (const std::string& signature : task_maps_.Signatures()) cached.push_back("taskmap:" + signature);
  s.cached_maps(cached);
  status_writer_->write(&s);
}

void PlanningService::Impl::ReplyReaderMatched(const rtps::InstanceHandle_t& handle) {
  {
    std::lock_guard<std::mutex> lock(match_mutex_);
    const rtps::GuidPrefix_t prefix = rtps::iHandle2GUID(handle).guidPrefix;
    ++reply_readers_[prefix];
    if (departed_.erase(prefix) > 0) {  // back: forgotten as departed, in the order list too
      departed_order_.erase(std::remove(departed_order_.begin(), departed_order_.end(), prefix), departed_order_.end());
    }
  }
  matched_.notify_all();
}

void PlanningService::Impl::ReplyReaderUnmatched(const rtps::InstanceHandle_t& handle) {
  const rtps::GuidPrefix_t prefix = rtps::iHandle2GUID(handle).guidPrefix;
  {
    std::lock_guard<std::mutex> lock(match_mutex_);
    const auto it = reply_readers_.find(prefix);
    if (it != reply_readers_.end() && --it->second > 0) return;  // it has another reply reader
    if (it != reply_readers_.end()) reply_readers_.erase(it);  // the participant gone
    // Remembered as gone (the last few hundred): an answer to it waits a moment only, not a
    // second for a reader that may not come back.
    if (departed_.insert(prefix).second) {
      departed_order_.push_back(prefix);
      if (departed_order_.size() > 256) {
        departed_.erase(departed_order_.front());
        departed_order_.pop_front();
      }
    }
  }
  {
    // Its requests' sequence numbers and early cancels go with it.
    std::lock_guard<std::mutex> lock(jobs_mutex_);
    request_sequence_.erase(prefix);
    for (auto e = early_cancels_.begin(); e != early_cancels_.end();) {
      e = e->first.first == prefix ? early_cancels_.erase(e) : std::next(e);
    }
  }
  matched_.notify_all();
}

bool PlanningService::Impl::WaitForReplyReader(const rtps::GuidPrefix_t& prefix,
                                               std::chrono::milliseconds timeout) {
  if (prefix == rtps::GuidPrefix_t::unknown()) return true;  // nothing to wait for
  std::unique_lock<std::mutex> lock(match_mutex_);
  // A requester whose reader left is given a moment only (it may be back, after a lease ran out).
  const auto wait = departed_.count(prefix) > 0 ? std::min(timeout, std::chrono::milliseconds(100)) : timeout;
  return matched_.wait_for(lock, wait, [&] { return reply_readers_.count(prefix) > 0; });
}

PlanningService::PlanningService(ServiceOptions options, const std::atomic<bool>* stop)
    : impl_(std::make_unique<Impl>(std::move(options), stop)) {}

PlanningService::~PlanningService() = default;

void PlanningService::Run(const std::atomic<bool>& stop) { impl_->Run(stop); }

const std::string& PlanningService::instance_id() const { return impl_->instance_id(); }

int PlanningService::workers() const { return impl_->workers(); }

const std::filesystem::path& PlanningService::taskmap_directory() const { return impl_->taskmap_directory(); }

}  // namespace fg::service
