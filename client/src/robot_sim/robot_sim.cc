// The DDS side of fluentgrasp-robot-sim: RobotState at the control rate (TRANSIENT_LOCAL,
// KEEP_LAST 1), camera clouds from a thread of their own, ExecuteRequests queued by the reader's
// listener and executed one by one on the control thread, an ExecutionReport for each (with
// related_sample_identity set to the request's), an ExecuteCancel taking its order out of the
// queue or stopping it, and AUTOMATIC liveliness on the report writer so that a client notices
// a dead robot.

#include "robot_sim.h"

#include "camera_cloud.h"

#include <fastdds/rtps/common/WriteParams.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "fg/idl/fluentgraspPubSubTypes.h"
#include "fg/idl/wire.h"
#include "fg/models/error.h"
#include "fg/perception/depth_camera.h"
#include "../json_out.h"

namespace fg::robot_sim {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

namespace {

// Queued requests beyond this are answered at once with a failure ("busy").
constexpr size_t kMaxQueued = 16;
// A cancel that comes before its order is kept this long, and this many at most.
constexpr double kEarlyCancelSeconds = 10.0;
constexpr size_t kMaxEarlyCancels = 64;

ExecuteOrder FromWire(const idl::ExecuteRequest& w) {
  ExecuteOrder o;
  o.request_id = w.request_id();
  o.robot = w.robot();
  o.task_layout = w.task_layout();
  o.num_attractors = w.num_attractors();
  o.dt_s = w.dt_s();
  o.duration_s = w.duration_s();
  o.attractors = w.attractors();
  o.dof_names = w.dof_names();
  o.q_start = w.q_start();
  o.target_object = w.target_object();
  return o;
}

// The start posture with the head turned so that the camera's optical axis (+z of the camera
// frame) points at p_W, within the neck's limits: a robot looks at the table before it asks for
// a plan. Pan about world z, tilt about the head's y (positive looks down), a few fixed-point
// steps on the two angle errors, which are nearly decoupled.
Eigen::VectorXd LookingAt(const models::Scenario& s, int camera, const Eigen::Vector3d& p_W) {
  const models::KinematicModel& m = s.model;
  Eigen::VectorXd q = s.q_start;
  const int pan = m.FindDof("head_pan"), tilt = m.FindDof("head_tilt");
  if (camera < 0 || pan < 0 || tilt < 0) return q;
  models::KinematicState state(m);
  for (int i = 0; i < 20; ++i) {
    state.Update(q);
    const Eigen::Isometry3d& X_WC = state.X_WB(camera);
    const Eigen::Vector3d view = X_WC.linear().col(2);
    const Eigen::Vector3d want = (p_W - X_WC.translation()).normalized();
    const double pan_error = std::atan2(want.y(), want.x()) - std::atan2(view.y(), view.x());
    const double tilt_error = std::asin(std::clamp(view.z(), -1.0, 1.0)) -
                              std::asin(std::clamp(want.z(), -1.0, 1.0));
    q[pan] = std::clamp(q[pan] + pan_error, m.dof(pan).lower, m.dof(pan).upper);
    q[tilt] = std::clamp(q[tilt] + tilt_error, m.dof(tilt).lower, m.dof(tilt).upper);
  }
  return q;
}

// The start posture looking at the scenario's object (what the robot-sim starts in).
Eigen::VectorXd HomePosture(const models::Scenario& s, int camera) {
  models::KinematicState state(s.model);
  state.Update(s.q_start);
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  for (const int b : s.object_bodies) p_W += state.X_WB(b).translation();
  return LookingAt(s, camera, p_W / std::max<size_t>(1, s.object_bodies.size()));
}

}  // namespace

CameraView SaveCameraView(const std::string& scenario, const std::string& placement, const std::string& path) {
  const models::Scenario s = models::MakeScenario(scenario, placement);
  const int camera = s.model.FindBody("camera");
  FG_THROW_UNLESS(camera >= 0, "the robot of ", s.name, " has no body \"camera\"");
  const Eigen::VectorXd q = HomePosture(s, camera);
  models::KinematicState state(s.model);
  state.Update(q);
  const perception::PointCloud cloud = perception::DepthCamera(s.model).Render(state, state.X_WB(camera));
  perception::SavePointCloud(path, cloud);
  CameraView view;
  for (const Eigen::Vector3f& p : cloud.points) view.points += p.allFinite();
  for (const char* name : {"head_pan", "head_tilt"}) {
    const int dof = s.model.FindDof(name);
    if (dof < 0) continue;
    view.dof_names.push_back(name);
    view.q.push_back(q[dof]);
  }
  return view;
}

bool RobotSimOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (domain_id < 0 || domain_id > 232) return fail("domain id " + std::to_string(domain_id) + " is outside [0, 232]");
  if (!(rate_hz > 0.0 && rate_hz <= 1000.0)) return fail("rate must be in (0, 1000] Hz, got " + std::to_string(rate_hz));
  if (!(camera_hz >= 0.0 && camera_hz <= 30.0)) return fail("camera rate must be in [0, 30] Hz, got " + std::to_string(camera_hz));
  if (!(speed >= 0.0 && std::isfinite(speed))) return fail("speed must be finite and ≥ 0, got " + std::to_string(speed));
  if (exit_after < 0) return fail("exit-after must be ≥ 0, got " + std::to_string(exit_after));
  if (!(liveliness_lease_s > 0.0 && liveliness_lease_s <= 60.0)) {
    return fail("liveliness lease must be in (0, 60] s, got " + std::to_string(liveliness_lease_s));
  }
  return executor.IsValid(why);
}

class RobotSim::Impl {
 public:
  explicit Impl(RobotSimOptions options);
  ~Impl();
  int Run(const std::atomic<bool>& stop);
  const std::string& robot() const { return executor_.robot(); }

 private:
  struct Queued {
    ExecuteOrder order;
    rtps::SampleIdentity identity;
    std::string client_id;
  };

  // The execute and cancel readers' listener: `take` takes what arrived.
  class OrderListener : public dds::DataReaderListener {
   public:
    OrderListener(Impl* impl, void (Impl::*take)(dds::DataReader*), const char* what)
        : impl_(impl), take_(take), what_(what) {}
    void on_data_available(dds::DataReader* reader) override {
      // Nothing may escape into Fast DDS's thread (std::terminate): logged, the robot runs on.
      try {
        (impl_->*take_)(reader);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "fluentgrasp-robot-sim: an %s was dropped: %s\n", what_, e.what());
      } catch (...) {
        std::fprintf(stderr, "fluentgrasp-robot-sim: an %s was dropped\n", what_);
      }
    }

   private:
    Impl* impl_;
    void (Impl::*take_)(dds::DataReader*);
    const char* what_;
  };

  void CreateEntities();
  void DeleteEntities();
  void TakeRequests(dds::DataReader* reader);
  void TakeCancels(dds::DataReader* reader);
  // Whether an order is for this robot (ExecuteRequest.robot: its address, its name or "").
  bool ForThisRobot(const std::string& robot) const {
    return idl::IsRobotAddress(robot) ? robot == address_ : robot.empty() || robot == this->robot();
  }
  void PublishState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const std::string& executing);
  void Report(const Queued& job, const ExecutionOutcome& outcome, double wall_s);
  void CameraLoop();

  RobotSimOptions options_;
  std::shared_ptr<const models::Scenario> scenario_;
  Executor executor_;
  std::vector<std::string> dof_names_;
  int camera_body_ = -1;
  Eigen::VectorXd home_;  // the start posture, looking at the object

  dds::DomainParticipant* participant_ = nullptr;
  std::string address_;  // idl::RobotAddress of participant_: orders to it are this robot's
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::DataWriter* state_writer_ = nullptr;
  dds::DataWriter* report_writer_ = nullptr;
  dds::DataWriter* camera_writer_ = nullptr;
  dds::DataReader* execute_reader_ = nullptr;
  dds::DataReader* cancel_reader_ = nullptr;
  OrderListener execute_listener_{this, &Impl::TakeRequests, "execute request"};
  OrderListener cancel_listener_{this, &Impl::TakeCancels, "execute cancel"};

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Queued> queue_;
  bool closing_ = false;  // stopping: orders are refused, not queued (under mutex_)
  std::mutex report_mutex_;  // Report() from the control thread and the listener's refusals
  Eigen::VectorXd q_;             // the robot's configuration (for the camera)
  bool executing_ = false;        // moving: the camera renders no cloud (see CameraLoop)
  // The order being executed (under mutex_), and whether its client has cancelled it.
  std::optional<rtps::SampleIdentity> running_;
  std::string running_order_;  // its request_id
  std::atomic<bool> cancel_running_{false};
  // Cancels that came before their order (another writer's samples may overtake it), by sender
  // participant and request id: the order's sequence number and when the cancel came. The
  // order is answered at once when it arrives; kept kEarlyCancelSeconds, kMaxEarlyCancels at most.
  struct EarlyCancel {
    int64_t sequence;
    Clock::time_point received;
  };
  std::map<std::pair<rtps::GuidPrefix_t, std::string>, EarlyCancel> early_cancels_;
  bool stop_camera_ = false;
  std::thread camera_;
  int reports_ = 0;
};

RobotSim::Impl::Impl(RobotSimOptions options)
    : options_(std::move(options)),
      scenario_(std::make_shared<const models::Scenario>(
          models::MakeScenario(options_.scenario, options_.placement))),
      executor_(scenario_, options_.executor) {
  std::string why;
  FG_THROW_UNLESS(options_.IsValid(&why), "robot-sim options: ", why);
  dof_names_ = executor_.dof_names();
  camera_body_ = scenario_->model.FindBody("camera");
  home_ = HomePosture(*scenario_, camera_body_);
  q_ = home_;
  FG_THROW_UNLESS(options_.camera_hz == 0.0 || camera_body_ >= 0, "the robot of ",
                  scenario_->name, " has no body \"camera\"; run with --camera-hz 0");
  try {
    CreateEntities();
  } catch (...) {
    DeleteEntities();
    throw;
  }
  if (options_.camera_hz > 0.0) camera_ = std::thread([this] { CameraLoop(); });
}

RobotSim::Impl::~Impl() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_camera_ = true;
  }
  changed_.notify_all();
  if (camera_.joinable()) camera_.join();
  DeleteEntities();
}

void RobotSim::Impl::CreateEntities() {
  const idl::Participant p = idl::CreateParticipant(options_.domain_id, options_.profile_file,
                                                    options_.participant_profile, "fluentgrasp robot-sim " + robot());
  participant_ = p.participant;
  address_ = idl::RobotAddress(participant_->guid().guidPrefix);
  publisher_ = p.publisher;
  subscriber_ = p.subscriber;
  const idl::RobotTopics topics = idl::CreateRobotTopics(participant_);
  idl::Liveliness liveliness;
  liveliness.lease_s = options_.liveliness_lease_s;
  liveliness.announcement_s = 0.25 * options_.liveliness_lease_s;
  const dds::DataWriterQos base = publisher_->get_default_datawriter_qos();
  state_writer_ = idl::Require(publisher_->create_datawriter(topics.state, idl::RobotStateWriterQos(base)),
                       "state writer");
  report_writer_ = idl::Require(
      publisher_->create_datawriter(topics.report, idl::ReportWriterQos(base, liveliness)),
      "report writer");
  if (options_.camera_hz > 0.0) {
    camera_writer_ = idl::Require(publisher_->create_datawriter(topics.camera, idl::CameraWriterQos(base)),
                          "camera writer");
  }
  execute_reader_ = idl::Require(
      subscriber_->create_datareader(
          topics.execute, idl::ExecuteReaderQos(subscriber_->get_default_datareader_qos()),
          &execute_listener_, dds::StatusMask::data_available()),
      "execute reader");
  cancel_reader_ = idl::Require(
      subscriber_->create_datareader(
          topics.cancel, idl::ExecuteReaderQos(subscriber_->get_default_datareader_qos()),
          &cancel_listener_, dds::StatusMask::data_available()),
      "cancel reader");
}

void RobotSim::Impl::DeleteEntities() {
  if (participant_ == nullptr) return;
  if (execute_reader_ != nullptr) execute_reader_->set_listener(nullptr);
  if (cancel_reader_ != nullptr) cancel_reader_->set_listener(nullptr);
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

void RobotSim::Impl::TakeRequests(dds::DataReader* reader) {
  for (;;) {
    idl::ExecuteRequest wire;
    dds::SampleInfo info;
    if (reader->take_next_sample(&wire, &info) != ReturnCode_t::RETCODE_OK) return;
    if (!info.valid_data) continue;
    // An order addressed to another robot of the domain (by its address, or by name to robots
    // of another kind) is that one's: not answered here.
    if (!ForThisRobot(wire.robot())) continue;
    if (idl::IsRobotAddress(wire.robot())) wire.robot("");  // this robot, by its address
    Queued job{FromWire(wire), info.sample_identity, wire.client_id()};
    ExecutionOutcome busy;
    bool closing = false, cancelled = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing = closing_;
      const auto early = early_cancels_.find({info.sample_identity.writer_guid().guidPrefix, wire.request_id()});
      if (early != early_cancels_.end() &&
          early->second.sequence == static_cast<int64_t>(info.sample_identity.sequence_number().to64long())) {
        early_cancels_.erase(early);
        cancelled = true;
      }
      if (!closing && !cancelled && queue_.size() < kMaxQueued) {
        queue_.push_back(std::move(job));
        changed_.notify_all();
        continue;
      }
      busy.final_q = q_;
    }
    // Cancelled before it came, beyond the queue, or the robot stopping: answered at once (not
    // when the execution under way ends).
    busy.message = cancelled ? std::string("cancelled by the client: not executed")
                   : closing ? std::string("not executed: the robot-sim is stopping")
                             : "the robot is busy: " + std::to_string(kMaxQueued) + " executions are queued";
    Report(job, busy, 0.0);
  }
}

void RobotSim::Impl::TakeCancels(dds::DataReader* reader) {
  for (;;) {
    idl::ExecuteCancel cancel;
    dds::SampleInfo info;
    if (reader->take_next_sample(&cancel, &info) != ReturnCode_t::RETCODE_OK) return;
    if (!info.valid_data || !ForThisRobot(cancel.robot())) continue;
    // Its own orders only: from the participant that sent them.
    const rtps::GuidPrefix_t& sender = info.sample_identity.writer_guid().guidPrefix;
    auto cancels = [&](const rtps::SampleIdentity& order, const std::string& request_id) {
      return order.writer_guid().guidPrefix == sender && request_id == cancel.request_id() &&
             (cancel.request_sequence() == 0 ||
              static_cast<int64_t>(order.sequence_number().to64long()) == cancel.request_sequence());
    };
    std::vector<Queued> dropped;
    ExecutionOutcome not_run;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // Stopping: the queue is Run()'s to answer ("the robot-sim is stopping").
      if (closing_) continue;
      bool found = false;
      for (auto it = queue_.begin(); it != queue_.end();) {
        if (cancels(it->identity, it->order.request_id)) {
          found = true;
          dropped.push_back(std::move(*it));
          it = queue_.erase(it);
        } else {
          ++it;
        }
      }
      if (running_ && cancels(*running_, running_order_)) {
        found = true;
        cancel_running_ = true;  // the control thread stops at its next step and reports
      }
      // Neither queued nor running: its order may not have come yet (kept for it), or it
      // was answered already (the entry expires).
      if (!found && cancel.request_sequence() != 0) {
        const Clock::time_point now = Clock::now();
        for (auto it = early_cancels_.begin(); it != early_cancels_.end();) {
          it = now - it->second.received > std::chrono::duration<double>(kEarlyCancelSeconds) ? early_cancels_.erase(it)
                                                                                              : std::next(it);
        }
        if (early_cancels_.size() < kMaxEarlyCancels) {
          early_cancels_[{sender, cancel.request_id()}] = EarlyCancel{cancel.request_sequence(), now};
        }
      }
      not_run.final_q = q_;
    }
    not_run.message = "cancelled by the client: not executed";
    for (const Queued& job : dropped) Report(job, not_run, 0.0);
  }
}

void RobotSim::Impl::PublishState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const std::string& executing) {
  idl::RobotState s;
  Stamp(&s.header(), "world");
  s.robot(robot());
  s.dof_names(dof_names_);
  s.q(std::vector<double>(q.data(), q.data() + q.size()));
  s.qd(std::vector<double>(qd.data(), qd.data() + qd.size()));
  s.executing(!executing.empty());
  s.request_id(executing);
  state_writer_->write(&s);
  std::lock_guard<std::mutex> lock(mutex_);
  q_ = q;
  executing_ = !executing.empty();
}

void RobotSim::Impl::Report(const Queued& job, const ExecutionOutcome& o, double wall_s) {
  const std::lock_guard<std::mutex> lock(report_mutex_);
  idl::ExecutionReport r;
  Stamp(&r.header(), "world");
  r.request_id(job.order.request_id);
  r.robot(robot());
  r.success(o.success);
  r.message(o.message);
  r.collisions(o.collisions);
  r.min_clearance_m(std::isfinite(o.min_clearance_m) ? o.min_clearance_m : -1.0);
  r.min_clearance_pair(o.min_clearance_pair);
  r.grasped(o.grasped);
  r.force_closure(std::min(1.0, std::max(0.0, o.epsilon)));
  r.execution_time_s(o.execution_time_s);
  r.final_q(std::vector<double>(o.final_q.data(), o.final_q.data() + o.final_q.size()));
  rtps::WriteParams params;
  params.related_sample_identity(job.identity);
  report_writer_->write(&r, params);
  if (options_.json) {
    nlohmann::json j = {{"request_id", job.order.request_id},
                        {"client_id", job.client_id},
                        {"robot", robot()},
                        {"success", o.success},
                        {"message", o.message},
                        {"collisions", o.collisions},
                        {"max_penetration_m", o.max_penetration_m},
                        {"min_clearance_m", r.min_clearance_m()},
                        {"min_clearance_pair", o.min_clearance_pair},
                        {"proximity_fired", o.proximity_fired},
                        {"approach_m", o.approach_m},
                        {"palm_distance_m", std::isfinite(o.palm_distance_m) ? o.palm_distance_m : -1.0},
                        {"finger_rad", o.finger_rad},
                        {"contacts", o.contacts},
                        {"force_closure", o.force_closure},
                        {"epsilon", o.epsilon},
                        {"grasped", o.grasped},
                        {"lifted_m", o.lifted_m},
                        {"steps", o.steps},
                        {"execution_time_s", o.execution_time_s},
                        {"wall_time_s", wall_s}};
    std::cout << j.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << std::endl;
  } else {
    std::cout << "robot-sim " << robot() << ": " << job.order.request_id << " "
              << (o.success ? "success" : "failure") << " — " << o.message << "; " << o.collisions
              << " collisions, min clearance " << r.min_clearance_m() * 1000.0 << " mm ("
              << o.min_clearance_pair << "), " << o.steps << " steps, " << o.execution_time_s
              << " s simulated, " << wall_s << " s wall" << std::endl;
  }
}

void RobotSim::Impl::CameraLoop() {
  perception::DepthCamera camera(scenario_->model);
  models::KinematicState state(scenario_->model);
  std::mt19937 rng(camera.options().seed);
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / options_.camera_hz));
  Clock::time_point next = Clock::now();
  for (;;) {
    Eigen::VectorXd q;
    bool moving = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (changed_.wait_until(lock, next, [this] { return stop_camera_; })) return;
      q = q_;
      moving = executing_;
    }
    next += period;
    // While it executes, no cloud: one would show the arm in view and the head turned by the
    // gaze, and a client planning from the latest cloud after the execution would take it
    // with the robot's posture then (the clouds carry no posture).
    if (moving) continue;
    try {
      state.Update(q);
      const perception::PointCloud cloud = camera.Render(state, state.X_WB(camera_body_), &rng);
      sensor_msgs::msg::PointCloud2 wire;
      CloudToWire(cloud, "camera", &wire);
      camera_writer_->write(&wire);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fluentgrasp-robot-sim: camera: %s\n", e.what());
    }
    if (next < Clock::now()) next = Clock::now();  // rendering is slower than the rate: skip
  }
}

int RobotSim::Impl::Run(const std::atomic<bool>& stop) {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / options_.rate_hz));
  Eigen::VectorXd q = home_;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q.size());
  int code = 0;
  Clock::time_point next = Clock::now();
  while (!stop.load() && (options_.exit_after == 0 || reports_ < options_.exit_after)) {
    std::optional<Queued> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!queue_.empty()) {
        job = std::move(queue_.front());
        queue_.pop_front();
        running_ = job->identity;
        running_order_ = job->order.request_id;
        cancel_running_ = false;
      }
    }
    if (!job) {
      // Idle: the state at the control rate; a request (or the stop flag, every 50 ms) wakes
      // the loop at once, however slow the rate.
      if (Clock::now() >= next) {
        PublishState(q, zero, "");
        next = std::max(next + period, Clock::now());
      }
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait_until(lock, std::min(next, Clock::now() + std::chrono::milliseconds(50)),
                          [this] { return !queue_.empty(); });
      continue;
    }
    const Clock::time_point start = Clock::now();
    // Real time (or `speed` times it): step t is published no earlier than t · dt / speed.
    const double step_s = options_.speed > 0.0 ? job->order.dt_s / options_.speed : 0.0;
    const std::string& id = job->order.request_id;
    int steps = 0;
    ExecutionOutcome outcome;
    // The posture last published and when: published again while a slow step waits, so the
    // robot is not silent to its client (which takes a robot silent for a second for lost).
    Eigen::VectorXd held_q = q, held_qd = zero;
    Clock::time_point published = Clock::now();
    PublishState(q, zero, id);  // taken: executing
    bool cancelled = false;  // stopped because its client cancelled it
    auto go_on = [&] {
      cancelled = cancelled || cancel_running_.load();
      return !stop.load() && !cancelled;
    };
    try {
      outcome = executor_.Execute(job->order, q, [&](const Eigen::VectorXd& qt, const Eigen::VectorXd& qd) {
        if (step_s > 0.0) {
          // In slices of at most 50 ms: a stop or a cancel is seen however slow the speed.
          const Clock::time_point due =
              start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(++steps * step_s));
          while (go_on() && Clock::now() < due) {
            std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(50)));
            if (Clock::now() - published > std::chrono::milliseconds(250)) {
              PublishState(held_q, held_qd, id);
              published = Clock::now();
            }
          }
        }
        PublishState(qt, qd, id);
        published = Clock::now();
        held_q = qt;
        held_qd = qd;
        return go_on();
      });
    } catch (const InputError& e) {  // what the order made of the motion (it diverged): not a bug here
      outcome = ExecutionOutcome();
      outcome.final_q = q;
      outcome.message = std::string("the order could not be executed: ") + e.what();
    } catch (const std::exception& e) {
      outcome = ExecutionOutcome();
      outcome.final_q = q;
      outcome.message = std::string("internal error while executing: ") + e.what();
      code = 1;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_.reset();
      running_order_.clear();
    }
    if (cancelled) {
      outcome.success = false;
      outcome.message = "cancelled by the client: " + outcome.message;
    }
    Report(*job, outcome, std::chrono::duration<double>(Clock::now() - start).count());
    ++reports_;  // an execution (the busy rejections above do not count toward exit_after)
    q = options_.reset ? home_ : outcome.final_q;
    PublishState(q, zero, "");
    next = Clock::now();
  }
  // Orders still queued (behind --exit-after's last, or at a stop) are answered, not dropped;
  // from here on new ones are refused.
  std::deque<Queued> left;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closing_ = true;
    left.swap(queue_);
  }
  for (const Queued& j : left) {
    ExecutionOutcome o;
    o.final_q = q;
    o.message = "not executed: the robot-sim is stopping";
    Report(j, o, 0.0);
  }
  // Its readers acknowledge the last reports first (up to 2 s), else the process may be gone —
  // its liveliness lost — before they are delivered, and the clients report a lost robot for
  // executions that finished or were answered.
  report_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  return code;
}

RobotSim::RobotSim(RobotSimOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
RobotSim::~RobotSim() = default;
int RobotSim::Run(const std::atomic<bool>& stop) { return impl_->Run(stop); }
const std::string& RobotSim::robot() const { return impl_->robot(); }

}  // namespace fg::robot_sim
