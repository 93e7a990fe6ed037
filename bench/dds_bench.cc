// DDS benchmarks: fg::client → fluentgrasp-service next to raw Fast DDS doing the same
// exchange, in the same binary and run (STYLE.md "Build"), both over the localhost profile
// (SHM + UDPv4 on 127.0.0.1) between two processes.
//
//   BM_FgTrivialPlan   a trivial plan (K = 1, 2 steps, 1 iteration) through fg::client and
//                      the service: request → validation → planner → reply.
//   BM_RawPingPong     raw Fast DDS: the same request sample out, a reply sample of exactly
//                      the service's reply (built by the same code from the same plan) back,
//                      from an echo process that does nothing else.
//   BM_FgCloudPlan     the trivial plan carrying a 640 × 480 (307,200-point) cloud, 4.9 MB.
//   BM_RawCloud        raw Fast DDS: the same 4.9 MB cloud out, a small acknowledgement back.
//   BM_FgCameraCloud   the robot-sim's camera path: a rendered 640 × 480 organized cloud
//                      converted by its adapter (3.7 MB PointCloud2, 12 bytes a point) and
//                      published on rt/fluentgrasp/camera/points with the camera QoS; the
//                      subscriber converts it as RobotClient does and acknowledges.
//   BM_RawCameraCloud  raw Fast DDS: the same 3.7 MB sample, prebuilt, out on a plain reliable
//                      topic, taken as it comes, a small acknowledgement back.
// The ratios fg / raw are the overheads the service issue bounds (≤ 1.5× round trip,
// ≤ 2× cloud transfer).
//
//   build/bench/dds_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
// Environment: FG_BENCH_DOMAIN_ID (default from the PID), FG_SERVICE_BINARY,
// FG_LOCALHOST_PROFILE override the compiled-in values.

#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "client/translation.h"  // the client's adapter: the request sample
#include "client/cloud_translation.h"  // the client's camera adapter
#include "fg/client/planning_client.h"
#include "fg/idl/fluentgraspPubSubTypes.h"
#include "fg/idl/sensor_msgsPubSubTypes.h"
#include "fg/idl/wire.h"
#include "fg/models/scenario.h"
#include "fg/perception/depth_camera.h"
#include "robot_sim/camera_cloud.h"  // the robot-sim's camera adapter
#include "service/plan_job.h"  // the service's runner and adapter: the reply sample
#include "service/scene_cache.h"
#include "service/task_map_cache.h"
#include "service/translation.h"

namespace {

namespace dds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

std::string Env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

int Domain() {
  static const int domain = [] {
    const std::string v = Env("FG_BENCH_DOMAIN_ID", "");
    return v.empty() ? 211 + static_cast<int>(getpid() % 20) : std::atoi(v.c_str());
  }();
  return domain;
}

constexpr char kPingTopic[] = "bench/ping";
constexpr char kPongTopic[] = "bench/pong";
constexpr char kCloudTopic[] = "bench/cloud";
constexpr char kAckTopic[] = "bench/ack";

// The trivial plan: one attractor, two control steps, one iteration.
fg::client::ClientPlanRequest TrivialRequest() {
  fg::client::ClientPlanRequest r;
  r.options.max_iterations = 1;
  r.options.num_attractors = 1;
  r.options.duration_s = 0.02;
  r.options.time_budget_s = 30.0;
  r.options.goal = "fixed";  // no task map: the transport's overhead, not the grasp choice
  return r;
}

fg::client::PointCloud CameraCloud() {
  Eigen::Matrix3Xf p_C(3, 640 * 480);
  for (int i = 0; i < p_C.cols(); ++i) p_C.col(i) << (i % 640) * 1e-3f, (i / 640) * 1e-3f, 1.0f;
  return fg::client::MakeXyzCloud(p_C, "camera");
}

// The service's reply to `request`, built by the service's own runner and adapter.
fg::idl::PlanReply ServiceReplyTo(fg::idl::PlanRequest request) {
  fg::service::SceneCache cache;
  fg::service::TaskMapCache task_maps;
  const fg::service::JobRunner runner(&cache, &task_maps);
  const fg::service::Translation t =
      fg::service::TranslateRequest(&request, fg::service::RequestLimits{},
                                    fg::service::RequestDefaults{}, fg::service::Clock::now());
  const fg::service::JobOutcome outcome = t.status == fg::service::JobStatus::kSuccess
                                              ? runner.Run(t.job, nullptr, nullptr)
                                              : fg::service::Rejection(t.status, t.message);
  fg::idl::PlanReply reply;
  fg::service::TranslateReply(outcome, request.request_id(), "echo", &reply);
  return reply;
}

// What the robot-sim's head camera sees of the paper's scene (basket near), rendered once.
fg::perception::PointCloud RenderedCloud() {
  const fg::models::Scenario s = fg::models::MakeScenario("paper-basket", "near");
  fg::models::KinematicState state(s.model);
  state.Update(s.q_start);
  const fg::perception::DepthCamera camera(s.model);
  const Eigen::Isometry3d X_WC = fg::perception::LookAt(
      Eigen::Vector3d(0.05, 0.0, 1.35), state.X_WB(s.model.BodyIndex("handle_top")).translation());
  return camera.Render(state, X_WC);
}

fg::idl::PlanRequest WireRequest(const fg::client::ClientPlanRequest& r, const std::string& id) {
  fg::idl::PlanRequest wire;
  fg::client::TranslateRequest(r, id, "bench", "", false, &wire);
  return wire;
}

// A participant with the localhost profile's default QoS and the four bench topics.
struct RawParticipant {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  dds::Topic* ping = nullptr;
  dds::Topic* pong = nullptr;
  dds::Topic* cloud = nullptr;
  dds::Topic* ack = nullptr;
  dds::Topic* camera = nullptr;  // the robot-sim's camera topic

  RawParticipant() {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    factory->load_profiles();
    participant = factory->create_participant(Domain(), factory->get_default_participant_qos());
    if (participant == nullptr) throw std::runtime_error("no participant");
    dds::TypeSupport request(new fg::idl::PlanRequestPubSubType());
    dds::TypeSupport reply(new fg::idl::PlanReplyPubSubType());
    dds::TypeSupport points(new sensor_msgs::msg::PointCloud2PubSubType());
    dds::TypeSupport progress(new fg::idl::PlanProgressPubSubType());
    for (dds::TypeSupport* t : {&request, &reply, &points, &progress})
      t->register_type(participant);
    ping = participant->create_topic(kPingTopic, request.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    pong = participant->create_topic(kPongTopic, reply.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    cloud = participant->create_topic(kCloudTopic, points.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    ack = participant->create_topic(kAckTopic, progress.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    camera = participant->create_topic(fg::idl::kCameraTopic, points.get_type_name(),
                                       dds::TOPIC_QOS_DEFAULT);
    publisher = participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~RawParticipant() {
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  // The same QoS as fg's request and reply endpoints.
  dds::DataWriter* Writer(dds::Topic* topic) {
    return publisher->create_datawriter(
        topic, fg::idl::RequestWriterQos(publisher->get_default_datawriter_qos()));
  }
  dds::DataReader* Reader(dds::Topic* topic, dds::DataReaderListener* listener) {
    return subscriber->create_datareader(
        topic, fg::idl::RequestReaderQos(subscriber->get_default_datareader_qos()), listener,
        dds::StatusMask::data_available());
  }
};

// The echo process: pong for every ping (the prebuilt service reply), ack for every cloud.
int RunEcho() {
  const fg::idl::PlanReply reply = ServiceReplyTo(WireRequest(TrivialRequest(), "echo"));
  RawParticipant p;
  dds::DataWriter* pong = p.Writer(p.pong);
  dds::DataWriter* ack = p.Writer(p.ack);
  struct Listener : dds::DataReaderListener {
    dds::DataWriter* pong = nullptr;
    dds::DataWriter* ack = nullptr;
    fg::idl::PlanReply reply;
    void on_data_available(dds::DataReader* reader) override {
      dds::SampleInfo info;
      if (reader->get_topicdescription()->get_name() == kPingTopic) {
        fg::idl::PlanRequest request;
        while (reader->take_next_sample(&request, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          reply.request_id(request.request_id());
          eprosima::fastrtps::rtps::WriteParams params;
          params.related_sample_identity(info.sample_identity);
          pong->write(&reply, params);
        }
      } else if (reader->get_topicdescription()->get_name() == fg::idl::kCameraTopic) {
        // As RobotClient's camera reader: the sample into the client's cloud.
        sensor_msgs::msg::PointCloud2 cloud;
        while (reader->take_next_sample(&cloud, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          const fg::client::PointCloud c = fg::client::CloudFromWire(&cloud);
          fg::idl::PlanProgress a;
          a.request_id(c.frame_id);
          a.iteration(static_cast<int32_t>(c.data.size()));
          ack->write(&a);
        }
      } else {
        sensor_msgs::msg::PointCloud2 cloud;
        while (reader->take_next_sample(&cloud, &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          fg::idl::PlanProgress a;
          a.request_id(cloud.header().frame_id());
          a.iteration(static_cast<int32_t>(cloud.data().size()));
          ack->write(&a);
        }
      }
    }
  } listener;
  listener.pong = pong;
  listener.ack = ack;
  listener.reply = reply;
  p.Reader(p.ping, &listener);
  p.Reader(p.cloud, &listener);
  p.subscriber->create_datareader(
      p.camera, fg::idl::CameraReaderQos(p.subscriber->get_default_datareader_qos()), &listener,
      dds::StatusMask::data_available());
  // Until the benchmark kills it.
  for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
}

pid_t Spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// The raw side of the bench in this process: a writer and a reader per exchange, and the
// arrival of the answer signalled.
class RawPeer : public dds::DataReaderListener {
 public:
  RawPeer() {
    ping_ = p_.Writer(p_.ping);
    cloud_ = p_.Writer(p_.cloud);
    camera_ = p_.publisher->create_datawriter(
        p_.camera, fg::idl::CameraWriterQos(p_.publisher->get_default_datawriter_qos()));
    p_.Reader(p_.pong, this);
    p_.Reader(p_.ack, this);
  }
  bool WaitForEcho(std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    dds::PublicationMatchedStatus a, b, c;
    while (Clock::now() < deadline) {
      ping_->get_publication_matched_status(a);
      cloud_->get_publication_matched_status(b);
      camera_->get_publication_matched_status(c);
      if (a.current_count > 0 && b.current_count > 0 && c.current_count > 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the echo's writers too
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  void Ping(fg::idl::PlanRequest* request) {
    Exchange([&] { ping_->write(request); });
  }
  void Cloud(sensor_msgs::msg::PointCloud2* cloud) {
    Exchange([&] { cloud_->write(cloud); });
  }
  // The robot-sim's camera path: its adapter, then its writer.
  void Camera(const fg::perception::PointCloud& cloud, sensor_msgs::msg::PointCloud2* wire) {
    Exchange([&] {
      fg::robot_sim::CloudToWire(cloud, "camera", wire);
      camera_->write(wire);
    });
  }

  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    if (reader->get_topicdescription()->get_name() == kPongTopic) {
      fg::idl::PlanReply reply;
      while (reader->take_next_sample(&reply, &info) == ReturnCode_t::RETCODE_OK) Arrived();
    } else {
      fg::idl::PlanProgress ack;
      while (reader->take_next_sample(&ack, &info) == ReturnCode_t::RETCODE_OK) Arrived();
    }
  }

 private:
  template <typename Send>
  void Exchange(const Send& send) {
    std::unique_lock<std::mutex> lock(mutex_);
    const int before = arrived_;
    lock.unlock();
    send();
    lock.lock();
    if (!cv_.wait_for(lock, std::chrono::seconds(10), [&] { return arrived_ > before; })) {
      throw std::runtime_error("the echo did not answer");
    }
  }
  void Arrived() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++arrived_;
    }
    cv_.notify_all();
  }

  RawParticipant p_;
  dds::DataWriter* ping_ = nullptr;
  dds::DataWriter* cloud_ = nullptr;
  dds::DataWriter* camera_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  int arrived_ = 0;
};

fg::client::PlanningClient* g_client = nullptr;
RawPeer* g_raw = nullptr;

void BM_FgTrivialPlan(benchmark::State& state) {
  const fg::client::ClientPlanRequest request = TrivialRequest();
  fg::client::ClientPlanReply reply;
  double service_ms = 0.0;
  std::map<std::string, double> stage_ms;  // the service's stages, summed
  const Clock::time_point start = Clock::now();
  for (auto _ : state) {
    reply = g_client->Plan(request, std::chrono::seconds(30)).get();
    if (reply.iterations != 1) {
      state.SkipWithError(
          ("trivial plan failed: " + reply.status_name + " " + reply.message).c_str());
      break;
    }
    for (const auto& t : reply.timings_ms) {
      if (t.stage == "total") service_ms += t.ms;
      stage_ms[t.stage] += t.ms;
    }
  }
  state.counters["service_ms"] = benchmark::Counter(service_ms, benchmark::Counter::kAvgIterations);
  // Where the service's time goes: in the queue, the set-up (scene, problem), the planner.
  for (const char* stage : {"accept", "queue", "setup", "optimize"}) {
    state.counters[std::string(stage) + "_ms"] =
        benchmark::Counter(stage_ms[stage], benchmark::Counter::kAvgIterations);
  }
  // What the round trip costs beyond the service's own time: transport and both adapters.
  state.counters["transport_us"] = benchmark::Counter(
      state.iterations() == 0
          ? 0.0
          : (std::chrono::duration<double, std::micro>(Clock::now() - start).count() -
             service_ms * 1e3) /
                static_cast<double>(state.iterations()));
}
BENCHMARK(BM_FgTrivialPlan)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_RawPingPong(benchmark::State& state) {
  fg::idl::PlanRequest request = WireRequest(TrivialRequest(), "raw");
  for (auto _ : state) g_raw->Ping(&request);
}
BENCHMARK(BM_RawPingPong)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The client's two adapters for the trivial plan alone (request to the wire, the service's
// reply back), no DDS: their share of the round trip's overhead over the raw exchange.
void BM_FgClientAdapters(benchmark::State& state) {
  const fg::client::ClientPlanRequest request = TrivialRequest();
  const fg::idl::PlanReply reply = ServiceReplyTo(WireRequest(request, "adapters"));
  for (auto _ : state) {
    fg::idl::PlanRequest wire;
    fg::client::TranslateRequest(request, "adapters", "bench", "", false, &wire);
    benchmark::DoNotOptimize(wire);
    fg::client::ClientPlanReply back = fg::client::TranslateReply(reply);
    benchmark::DoNotOptimize(back);
  }
}
BENCHMARK(BM_FgClientAdapters)->Unit(benchmark::kMicrosecond);

void BM_FgCloudPlan(benchmark::State& state) {
  fg::client::ClientPlanRequest request = TrivialRequest();
  request.cloud = CameraCloud();
  double service_ms = 0.0;
  for (auto _ : state) {
    const fg::client::ClientPlanReply reply =
        g_client->Plan(request, std::chrono::seconds(30)).get();
    if (reply.iterations != 1) {
      state.SkipWithError(
          ("cloud plan failed: " + reply.status_name + " " + reply.message).c_str());
      break;
    }
    for (const auto& t : reply.timings_ms) {
      if (t.stage == "total") service_ms += t.ms;
    }
  }
  state.counters["service_ms"] = benchmark::Counter(service_ms, benchmark::Counter::kAvgIterations);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(request.cloud->data.size()));
}
BENCHMARK(BM_FgCloudPlan)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RawCloud(benchmark::State& state) {
  const fg::idl::PlanRequest wire = [] {
    fg::client::ClientPlanRequest r = TrivialRequest();
    r.cloud = CameraCloud();
    return WireRequest(r, "raw-cloud");
  }();
  sensor_msgs::msg::PointCloud2 cloud = wire.scene().cloud().front();
  for (auto _ : state) g_raw->Cloud(&cloud);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(cloud.data().size()));
}
BENCHMARK(BM_RawCloud)->Unit(benchmark::kMillisecond)->UseRealTime();

const fg::perception::PointCloud* g_rendered = nullptr;

void BM_FgCameraCloud(benchmark::State& state) {
  sensor_msgs::msg::PointCloud2 wire;
  for (auto _ : state) g_raw->Camera(*g_rendered, &wire);
  state.counters["finite_points"] = fg::perception::CountFinite(*g_rendered);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(wire.data().size()));
}
BENCHMARK(BM_FgCameraCloud)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RawCameraCloud(benchmark::State& state) {
  sensor_msgs::msg::PointCloud2 wire;
  fg::robot_sim::CloudToWire(*g_rendered, "camera", &wire);  // the same bytes, built once
  for (auto _ : state) g_raw->Cloud(&wire);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(wire.data().size()));
}
BENCHMARK(BM_RawCameraCloud)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "--echo") == 0) return RunEcho();
  const std::string profile = Env("FG_LOCALHOST_PROFILE", FG_LOCALHOST_PROFILE);
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", profile.c_str(), 1);
  if (std::getenv("FG_BENCH_DOMAIN_ID") == nullptr) {
    setenv("FG_BENCH_DOMAIN_ID", std::to_string(Domain()).c_str(), 1);  // the echo's too
  }
  char self[4096] = {0};
  if (readlink("/proc/self/exe", self, sizeof(self) - 1) <= 0) return 1;
  // Children first, before this process starts any DDS thread.
  const pid_t service = Spawn({Env("FG_SERVICE_BINARY", FG_SERVICE_BINARY), "--domain",
                               std::to_string(Domain()), "--workers", "1"});
  const pid_t echo = Spawn({self, "--echo"});
  int rc = 0;
  {
    fg::client::ClientOptions options;
    options.domain_id = Domain();
    options.name = "bench";
    fg::client::PlanningClient client(options);
    RawPeer raw;
    if (!client.WaitForService(std::chrono::milliseconds(30000)) ||
        !raw.WaitForEcho(std::chrono::seconds(30))) {
      std::fprintf(stderr, "dds_bench: the service or the echo did not come up\n");
      rc = 1;
    } else {
      // Warm the service's scene cache; show where a trivial plan's service time goes.
      const fg::client::ClientPlanReply warm =
          client.Plan(TrivialRequest(), std::chrono::seconds(60)).get();
      client.Plan(TrivialRequest(), std::chrono::seconds(60)).get();
      const fg::client::ClientPlanReply second =
          client.Plan(TrivialRequest(), std::chrono::seconds(60)).get();
      fg::client::ClientPlanRequest with_cloud = TrivialRequest();
      with_cloud.cloud = CameraCloud();
      const fg::client::ClientPlanReply cloud =
          client.Plan(with_cloud, std::chrono::seconds(60)).get();
      for (const auto* r : {&second, &cloud}) {
        std::printf("%s: %s;", r == &second ? "trivial plan" : "with a 640 x 480 cloud",
                    r->status_name.c_str());
        for (const auto& t : r->timings_ms) std::printf(" %s %.3f ms", t.stage.c_str(), t.ms);
        std::printf("\n");
      }
      (void)warm;
      const fg::perception::PointCloud rendered = RenderedCloud();
      g_rendered = &rendered;
      g_client = &client;
      g_raw = &raw;
      benchmark::Initialize(&argc, argv);
      benchmark::RunSpecifiedBenchmarks();
      benchmark::Shutdown();
    }
  }
  for (const pid_t child : {service, echo}) {
    kill(child, SIGTERM);
    waitpid(child, nullptr, 0);
  }
  const int clean = std::system("fastdds shm clean >/dev/null 2>&1");
  (void)clean;
  return rc;
}
