// Multi-process integration tests of fluentgrasp-service and fg::client: each test forks and
// execs the built service on its own DDS domain with the localhost-only profile
// (deploy/profiles/localhost.xml through FASTRTPS_DEFAULT_PROFILES_FILE), plans through
// fg::client, counts what was sent and received, and kills the child at the end.
//
// Environment: FG_TEST_DOMAIN_ID (first domain id; each test adds its index; default from
// the PID), FG_SERVICE_BINARY, FG_CLI_BINARY and FG_LOCALHOST_PROFILE override the compiled-in paths.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "child_process.h"
#include "fg/client/planning_client.h"
#include "fg/idl/wire.h"
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include "fg/models/kinematics.h"
#include "fg/models/scenario.h"
#include "fg/perception/depth_camera.h"
#include "fg/perception/point_cloud.h"

namespace fg::client {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

std::string Env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

std::string ServiceBinary() { return Env("FG_SERVICE_BINARY", FG_SERVICE_BINARY); }
std::string LocalhostProfile() { return Env("FG_LOCALHOST_PROFILE", FG_LOCALHOST_PROFILE); }

// Domain ids: [base, base + 24) for this process, one per test, so that a service killed by one
// test (whose participant lingers in the others' discovery for its lease) never meets the next.
int DomainFor(int test_index) {
  static const int base = [] {
    const char* v = std::getenv("FG_TEST_DOMAIN_ID");
    if (v != nullptr && *v != '\0') return std::atoi(v);
    return 10 + static_cast<int>(getpid() % 9) * 24;  // [10, 226)
  }();
  return base + test_index;
}

// One fluentgrasp-service child process (killed at the end of the test if it still runs).
class ServiceProcess : public fg::testing::ChildProcess {
 public:
  ServiceProcess(int domain, int workers, int queue, const std::vector<std::string>& more = {})
      : ChildProcess(Args(domain, workers, queue, more)) {}

 private:
  static std::vector<std::string> Args(int domain, int workers, int queue, const std::vector<std::string>& more) {
    std::vector<std::string> args = {ServiceBinary(), "--domain", std::to_string(domain), "--workers",
                                     std::to_string(workers), "--queue", std::to_string(queue)};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
};

// Cleans the SHM segments left by killed processes once all tests ran.
class ShmCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    // fastdds-tools may be absent; the test does not depend on it.
    const int rc = std::system("fastdds shm clean >/dev/null 2>&1");
    (void)rc;
  }
};

ClientOptions OptionsFor(int domain, const std::string& name) {
  ClientOptions o;
  o.domain_id = domain;
  o.name = name;
  return o;
}

// A request that plans quickly: three iterations of the reference problem (a fixed target:
// no task map, so the transport and the service's bookkeeping are what these tests exercise).
ClientPlanRequest QuickRequest(const std::string& id) {
  ClientPlanRequest r;
  r.request_id = id;
  r.options.goal = "fixed";
  r.options.max_iterations = 3;
  r.options.time_budget_s = 60.0;
  return r;
}

// A request that plans until its budget or a cancel: a 30 s movement (3000 steps) whose
// optimization never converges (at the default tolerances it converged in 1.2 s on a fast run).
ClientPlanRequest UnendingRequest(const std::string& id, double budget_s) {
  ClientPlanRequest r = QuickRequest(id);
  r.options.max_iterations = 100000;
  r.options.duration_s = 30.0;
  r.options.tolerance = 1e-12;
  r.options.absolute_tolerance = 1e-12;
  r.options.time_budget_s = budget_s;
  return r;
}

// Runs body(client, c, fail) for clients c = 0 .. n − 1 at once, each on its own thread with a
// PlanningClient named prefix-c that has found the service; fail(message) records a failure
// (thread-safe), reported by the caller's test. @returns the failures.
std::vector<std::string> OnClientsAtOnce(
    int domain, int n, const std::string& prefix,
    const std::function<void(PlanningClient&, int, const std::function<void(const std::string&)>&)>& body) {
  std::mutex mutex;
  std::vector<std::string> failures;
  const auto fail = [&](const std::string& m) {
    std::lock_guard<std::mutex> lock(mutex);
    failures.push_back(m);
  };
  std::vector<std::thread> threads;
  for (int c = 0; c < n; ++c) {
    threads.emplace_back([&, c] {
      PlanningClient client(OptionsFor(domain, prefix + std::to_string(c)));
      if (!client.WaitForService(seconds(30))) return fail("client " + std::to_string(c) + ": no service");
      body(client, c, fail);
    });
  }
  for (std::thread& t : threads) t.join();
  return failures;
}

// Statuses that mean "the planner ran and returned a plan".
bool Planned(ReplyStatus s) {
  return s == ReplyStatus::kSuccess || s == ReplyStatus::kNotConverged ||
         s == ReplyStatus::kTargetNotReached || s == ReplyStatus::kInCollision ||
         s == ReplyStatus::kTimeout;
}

class ServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Inherited by the service children: localhost only, SHM segments large enough for clouds.
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", LocalhostProfile().c_str(), 1);
    // A task-map store of this run's own, inherited by the service children, removed after.
    TaskMapDirectory() = std::filesystem::temp_directory_path() /
                         ("fg_service_test_maps_" + std::to_string(getpid()));
    std::filesystem::remove_all(TaskMapDirectory());
    setenv("FLUENTGRASP_TASKMAP_DIR", TaskMapDirectory().c_str(), 1);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(TaskMapDirectory()); }
  static std::filesystem::path& TaskMapDirectory() {
    static std::filesystem::path directory;
    return directory;
  }
};

// (a) The paper's problem, basket near the robot: a successful plan whose reply matches the
// request, with the attractors, the trajectory and the progress of every iteration.
TEST_F(ServiceTest, PaperBasketNearSucceeds) {
  const int domain = DomainFor(0);
  ServiceProcess service(domain, 2, 16);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "near-client"));
  const Clock::time_point t0 = Clock::now();
  ASSERT_TRUE(client.WaitForService(seconds(30))) << "no service on domain " << domain;
  std::printf("[ timing ] discovery %.0f ms\n", Ms(Clock::now() - t0));
  const std::vector<ServiceInfo> services = client.Services();
  ASSERT_EQ(services.size(), 1u);
  EXPECT_EQ(services[0].pid, service.pid());

  ClientPlanRequest request;
  request.request_id = "near-1";
  request.scenario = "paper-basket";
  request.placement = "near";
  request.options.time_budget_s = 60.0;
  std::mutex mutex;
  std::vector<int> iterations;
  std::set<std::string> progress_ids;
  auto future = client.Plan(request, seconds(120), [&](const PlanProgress& p) {
    std::lock_guard<std::mutex> lock(mutex);
    iterations.push_back(p.iteration);
    progress_ids.insert(p.request_id);
  });
  const ClientPlanReply reply = future.get();
  std::printf("[ timing ] plan round trip %.0f ms, %d iterations, cost %.4g: %s %s\n",
              reply.round_trip_ms, reply.iterations, reply.cost, reply.status_name.c_str(),
              reply.message.c_str());
  for (const StageTime& t : reply.timings_ms)
    std::printf("[ timing ]   %s %.2f ms\n", t.stage.c_str(), t.ms);

  ASSERT_EQ(reply.status, ReplyStatus::kSuccess) << reply.status_name << ": " << reply.message;
  EXPECT_EQ(reply.request_id, "near-1");
  EXPECT_EQ(reply.service_id, services[0].instance_id);
  EXPECT_EQ(reply.scenario, "paper-basket");
  EXPECT_EQ(reply.placement, "near");
  EXPECT_EQ(reply.robot, "humanoid");
  EXPECT_EQ(reply.task_layout.size(), 21u);
  EXPECT_EQ(reply.attractors.rows(), 21);
  EXPECT_EQ(reply.attractors.cols(), 12);
  EXPECT_EQ(reply.q_trajectory.rows(), static_cast<Eigen::Index>(reply.dof_names.size()));
  EXPECT_EQ(reply.q_trajectory.cols(), 301);  // 3 s at 10 ms, q_0 .. q_T
  EXPECT_TRUE(reply.q_trajectory.allFinite());
  EXPECT_NEAR(reply.dt_s, 0.01, 1e-12);
  EXPECT_EQ(reply.term_names.size(), reply.term_values.size());
  EXPECT_FALSE(reply.term_names.empty());
  EXPECT_EQ(static_cast<int>(reply.history.size()), reply.iterations + 1);
  EXPECT_EQ(reply.target_components.size(), static_cast<size_t>(reply.target_residual.size()));
  EXPECT_FALSE(reply.cache_hit);
  // The rollouts of both stages are counted; the cost helper ran beside some of them or none
  // (only when a core was free), never beside more than ran.
  EXPECT_GT(reply.forward_passes, 0);
  EXPECT_GT(reply.backward_passes, 0);
  EXPECT_GT(reply.coarse_forward_passes, 0);
  EXPECT_GT(reply.coarse_backward_passes, 0);
  EXPECT_GE(reply.cost_helper_passes, 0);
  EXPECT_LE(reply.cost_helper_passes, reply.forward_passes + reply.coarse_forward_passes);
  const auto stage = [&](const std::string& name) {
    return std::count_if(reply.timings_ms.begin(), reply.timings_ms.end(),
                         [&](const StageTime& t) { return t.stage == name && t.ms > 0.0; });
  };
  EXPECT_EQ(stage("forward_pass"), 1);
  EXPECT_EQ(stage("coarse_forward_pass"), 1);
  // The grasp came from the basket's task map, built for this request (the store was empty).
  EXPECT_TRUE(reply.grasp.used_task_map);
  EXPECT_EQ(reply.grasp.taskmap_signature, "model:basket");
  EXPECT_FALSE(reply.grasp.taskmap_cache_hit);
  EXPECT_GT(reply.grasp.taskmap_build_ms, 0.0);
  EXPECT_GE(reply.grasp.cluster, 0);
  EXPECT_GE(reply.grasp.comfort_cluster, 0);
  EXPECT_LE(reply.grasp.map_distance_m, 0.01);
  EXPECT_FALSE(reply.grasp.clusters.empty());
  EXPECT_TRUE(std::filesystem::exists(TaskMapDirectory())) << "the map was not saved";

  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(progress_ids, std::set<std::string>{"near-1"});
  // Progress is RELIABLE: every iteration 0..N arrives, in order.
  ASSERT_EQ(static_cast<int>(iterations.size()), reply.iterations + 1);
  for (size_t i = 0; i < iterations.size(); ++i) EXPECT_EQ(iterations[i], static_cast<int>(i));

  // The same scene again comes from the cache.
  const ClientPlanReply again = client.Plan(QuickRequest("near-2"), seconds(60)).get();
  EXPECT_TRUE(Planned(again.status)) << again.status_name << ": " << again.message;
  EXPECT_TRUE(again.cache_hit);
  EXPECT_FALSE(again.grasp.used_task_map);  // a fixed target
  // With the task map again: the map is the one in memory now.
  ClientPlanRequest with_map = QuickRequest("near-3");
  with_map.options.goal = "taskmap";
  const ClientPlanReply third = client.Plan(with_map, seconds(60)).get();
  EXPECT_TRUE(third.grasp.used_task_map) << third.status_name << ": " << third.message;
  EXPECT_TRUE(third.grasp.taskmap_cache_hit);
  EXPECT_EQ(client.stats().unmatched_replies, 0u);
}

// (b) Four clients (threads, each its own participant) × 25 requests in flight at once: every
// reply is matched to its request exactly once.
TEST_F(ServiceTest, FourClientsTwentyFiveRequestsEachAllMatchedOnce) {
  const int domain = DomainFor(1);
  ServiceProcess service(domain, 2, 128);
  ASSERT_TRUE(service.started());
  constexpr int kClients = 4, kRequests = 25;
  std::mutex mutex;
  std::map<std::string, int> replies_per_id;
  std::atomic<int> ready{0};
  const Clock::time_point t0 = Clock::now();
  const std::vector<std::string> failures = OnClientsAtOnce(
      domain, kClients, "load-", [&](PlanningClient& client, int c, const std::function<void(const std::string&)>& fail) {
      ++ready;
      std::vector<std::pair<std::string, std::future<ClientPlanReply>>> futures;
      for (int i = 0; i < kRequests; ++i) {
        const std::string id = "c" + std::to_string(c) + "-r" + std::to_string(i);
        futures.emplace_back(id, client.Plan(QuickRequest(id), seconds(240)));
      }
      for (auto& [id, future] : futures) {
        const ClientPlanReply reply = future.get();
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++replies_per_id[reply.request_id];
        }
        if (reply.request_id != id || !Planned(reply.status) || reply.iterations != 3) {
          fail(id + " got " + reply.request_id + " " + reply.status_name + " (" +
               std::to_string(reply.iterations) + " iterations): " + reply.message);
        }
      }
      const ClientStats stats = client.stats();
      if (stats.requests_sent != kRequests || stats.replies != kRequests || stats.unmatched_replies != 0) {
        fail("client " + std::to_string(c) + ": sent " + std::to_string(stats.requests_sent) + ", replies " +
             std::to_string(stats.replies) + ", unmatched " + std::to_string(stats.unmatched_replies));
      }
    });
  std::printf("[ timing ] %d × %d requests (3 iterations each): %.0f ms\n", kClients, kRequests,
              Ms(Clock::now() - t0));
  EXPECT_EQ(ready.load(), kClients);
  for (const std::string& f : failures) ADD_FAILURE() << f;
  EXPECT_EQ(static_cast<int>(replies_per_id.size()), kClients * kRequests);
  for (const auto& [id, count] : replies_per_id) EXPECT_EQ(count, 1) << id;
}

// Two clients that name their requests alike ("same-0", "same-1", … in both, at once): each
// sees the progress of its own requests only, every iteration once, in order (progress is
// related to the request's sample, as the reply is).
TEST_F(ServiceTest, ClientsWithTheSameRequestIdsGetOnlyTheirOwnProgress) {
  const int domain = DomainFor(15);
  ServiceProcess service(domain, 2, 64);
  ASSERT_TRUE(service.started());
  constexpr int kClients = 2, kRequests = 6;
  const std::vector<std::string> failures = OnClientsAtOnce(
      domain, kClients, "same-", [&](PlanningClient& client, int c, const std::function<void(const std::string&)>& fail) {
      std::map<std::string, std::vector<int>> seen;  // request id → iterations, as they came
      std::mutex seen_mutex;
      std::vector<std::pair<std::string, std::future<ClientPlanReply>>> futures;
      for (int i = 0; i < kRequests; ++i) {
        const std::string id = "same-" + std::to_string(i);
        futures.emplace_back(id, client.Plan(QuickRequest(id), seconds(120), [&, id](const PlanProgress& p) {
          std::lock_guard<std::mutex> lock(seen_mutex);
          seen[id].push_back(p.request_id == id ? p.iteration : -1000);
        }));
      }
      std::map<std::string, ClientPlanReply> replies;
      for (auto& [id, future] : futures) replies[id] = future.get();
      // (The last progress may come just after its reply, on the other reader.)
      const Clock::time_point settle = Clock::now() + seconds(2);
      for (bool all = false; !all && Clock::now() < settle; std::this_thread::sleep_for(std::chrono::milliseconds(20))) {
        std::lock_guard<std::mutex> lock(seen_mutex);
        all = std::all_of(replies.begin(), replies.end(), [&](const auto& r) {
          return seen[r.first].size() >= static_cast<size_t>(r.second.iterations) + 1;
        });
      }
      for (const auto& [id, reply] : replies) {
        std::vector<int> expected(static_cast<size_t>(reply.iterations) + 1);
        for (size_t k = 0; k < expected.size(); ++k) expected[k] = static_cast<int>(k);
        std::lock_guard<std::mutex> lock(seen_mutex);
        if (!Planned(reply.status) || seen[id] != expected) {
          std::string got;
          for (const int k : seen[id]) got += " " + std::to_string(k);
          fail("client " + std::to_string(c) + " " + id + ": " + reply.status_name + ", " +
               std::to_string(reply.iterations) + " iterations, progress seen:" + got);
        }
      }
    });
  for (const std::string& f : failures) ADD_FAILURE() << f;
}

// (c) Malformed and invalid requests are answered with errors naming the problem, while the
// requests around them succeed and the service keeps serving.
TEST_F(ServiceTest, MalformedAndInvalidRequestsAnsweredWhileOthersSucceed) {
  const int domain = DomainFor(2);
  ServiceProcess service(domain, 2, 32);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "bad-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));

  struct Case {
    std::string id;
    ClientPlanRequest request;
    ReplyStatus expected;
    std::string mentions;  // the message names this
  };
  std::vector<Case> cases;
  auto add = [&](const std::string& id, ReplyStatus expected, const std::string& mentions,
                 auto&& edit) {
    ClientPlanRequest r = QuickRequest(id);
    edit(r);
    cases.push_back({id, r, expected, mentions});
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  add("good-1", ReplyStatus::kSuccess, "", [](ClientPlanRequest&) {});
  add("malformed-sizes", ReplyStatus::kMalformedRequest, "values for 2 components",
      [](ClientPlanRequest& r) {
        r.target_components = {"hand_position.x", "hand_position.y"};
        r.target_values = Eigen::VectorXd::Constant(1, 0.3);
      });
  add("malformed-nan-start", ReplyStatus::kMalformedRequest, "start.q[", [](ClientPlanRequest& r) {
    r.start_dof_names = {"r_shoulder_pitch"};
    r.q_start = Eigen::VectorXd::Constant(1, std::numeric_limits<double>::quiet_NaN());
  });
  add("malformed-nan-cloud", ReplyStatus::kMalformedRequest, "no finite point",
      [&](ClientPlanRequest& r) {
        r.cloud = MakeXyzCloud(Eigen::Matrix3Xf::Constant(3, 640 * 48, nan), "camera");
      });
  add("malformed-cloud-size", ReplyStatus::kMalformedRequest, "row_step", [](ClientPlanRequest& r) {
    r.cloud = MakeXyzCloud(Eigen::Matrix3Xf::Ones(3, 100), "camera");
    r.cloud->row_step = 100;  // less than width × point_step
  });
  add("malformed-cloud-padding", ReplyStatus::kMalformedRequest, "bytes beyond width × point_step",
      [](ClientPlanRequest& r) {  // 1 point in 1 MB: padding the points do not need
        r.cloud = MakeXyzCloud(Eigen::Matrix3Xf::Ones(3, 1), "camera");
        r.cloud->row_step = 1u << 20;
        r.cloud->data.resize(r.cloud->row_step);
      });
  add("malformed-cloud-two-x", ReplyStatus::kMalformedRequest, "two fields \"x\"", [](ClientPlanRequest& r) {
    r.cloud = MakeXyzCloud(Eigen::Matrix3Xf::Ones(3, 100), "camera");
    r.cloud->fields.push_back({"x", 8, 7, 1});  // a second x (the last one was read)
  });
  add("malformed-cloud-overlap", ReplyStatus::kMalformedRequest, "overlap", [](ClientPlanRequest& r) {
    r.cloud = MakeXyzCloud(Eigen::Matrix3Xf::Ones(3, 100), "camera");
    for (auto& f : r.cloud->fields) {
      if (f.name == "y") f.offset = 2;  // y's bytes inside x's
    }
  });
  add("malformed-target-weight", ReplyStatus::kMalformedRequest, "target.weights[0] is 1e+300",
      [](ClientPlanRequest& r) {
        r.target_components = {"hand_position.x"};
        r.target_values = Eigen::VectorXd::Constant(1, 0.3);
        r.target_weights = Eigen::VectorXd::Constant(1, 1e300);
      });
  add("malformed-far-start", ReplyStatus::kMalformedRequest, "start.q[0] is 1e+09",
      [](ClientPlanRequest& r) {
        r.start_dof_names = {"base_x"};
        r.q_start = Eigen::VectorXd::Constant(1, 1e9);
      });
  add("invalid-placement", ReplyStatus::kInvalidRequest, "on_the_moon",
      [](ClientPlanRequest& r) { r.placement = "on_the_moon"; });
  add("invalid-scenario", ReplyStatus::kInvalidRequest, "kitchen",
      [](ClientPlanRequest& r) { r.scenario = "kitchen"; });
  add("invalid-object", ReplyStatus::kInvalidRequest, "teapot", [](ClientPlanRequest& r) {
    r.objects.push_back({"teapot", Eigen::Isometry3d::Identity()});
  });
  add("invalid-start-beyond-limits", ReplyStatus::kInvalidRequest, "head_tilt = 100 is outside its limits",
      [](ClientPlanRequest& r) {
        r.start_dof_names = {"head_tilt"};
        r.q_start = Eigen::VectorXd::Constant(1, 100.0);
      });
  add("invalid-component", ReplyStatus::kInvalidRequest, "nose.x", [](ClientPlanRequest& r) {
    r.target_components = {"nose.x"};
    r.target_values = Eigen::VectorXd::Zero(1);
  });
  add("invalid-optimizer", ReplyStatus::kInvalidOptions, "adam",
      [](ClientPlanRequest& r) { r.options.optimizer = "adam"; });
  add("invalid-goal", ReplyStatus::kInvalidOptions, "teleport",
      [](ClientPlanRequest& r) { r.options.goal = "teleport"; });
  add("invalid-budget", ReplyStatus::kInvalidOptions, "time_budget_s",
      [](ClientPlanRequest& r) { r.options.time_budget_s = -1.0; });
  add("malformed-nan-budget", ReplyStatus::kMalformedRequest, "time_budget_s",
      [](ClientPlanRequest& r) { r.options.time_budget_s = std::nan(""); });
  add("invalid-tolerance", ReplyStatus::kInvalidOptions, "options.tolerance",
      [](ClientPlanRequest& r) { r.options.tolerance = 2.0; });
  add("invalid-coarse-factor", ReplyStatus::kInvalidOptions, "options.coarse_factor",
      [](ClientPlanRequest& r) { r.options.coarse_factor = -3; });
  add("invalid-weight-name", ReplyStatus::kInvalidOptions, "unknown cost term \"lenght\"",
      [](ClientPlanRequest& r) { r.options.weights = {{"lenght", 1.0}}; });
  add("invalid-weight-negative", ReplyStatus::kInvalidOptions, "options.weights collision is -1",
      [](ClientPlanRequest& r) { r.options.weights = {{"collision", -1.0}}; });
  add("malformed-weight-nan", ReplyStatus::kMalformedRequest, "options.weights length",
      [](ClientPlanRequest& r) { r.options.weights = {{"length", std::nan("")}}; });
  add("good-weights", ReplyStatus::kSuccess, "", [](ClientPlanRequest& r) {
    r.options.weights = {{"length", 1.0}, {"final_velocity", 2.0}};  // shorter motions
  });
  add("good-fine-only", ReplyStatus::kSuccess, "", [](ClientPlanRequest& r) {
    r.options.coarse_factor = 1;  // no coarse stage
    r.options.absolute_tolerance = 0.5;
  });
  add("good-cloud", ReplyStatus::kSuccess, "", [](ClientPlanRequest& r) {
    // A full 640 × 480 camera cloud (4.9 MB): fragmented, over SHM.
    Eigen::Matrix3Xf p_C(3, 640 * 480);
    for (int i = 0; i < p_C.cols(); ++i) p_C.col(i) << (i % 640) * 1e-3f, (i / 640) * 1e-3f, 1.0f;
    r.cloud = MakeXyzCloud(p_C, "camera");
  });
  add("good-moved-basket", ReplyStatus::kSuccess, "", [](ClientPlanRequest& r) {
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.translation() << 0.42, -0.08, 0.60;  // 2 cm left of "near"
    r.objects.push_back({"basket", X_WO});
  });
  add("good-hint", ReplyStatus::kSuccess, "", [](ClientPlanRequest& r) {
    r.target_hint_W = Eigen::Vector3d(0.42, -0.10, 0.85);  // above the basket
  });
  add("invalid-hint", ReplyStatus::kInvalidRequest, "target hint",
      [](ClientPlanRequest& r) { r.target_hint_W = Eigen::Vector3d(3.0, 3.0, 0.0); });
  add("malformed-quaternion", ReplyStatus::kMalformedRequest, "norm", [](ClientPlanRequest& r) {
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.linear() *= 2.0;  // not a rotation
    r.objects.push_back({"basket", X_WO});
  });
  add("good-2", ReplyStatus::kSuccess, "", [](ClientPlanRequest&) {});

  std::vector<std::future<ClientPlanReply>> futures;
  for (const Case& c : cases) futures.push_back(client.Plan(c.request, seconds(120)));
  for (size_t i = 0; i < cases.size(); ++i) {
    const ClientPlanReply reply = futures[i].get();
    const Case& c = cases[i];
    EXPECT_EQ(reply.request_id, c.id);
    if (c.expected == ReplyStatus::kSuccess) {
      EXPECT_TRUE(Planned(reply.status))
          << c.id << ": " << reply.status_name << " " << reply.message;
      EXPECT_EQ(reply.iterations, 3) << c.id;
    } else {
      EXPECT_EQ(reply.status, c.expected)
          << c.id << ": " << reply.status_name << " " << reply.message;
      EXPECT_NE(reply.message.find(c.mentions), std::string::npos)
          << c.id << ": \"" << reply.message << "\" does not mention \"" << c.mentions << "\"";
      std::printf("[ errors ] %-20s %-18s %s\n", c.id.c_str(), reply.status_name.c_str(),
                  reply.message.c_str());
    }
  }
  // Still serving.
  const ClientPlanReply after = client.Plan(QuickRequest("after"), seconds(60)).get();
  EXPECT_TRUE(Planned(after.status)) << after.status_name << ": " << after.message;
  EXPECT_TRUE(service.running());
  EXPECT_EQ(waitpid(service.pid(), nullptr, WNOHANG), 0) << "the service exited";
}

// (d) The service is killed (SIGKILL) in the middle of a plan: the client reports the lost
// service within 2 s.
TEST_F(ServiceTest, ServiceKilledMidRequestReportedLostWithinTwoSeconds) {
  const int domain = DomainFor(3);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "victim-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  ClientPlanRequest request;
  request.request_id = "long";
  request.options.max_iterations = 100000;
  request.options.time_budget_s = 300.0;
  std::atomic<int> iterations{0};
  auto future = client.Plan(request, seconds(300), [&](const PlanProgress&) { ++iterations; });
  const Clock::time_point wait_start = Clock::now();
  while (iterations.load() < 2 && Clock::now() - wait_start < seconds(60)) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  ASSERT_GE(iterations.load(), 2) << "the plan never got going";
  const Clock::time_point killed = Clock::now();
  service.Kill(SIGKILL);
  ASSERT_EQ(future.wait_for(seconds(5)), std::future_status::ready) << "no word of the loss";
  const double detected_ms = Ms(Clock::now() - killed);
  const ClientPlanReply reply = future.get();
  std::printf("[ timing ] service lost detected %.0f ms after SIGKILL: %s\n", detected_ms,
              reply.message.c_str());
  EXPECT_EQ(reply.status, ReplyStatus::kServiceLost) << reply.status_name << ": " << reply.message;
  EXPECT_EQ(reply.request_id, "long");
  EXPECT_LT(detected_ms, 2000.0);
  // And no live service is left to ask.
  EXPECT_EQ(client.Plan(QuickRequest("after"), seconds(5)).get().status, ReplyStatus::kNoService);
}

// The time budget is honoured: the best so far comes back when it runs out.
// The head camera's cloud of the scene with a box the scene model does not have (10 cm, on the
// table beside the basket): the service perceives it, keeps it as an obstacle the plan watches,
// and still plans.
// What the paper-basket humanoid's head camera sees with the head turned down toward the table
// (the start posture looks ahead, over it): *tilt_rad the head's tilt, *X_WC the camera pose.
perception::PointCloud HeadCameraView(const models::Scenario& scene, double* tilt_rad, Eigen::Isometry3d* X_WC) {
  Eigen::VectorXd q = scene.q_start;
  const int tilt = scene.model.DofIndex("head_tilt");
  q[tilt] = *tilt_rad = std::min(0.7, scene.model.dof(tilt).upper);
  models::KinematicState state(scene.model);
  state.Update(q);
  *X_WC = state.X_WB(scene.model.BodyIndex("camera"));
  return perception::DepthCamera(scene.model).Render(state, *X_WC);
}

// The finite points of a cloud (a camera's misses are NaN).
std::vector<Eigen::Vector3f> FinitePoints(const perception::PointCloud& cloud) {
  std::vector<Eigen::Vector3f> points;
  for (const Eigen::Vector3f& p : cloud.points) {
    if (p.allFinite()) points.push_back(p);
  }
  return points;
}

TEST_F(ServiceTest, UnmodelledObstacleInTheCloudIsPlannedAround) {
  const models::Scenario scene = models::MakePaperBasketScenario("near");
  double tilt = 0.0;
  Eigen::Isometry3d X_WC;
  std::vector<Eigen::Vector3f> points = FinitePoints(HeadCameraView(scene, &tilt, &X_WC));
  // The box's top and its faces toward the robot, 5 mm apart, in the camera frame.
  const Eigen::Vector3d centre(0.40, 0.16, 0.65);
  int box_points = 0;
  for (double u = -0.05; u <= 0.05; u += 0.005) {
    for (double v = -0.05; v <= 0.05; v += 0.005) {
      for (const Eigen::Vector3d& p_W : {Eigen::Vector3d(centre.x() + u, centre.y() + v, centre.z() + 0.05),
                                         Eigen::Vector3d(centre.x() - 0.05, centre.y() + u, centre.z() + v),
                                         Eigen::Vector3d(centre.x() + u, centre.y() - 0.05, centre.z() + v)}) {
        points.push_back((X_WC.inverse() * p_W).cast<float>());
        ++box_points;
      }
    }
  }
  ASSERT_GT(points.size(), 10000u) << "the camera does not see the table";
  Eigen::Matrix3Xf p_C(3, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) p_C.col(static_cast<Eigen::Index>(i)) = points[i];

  const int domain = DomainFor(6);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "obstacle-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  ClientPlanRequest r = QuickRequest("obstacle");
  r.options.max_iterations = 20;
  r.cloud = MakeXyzCloud(p_C, "camera");
  r.start_dof_names = {"head_tilt"};
  r.q_start = Eigen::VectorXd::Constant(1, tilt);
  const ClientPlanReply reply = client.Plan(r, seconds(120)).get();
  std::printf("[ result ] %zu points (%d of the box): %s; perception %s, %d obstacle cells, %d unmodelled\n",
              points.size(), box_points, reply.status_name.c_str(), reply.perception.status.c_str(),
              reply.perception.obstacle_voxels, reply.perception.unmodelled_voxels);
  EXPECT_TRUE(Planned(reply.status)) << reply.status_name << ": " << reply.message;
  ASSERT_TRUE(reply.perception.present);
  EXPECT_EQ(reply.perception.status, "success") << reply.perception.message;
  EXPECT_GT(reply.perception.unmodelled_voxels, 0) << "the box was not kept as an obstacle";
  // Without the box, everything the camera sees is in the model: nothing unmodelled.
  ClientPlanRequest plain = QuickRequest("plain");
  plain.options.max_iterations = 1;
  plain.cloud = MakeXyzCloud(p_C.leftCols(p_C.cols() - box_points), "camera");
  plain.start_dof_names = r.start_dof_names;
  plain.q_start = r.q_start;
  const ClientPlanReply without = client.Plan(plain, seconds(120)).get();
  EXPECT_EQ(without.perception.unmodelled_voxels, 0) << without.perception.message;
}

// A client's shared-memory segment sized to its requests (ClientOptions::shm_segment_bytes, as
// the CLI sizes its own): a 307,200-point cloud (4.9 MB) goes through a segment of 4 MiB plus
// twice the cloud; through one smaller than the request (64 KiB) it still arrives, in fragments
// (measured: 347 against 243 ms), so the size trades start-up time only. A segment below
// 64 KiB is refused naming the option.
TEST_F(ServiceTest, ClientSegmentSizedToItsRequests) {
  const models::Scenario scene = models::MakePaperBasketScenario("near");
  double tilt = 0.0;
  Eigen::Isometry3d X_WC;
  const std::vector<Eigen::Vector3f> finite = FinitePoints(HeadCameraView(scene, &tilt, &X_WC));
  ASSERT_GT(finite.size(), 10000u) << "the camera does not see the table";
  // A full camera frame's worth: the view's points repeated (the service's voxel grid merges them).
  Eigen::Matrix3Xf p_C(3, 640 * 480);
  for (Eigen::Index i = 0; i < p_C.cols(); ++i) p_C.col(i) = finite[static_cast<size_t>(i) % finite.size()];

  ClientOptions tiny = OptionsFor(0, "tiny-segment");
  tiny.shm_segment_bytes = 1000;
  std::string why;
  EXPECT_FALSE(tiny.IsValid(&why));
  EXPECT_NE(why.find("shared-memory segment"), std::string::npos) << why;
  EXPECT_THROW(PlanningClient{tiny}, std::exception);

  const int domain = DomainFor(10);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  ClientPlanRequest r = QuickRequest("big-cloud");
  r.options.max_iterations = 1;
  r.cloud = MakeXyzCloud(p_C, "camera");
  r.start_dof_names = {"head_tilt"};
  r.q_start = Eigen::VectorXd::Constant(1, tilt);
  ClientOptions sized = OptionsFor(domain, "sized-segment");
  sized.shm_segment_bytes = static_cast<std::uint32_t>((4u << 20) + 2 * r.cloud->data.size());
  PlanningClient client(sized);
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  const ClientPlanReply reply = client.Plan(r, seconds(120)).get();
  std::printf("[ result ] %.1f MB cloud through a %.1f MiB segment: %s, round trip %.0f ms; perception %s\n",
              r.cloud->data.size() / 1e6, sized.shm_segment_bytes / 1048576.0, reply.status_name.c_str(),
              reply.round_trip_ms, reply.perception.message.c_str());
  EXPECT_TRUE(Planned(reply.status)) << reply.status_name << ": " << reply.message;
  ASSERT_TRUE(reply.perception.present);
  EXPECT_EQ(reply.perception.status, "success") << reply.perception.message;

  ClientOptions small = OptionsFor(domain, "small-segment");
  small.shm_segment_bytes = 65536;
  PlanningClient small_client(small);
  ASSERT_TRUE(small_client.WaitForService(seconds(30)));
  ClientPlanRequest again = r;
  again.request_id = "big-cloud-small-segment";
  const ClientPlanReply small_reply = small_client.Plan(again, seconds(120)).get();
  std::printf("[ result ] the same through 64 KiB: %s, round trip %.0f ms\n", small_reply.status_name.c_str(),
              small_reply.round_trip_ms);
  EXPECT_TRUE(Planned(small_reply.status)) << small_reply.status_name << ": " << small_reply.message;
  EXPECT_EQ(small_reply.perception.message, reply.perception.message);
}

// `fluentgrasp plan --cloud FILE`: a point cloud file of the scene (the head camera's view,
// written as PCD) goes with the request; the service perceives the table and the basket in it
// and plans; with --local the same pipeline in the CLI's process gives the same plan. A missing
// file and a file without a finite point are refused by the CLI, naming the problem.
TEST_F(ServiceTest, CliPlansFromACloudFile) {
  const models::Scenario scene = models::MakePaperBasketScenario("near");
  double tilt = 0.0;
  Eigen::Isometry3d X_WC;
  const perception::PointCloud seen = HeadCameraView(scene, &tilt, &X_WC);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("fg_cli_cloud_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "head_camera.pcd").string();
  perception::SavePcd(file, seen);
  perception::PointCloud nothing = seen;
  for (Eigen::Vector3f& p : nothing.points) p.setConstant(std::nanf(""));
  const std::string empty_file = (dir / "no_points.pcd").string();
  perception::SavePcd(empty_file, nothing);

  const int domain = DomainFor(9);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  const std::string cli = Env("FG_CLI_BINARY", FG_CLI_BINARY) + " plan --goal fixed --max-iterations 20 --json " +
                          "--no-progress --wait 30 --domain " + std::to_string(domain) + " --profile " +
                          LocalhostProfile() + " --start head_tilt=" + std::to_string(tilt);
  int status = 0;
  const std::string out = fg::testing::RunCommand(cli + " --cloud " + file, &status);
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  std::printf("[ result ] %s; perception %s\n", j.value("status", "?").c_str(),
              j.contains("perception") ? j["perception"].value("message", "").c_str() : "absent");
  // The planner ran (20 iterations from the tilted head need not reach a collision-free grasp).
  const std::set<std::string> planned = {"success", "not_converged", "target_not_reached", "in_collision", "timeout"};
  EXPECT_EQ(planned.count(j.value("status", "")), 1u) << out;
  EXPECT_EQ(j["iterations"], 20) << out;
  ASSERT_TRUE(j.contains("perception")) << out;
  EXPECT_EQ(j["perception"]["status"], "success") << out;
  EXPECT_NEAR(j["perception"]["table_height_m"].get<double>(), 0.60, 0.01) << out;
  EXPECT_TRUE(j["perception"]["target_found"].get<bool>()) << out;

  // --local: the service's own pipeline in the CLI's process, the same plan and perception.
  const std::string csv_file = (dir / "q.csv").string();
  const std::string local_out = fg::testing::RunCommand(cli + " --local --cloud " + file + " --trajectory-csv " + csv_file, &status);
  const nlohmann::json local = nlohmann::json::parse(local_out, nullptr, false);
  ASSERT_FALSE(local.is_discarded()) << local_out;
  EXPECT_EQ(local["status"], j["status"]) << local_out;
  EXPECT_EQ(local["iterations"], j["iterations"]) << local_out;
  EXPECT_EQ(local["cost"], j["cost"]) << local_out;
  EXPECT_EQ(local["service_id"], "local") << local_out;
  ASSERT_TRUE(local.contains("perception")) << local_out;
  EXPECT_EQ(local["perception"]["message"], j["perception"]["message"]) << local_out;
  // The trajectory file: a header naming the time column and every DoF of the plan (as its
  // final configuration does), then one row of as many numbers per control step.
  ASSERT_EQ(local.value("trajectory_csv", ""), csv_file) << local_out;
  {
    std::ifstream in(csv_file);
    std::string header, line;
    ASSERT_TRUE(std::getline(in, header));
    std::vector<std::string> columns;
    for (std::stringstream cells(header); std::getline(cells, line, ',');) columns.push_back(line);
    ASSERT_EQ(columns.size(), local["final_configuration"].size() + 1) << header;
    EXPECT_EQ(columns[0], "time_s");
    for (size_t i = 1; i < columns.size(); ++i) EXPECT_TRUE(local["final_configuration"].contains(columns[i])) << columns[i];
    int rows = 0;
    while (std::getline(in, line)) {
      ++rows;
      EXPECT_EQ(static_cast<size_t>(std::count(line.begin(), line.end(), ',')) + 1, columns.size()) << line;
    }
    EXPECT_EQ(rows, 301);  // 3 s at 10 ms, both ends
  }

  // A budget shorter than the perception of the cloud: answered when it runs out, at the
  // perception's next stage, not after it.
  {
    const std::string out = fg::testing::RunCommand(cli + " --cloud " + file + " --time-budget 0.02", &status);
    const nlohmann::json t = nlohmann::json::parse(out, nullptr, false);
    ASSERT_FALSE(t.is_discarded()) << out;
    EXPECT_EQ(t.value("status", ""), "timeout") << out;
    EXPECT_NE(t.value("message", "").find("while perceiving the cloud"), std::string::npos) << out;
    EXPECT_EQ(t.value("iterations", -1), 0) << out;
  }
  for (const auto& [bad, why] : {std::pair{std::string("/nonexistent/scene.pcd"), std::string("/nonexistent/scene.pcd")},
                                 std::pair{empty_file, std::string("no finite point")}}) {
    const std::string refused = fg::testing::RunCommand(cli + " --cloud " + bad, &status);
    const nlohmann::json r = nlohmann::json::parse(refused, nullptr, false);
    ASSERT_FALSE(r.is_discarded()) << refused;
    EXPECT_NE(status, 0) << refused;
    EXPECT_EQ(r["status"], "invalid_input") << refused;
    EXPECT_NE(r["message"].get<std::string>().find(why), std::string::npos) << refused;
  }
  std::filesystem::remove_all(dir);
}

// The movement's shape from the command line: K attractors over a duration, the trajectory
// sampled at the control step over it; out-of-range values are refused naming the option.
TEST_F(ServiceTest, CliSetsTheMovementsAttractorsAndDuration) {
  const std::string cli = Env("FG_CLI_BINARY", FG_CLI_BINARY);
  const std::filesystem::path csv = std::filesystem::temp_directory_path() / ("fg_shape_" + std::to_string(getpid()) + ".csv");
  int status = 0;
  const std::string out = fg::testing::RunCommand(cli + " plan --local --goal fixed --attractors 4 --duration 2 "
                                                        "--max-iterations 3 --json --trajectory-csv " + csv.string() +
                                                        " 2>/dev/null",
                                                  &status);
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  ASSERT_TRUE(j.contains("attractors")) << out;
  EXPECT_EQ(j["attractors"].size(), 4u) << out;
  EXPECT_DOUBLE_EQ(j["duration_s"].get<double>(), 2.0) << out;
  std::ifstream in(csv);
  int rows = -1;  // the header
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 201) << "2 s at 10 ms, q_0 .. q_T";
  std::filesystem::remove(csv);
  for (const std::string& bad : {std::string("--attractors 0"), std::string("--duration 61")}) {
    const std::string refused = fg::testing::RunCommand(cli + " plan --local --json " + bad + " 2>/dev/null", &status);
    EXPECT_NE(status, 0) << bad;
    EXPECT_NE(refused.find(bad.substr(0, bad.find(' '))), std::string::npos) << refused;
  }
}

// Options refused before anything runs, with --json one object on stdout naming the option
// (NaN passes a plain range check), and a non-zero exit: a NaN budget, a negative wait, a
// trajectory file that cannot be written. The service refuses a configuration key it does
// not know instead of ignoring it.
TEST_F(ServiceTest, BadOptionsAreRefusedNamingThem) {
  const std::string cli = Env("FG_CLI_BINARY", FG_CLI_BINARY);
  // An option no executable has, or a value outside its range: a usage error, exit status 2
  // (CLI11's own codes, 105 and 109, before).
  for (const std::string& command :
       {cli + " plan --no-such-option", cli + " plan --attractors 0", ServiceBinary() + " --no-such-option",
        Env("FG_ROBOT_SIM_BINARY", FG_ROBOT_SIM_BINARY) + " --rate-hz 0"}) {
    int exit_status = 0;
    fg::testing::RunCommand(command + " 2>/dev/null", &exit_status);
    EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 2) << command << ": " << exit_status;
  }
  // Runs `command`: it must fail (a non-zero exit) answering one JSON object of `status` whose
  // message mentions `mentions`; the object is returned for more checks.
  auto answers = [](const std::string& command, const std::string& status, const std::string& mentions) {
    int exit_status = 0;
    const std::string out = fg::testing::RunCommand(command, &exit_status);
    const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << command << ": " << out;
    if (j.is_discarded()) return j;
    EXPECT_NE(exit_status, 0) << command;
    EXPECT_EQ(j.value("status", ""), status) << command << ": " << out;
    EXPECT_NE(j.value("message", "").find(mentions), std::string::npos) << command << ": " << out;
    return j;
  };
  for (const auto& [args, named] : {std::pair{std::string("plan --time-budget nan --goal fixed --json"), std::string("--time-budget")},
                                    std::pair{std::string("plan --wait -1 --json"), std::string("--wait")},
                                    std::pair{std::string("plan --tolerance nan --local --json"), std::string("--tolerance")},
                                    std::pair{std::string("plan --tolerance 0 --local --json"), std::string("0 is not allowed")},
                                    std::pair{std::string("plan --local --goal fixed --max-iterations 1 --trajectory-csv "
                                                          "/nonexistent/dir/q.csv --json"),
                                              std::string("/nonexistent/dir/q.csv")}}) {
    answers(cli + " " + args + " 2>/dev/null", "invalid_options", named);
  }
  // Weights the planner cannot use are refused naming why: one that would do nothing (target,
  // with the task map as the goal), one that overflows the costs.
  answers(cli + " plan --local --json --weight target=1000 2>/dev/null", "invalid_options", "would do nothing");
  answers(cli + " plan --local --json --goal fixed --weight collision=1e308 2>/dev/null", "invalid_options",
          "it must be in [0, 1e6]");
  // A first word that is no subcommand is named.
  answers(cli + " frobnicate --json 2>/dev/null", "invalid_options", "unknown subcommand 'frobnicate'");
  // And an option before any subcommand (CLI11 said only "A subcommand is required").
  answers(cli + " --frobnicate --json 2>/dev/null", "invalid_options", "unknown option '--frobnicate' before the subcommand");
  // Ctrl-C while waiting for a service ends the wait, not the process: one JSON object saying so.
  answers("(" + cli + " plan --json --wait 20 --domain " + std::to_string(DomainFor(13)) +
              " 2>/dev/null & p=$!; sleep 3; kill -INT $p; wait $p)",
          "cancelled", "interrupted (Ctrl-C) while waiting");
  // Two Ctrl-C at once: still exactly one JSON object (the command's answer, or the line the
  // second one quits with), never none and never two.
  {
    int exit_status = 0;
    const std::string out = fg::testing::RunCommand(
        "(" + cli + " plan --json --wait 20 --domain " + std::to_string(DomainFor(13)) +
            " 2>/dev/null & p=$!; sleep 3; kill -INT $p; kill -INT $p; wait $p)",
        &exit_status);
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
    const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << out;
    EXPECT_EQ(j.value("status", ""), "cancelled") << out;
    EXPECT_NE(exit_status, 0) << out;
  }
  // Ctrl-C during a plan in this process stops it at its next iteration (it is under way once
  // the progress bar shows) and the command answers; it killed the CLI.
  {
    const std::filesystem::path err = std::filesystem::temp_directory_path() /
                                      ("fg_interrupt_" + std::to_string(getpid()) + ".err");
    int exit_status = 0;
    const std::string out = fg::testing::RunCommand(
        "(" + cli + " plan --local --goal fixed 2>" + err.string() +
            " & p=$!; for i in $(seq 1000); do grep -q iteration " + err.string() +
            " && break; sleep 0.01; done; kill -INT $p; wait $p)",
        &exit_status);
    EXPECT_NE(out.find("by local: cancelled"), std::string::npos) << out;
    EXPECT_NE(exit_status, 0) << out;
    std::ifstream in(err);
    const std::string stderr_text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(stderr_text.find("interrupted, stopping the plan"), std::string::npos) << stderr_text;
    std::filesystem::remove(err);
  }
  // So does Ctrl-C during `taskmap build` (once it samples): nothing is stored, it answers.
  {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("fg_interrupted_maps_" + std::to_string(getpid()));
    const std::filesystem::path err = dir.string() + ".err";
    int exit_status = 0;
    fg::testing::RunCommand("(" + cli + " taskmap build --object basket --dir " + dir.string() + " 2>" + err.string() +
                                " & p=$!; for i in $(seq 1000); do grep -q sampling " + err.string() +
                                " && break; sleep 0.01; done; kill -INT $p; wait $p)",
                            &exit_status);
    EXPECT_NE(exit_status, 0);
    std::ifstream in(err);
    const std::string stderr_text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(stderr_text.find("interrupted (Ctrl-C) while building the task map of model:basket"), std::string::npos)
        << stderr_text;
    EXPECT_TRUE(!std::filesystem::exists(dir) || std::filesystem::is_empty(dir)) << "a map was stored";
    std::filesystem::remove_all(dir);
    std::filesystem::remove(err);
  }
  // A model object's map that was not built yet: not found, and how to build it.
  answers(cli + " taskmap show --object mug --hand arm7 --json --dir " +
              (std::filesystem::temp_directory_path() / ("fg_no_maps_" + std::to_string(getpid()))).string(),
          "not_found", "(build it with `fluentgrasp taskmap build --object mug --hand arm7 --dir ");
  // A map built with other options than the service's is stored, and said not to be one the
  // service plans with (it builds its own in its place).
  {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("fg_small_maps_" + std::to_string(getpid()));
    int exit_status = 0;
    const std::string out = fg::testing::RunCommand(
        cli + " taskmap build --object box --hand arm7 --samples 50 --json --dir " + dir.string() + " 2>/dev/null", &exit_status);
    const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << out;
    EXPECT_EQ(j.value("status", ""), "success") << out;
    EXPECT_FALSE(j.value("service_uses", true)) << out;
    EXPECT_NE(j.value("service_note", "").find("built with 50 samples"), std::string::npos) << out;
    std::filesystem::remove_all(dir);
  }
  // Text that is not UTF-8 in an option's value is still one JSON object (it was an abort).
  answers(cli + " plan --json --optimizer \"$(printf '\\377')\" 2>/dev/null", "invalid_options", "--optimizer");
  // A plan that fails (no service on this domain) keeps the keys of its JSON and leaves a file
  // already at the --trajectory-csv path as it was.
  {
    const std::filesystem::path kept = std::filesystem::temp_directory_path() /
                                       ("fg_kept_" + std::to_string(getpid()) + ".csv");
    { std::ofstream(kept) << "precious\n"; }
    const nlohmann::json j = answers(cli + " plan --json --wait 0.3 --domain " + std::to_string(DomainFor(13)) +
                                         " --trajectory-csv " + kept.string() + " 2>/dev/null",
                                     "no_service", "no fluentgrasp-service answered");
    for (const char* key : {"status", "message", "iterations", "plan_time_ms", "min_clearance_m", "costs", "cluster",
                            "grasp_quality"}) {
      EXPECT_TRUE(j.contains(key)) << key << " missing: " << j.dump();
    }
    std::ifstream in(kept);
    std::string line;
    EXPECT_TRUE(std::getline(in, line) && line == "precious") << "the file was changed or removed";
    std::filesystem::remove(kept);
    answers(cli + " status --json --wait 0.3 --domain " + std::to_string(DomainFor(13)) + " 2>/dev/null", "no_service",
            "no fluentgrasp-service");
  }
  const std::filesystem::path config = std::filesystem::temp_directory_path() /
                                       ("fg_bad_config_" + std::to_string(getpid()) + ".toml");
  {
    std::ofstream f(config);
    f << "workers = 1\nfrobnicate = 3\n";
  }
  int status = 0;
  const std::string out = fg::testing::RunCommand(
      ServiceBinary() + " --config " + config.string() + " --domain " + std::to_string(DomainFor(11)) + " 2>&1", &status);
  std::filesystem::remove(config);
  EXPECT_NE(status, 0) << out;
  EXPECT_NE(out.find("frobnicate"), std::string::npos) << out;
  {
    // The shipped configuration, the service started elsewhere (as a system unit is): its
    // relative paths are the file's directory's (the profile was "File does not exist").
    const std::string shipped = std::string(FG_DEPLOY_DIR) + "/fluentgrasp-service.toml";
    const std::filesystem::path log = std::filesystem::temp_directory_path() / ("fg_config_" + std::to_string(getpid()) + ".log");
    const std::string started = fg::testing::RunCommand(
        "cd / && (" + ServiceBinary() + " --config " + shipped + " --domain " + std::to_string(DomainFor(11)) +
            " --preload paper-basket/near --taskmap-dir " +
            (std::filesystem::temp_directory_path() / ("fg_config_maps_" + std::to_string(getpid()))).string() + " > " +
            log.string() + " 2>&1 & p=$!; for i in $(seq 300); do grep -q 'workers, queue' " + log.string() +
            " && break; kill -0 $p 2>/dev/null || break; sleep 0.05; done; kill -INT $p; wait $p; cat " + log.string() + ")",
        &status);
    std::filesystem::remove(log);
    EXPECT_NE(started.find("workers, queue"), std::string::npos) << started;
    EXPECT_EQ(started.find("does not exist"), std::string::npos) << started;
    std::filesystem::remove_all(std::filesystem::temp_directory_path() / ("fg_config_maps_" + std::to_string(getpid())));
  }
  // A FIFO given as a file (its reader waited for a writer, and the first SIGTERM did not end
  // the wait): every executable refuses it at once, naming it.
  {
    const std::string fifo = (std::filesystem::temp_directory_path() / ("fg_fifo_" + std::to_string(getpid()))).string();
    std::filesystem::remove(fifo);
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    const std::string domain = " --domain " + std::to_string(DomainFor(11));
    for (const std::string& command :
         {ServiceBinary() + domain + " --config " + fifo, ServiceBinary() + domain + " --profile " + fifo,
          ServiceBinary() + domain + " --robot " + fifo,
          Env("FG_ROBOT_SIM_BINARY", FG_ROBOT_SIM_BINARY) + domain + " --profile " + fifo,
          cli + " plan --json --wait 0.2" + domain + " --profile " + fifo, cli + " models --json --urdf " + fifo,
          cli + " plan --local --json --robot " + fifo + " --cloud " + fifo + " --hint 0,0,0"}) {
      const std::string refused = fg::testing::RunCommand("timeout -k 2 20 " + command + " 2>&1", &status);
      EXPECT_NE(status, 0) << command << ": " << refused;
      EXPECT_NE(WEXITSTATUS(status), 124) << command << ": it waited on the FIFO";
      EXPECT_NE(refused.find("not a regular file"), std::string::npos) << command << ": " << refused;
    }
    std::filesystem::remove(fifo);
  }
  // $FG_DOMAIN_ID is every executable's --domain default: a value that is not a domain id is
  // refused naming the variable (it was read as domain 0), and --help still answers.
  for (const std::string& command : {ServiceBinary(), cli + " status --json"}) {
    const std::string bad = "FG_DOMAIN_ID=12x " + command;
    const std::string refused = fg::testing::RunCommand(bad + " 2>&1", &status);
    EXPECT_NE(status, 0) << bad << ": " << refused;
    EXPECT_NE(refused.find("FG_DOMAIN_ID='12x'"), std::string::npos) << bad << ": " << refused;
    fg::testing::RunCommand(bad + " --help >/dev/null 2>&1", &status);
    EXPECT_EQ(WEXITSTATUS(status), 0) << bad << " --help";
  }
}

// A client cancels its requests: the running one answers "cancelled" with the best motion so
// far, well before its budget; the queued one is answered without planning and frees its place
// in the queue; the service goes on serving; a request that is not pending cannot be cancelled.
TEST_F(ServiceTest, ClientCancelsItsRequests) {
  const int domain = DomainFor(12);
  ServiceProcess service(domain, 1, 1);  // one worker and one place: the second request waits
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "cancel-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  auto long_request = [](const std::string& id) { return UnendingRequest(id, 60.0); };  // until cancelled
  const auto sent = std::chrono::steady_clock::now();
  auto running = client.Plan(long_request("running"), seconds(90));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // taken by the worker
  auto queued = client.Plan(long_request("queued"), seconds(90));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_TRUE(client.Cancel("queued"));
  const ClientPlanReply q = queued.get();
  EXPECT_EQ(q.status, ReplyStatus::kCancelled) << q.status_name << ": " << q.message;
  EXPECT_NE(q.message.find("before planning began"), std::string::npos) << q.message;
  EXPECT_EQ(q.q_trajectory.cols(), 0);
  // The cancelled request's place in the queue is free again: the next one is taken, not "busy".
  auto next = client.Plan(QuickRequest("next"), seconds(90));
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_TRUE(client.Cancel("running"));
  const ClientPlanReply r = running.get();
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  std::printf("[ cancel ] running request answered after %.2f s, %d iterations: %s\n", elapsed_s,
              r.iterations, r.message.c_str());
  EXPECT_EQ(r.status, ReplyStatus::kCancelled) << r.status_name << ": " << r.message;
  EXPECT_NE(r.message.find("cancelled by the client"), std::string::npos) << r.message;
  EXPECT_GT(r.q_trajectory.cols(), 0) << "the best so far";
  EXPECT_LT(elapsed_s, 10.0);
  EXPECT_FALSE(client.Cancel("running")) << "resolved already";
  EXPECT_FALSE(client.Cancel("never-sent"));
  const ClientPlanReply n = next.get();
  EXPECT_TRUE(Planned(n.status)) << n.status_name << ": " << n.message;
}

// A request waits for its object's task map while it is wanted and in time: one out of time and
// one cancelled while the map is being built are answered then, not when the build ends, and
// the build goes on: a later request plans with it, and it is in the store.
TEST_F(ServiceTest, RequestsStopWaitingForATaskMapBeingBuilt) {
  const int domain = DomainFor(7);
  const std::filesystem::path store = std::filesystem::temp_directory_path() /
                                      ("fg_build_wait_maps_" + std::to_string(getpid()));
  std::filesystem::remove_all(store);
  fg::testing::ChildProcess service({ServiceBinary(), "--domain", std::to_string(domain), "--workers", "2", "--queue",
                                     "4", "--taskmap-dir", store.string()});
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "build-wait-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  auto map_request = [](const std::string& id, double budget_s) {
    ClientPlanRequest r = QuickRequest(id);
    r.options.goal = "taskmap";
    r.options.max_iterations = 100;
    r.options.time_budget_s = budget_s;
    return r;
  };
  const auto sent = Clock::now();
  auto late = client.Plan(map_request("late", 0.5), seconds(90));
  auto dropped = client.Plan(map_request("dropped", 60.0), seconds(90));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(client.Cancel("dropped"));
  const ClientPlanReply d = dropped.get();
  const double dropped_s = Ms(Clock::now() - sent) / 1000.0;
  const ClientPlanReply l = late.get();
  const double late_s = Ms(Clock::now() - sent) / 1000.0;
  const ClientPlanReply p = client.Plan(map_request("patient", 60.0), seconds(90)).get();
  const double patient_s = Ms(Clock::now() - sent) / 1000.0;
  std::printf("[ build ] cancelled answered at %.2f s, out of time at %.2f s, the next plan at %.2f s: %s\n",
              dropped_s, late_s, patient_s, p.message.c_str());
  EXPECT_EQ(d.status, ReplyStatus::kCancelled) << d.status_name << ": " << d.message;
  EXPECT_NE(d.message.find("cancelled by the client while the task map of model:basket was being built"),
            std::string::npos) << d.message;
  EXPECT_LT(dropped_s, 0.3 + 1.5);
  EXPECT_EQ(l.status, ReplyStatus::kTimeout) << l.status_name << ": " << l.message;
  EXPECT_NE(l.message.find("ran out while the task map of model:basket was being built"), std::string::npos)
      << l.message;
  EXPECT_LT(late_s, 0.5 + 1.5);
  EXPECT_EQ(l.q_trajectory.cols(), 0);
  // The build went on for the request that has the time: it plans with the map.
  EXPECT_TRUE(Planned(p.status)) << p.status_name << ": " << p.message;
  EXPECT_TRUE(p.grasp.used_task_map);
  EXPECT_GT(patient_s, late_s);
  EXPECT_TRUE(std::filesystem::exists(store) && !std::filesystem::is_empty(store)) << "the map was not stored";
  std::filesystem::remove_all(store);
}

// Rejections to a requester whose reply reader is not matched (a bare request writer) wait for
// it off the DDS listener: they held it a second each, and with it every other client's
// requests and cancels.
TEST_F(ServiceTest, RejectionsToARequesterWithoutAReplyReaderHoldNoOneUp) {
  namespace dds = eprosima::fastdds::dds;
  const int domain = DomainFor(8);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "prompt-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  // A participant with a request writer and no reply reader; three requests without an id.
  fg::idl::Participant bare = fg::idl::CreateParticipant(domain, LocalhostProfile(), "", "bare-writer");
  const fg::idl::PlanTopics topics = fg::idl::CreatePlanTopics(bare.participant);
  dds::DataWriter* writer = bare.publisher->create_datawriter(
      topics.request, fg::idl::RequestWriterQos(bare.publisher->get_default_datawriter_qos()));
  ASSERT_NE(writer, nullptr);
  for (int i = 0; i < 50; ++i) {
    dds::PublicationMatchedStatus matched;
    writer->get_publication_matched_status(matched);
    if (matched.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (int i = 0; i < 3; ++i) {
    fg::idl::PlanRequest bad;  // no request id: malformed, rejected by the listener
    writer->write(&bad);
  }
  // A rejection of this client's own (a malformed request) right behind them: answered at once.
  ClientPlanRequest malformed = QuickRequest("prompt");
  malformed.target_values = Eigen::VectorXd::Zero(2);
  malformed.target_components = {"hand_position.x"};
  const auto sent = Clock::now();
  const ClientPlanReply r = client.Plan(malformed, seconds(30)).get();
  const double waited_ms = Ms(Clock::now() - sent);
  std::printf("[ listener ] a rejection behind three to a requester without a reply reader: %.0f ms\n", waited_ms);
  EXPECT_EQ(r.status, ReplyStatus::kMalformedRequest) << r.status_name << ": " << r.message;
  EXPECT_LT(waited_ms, 900.0);
  // The bare requester's reply reader comes 1.5 s after its requests (its discovery slow): the
  // three rejections reach it (they were written unmatched after a second, and lost).
  std::this_thread::sleep_until(sent + std::chrono::milliseconds(1500));
  dds::DataReader* replies = bare.subscriber->create_datareader(
      topics.reply, fg::idl::ReplyReaderQos(bare.subscriber->get_default_datareader_qos(), 1.0));
  ASSERT_NE(replies, nullptr);
  int rejections = 0;
  for (const auto until = Clock::now() + seconds(10); rejections < 3 && Clock::now() < until;) {
    fg::idl::PlanReply reply;
    dds::SampleInfo info;
    if (replies->take_next_sample(&reply, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      rejections += info.valid_data && reply.code() == fg::idl::STATUS_MALFORMED_REQUEST;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  EXPECT_EQ(rejections, 3) << "rejections lost to a reply reader that came late";
  bare.participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(bare.participant);
}

// A cancel that overtakes its request (written first here; with a large cloud the request's
// fragments come after a small cancel) is kept until the request comes, which is answered
// cancelled; a cancel naming a request that was answered already is not kept for the next.
TEST_F(ServiceTest, ACancelThatComesBeforeItsRequestCancelsIt) {
  namespace dds = eprosima::fastdds::dds;
  const int domain = DomainFor(17);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  fg::idl::Participant raw = fg::idl::CreateParticipant(domain, LocalhostProfile(), "", "raw-requester");
  const fg::idl::PlanTopics topics = fg::idl::CreatePlanTopics(raw.participant);
  dds::DataWriter* requests = raw.publisher->create_datawriter(
      topics.request, fg::idl::RequestWriterQos(raw.publisher->get_default_datawriter_qos()));
  dds::DataWriter* cancels = raw.publisher->create_datawriter(
      topics.cancel, fg::idl::RequestWriterQos(raw.publisher->get_default_datawriter_qos()));
  dds::DataReader* replies = raw.subscriber->create_datareader(
      topics.reply, fg::idl::ReplyReaderQos(raw.subscriber->get_default_datareader_qos(), 1.0));
  ASSERT_TRUE(requests != nullptr && cancels != nullptr && replies != nullptr);
  for (int i = 0; i < 100; ++i) {
    dds::PublicationMatchedStatus a, b;
    dds::SubscriptionMatchedStatus c;
    requests->get_publication_matched_status(a);
    cancels->get_publication_matched_status(b);
    replies->get_subscription_matched_status(c);
    if (a.current_count > 0 && b.current_count > 0 && c.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the service's reply writer too
  auto request = [](const std::string& id) {
    fg::idl::PlanRequest r;
    r.request_id(id);
    r.scene().scenario("paper-basket");
    r.scene().placement("near");
    r.options().max_iterations(3);
    r.options().goal("fixed");
    r.options().time_budget_s(60.0);
    return r;
  };
  auto reply_to = [&](const std::string& id) {
    const Clock::time_point until = Clock::now() + seconds(30);
    while (Clock::now() < until) {
      fg::idl::PlanReply r;
      dds::SampleInfo info;
      if (replies->take_next_sample(&r, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && r.request_id() == id) return r;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    return fg::idl::PlanReply();
  };
  // Each written, then a moment for the service to take it.
  auto cancel = [&](const std::string& id, int64_t sequence) {
    fg::idl::PlanCancel c;
    c.request_id(id);
    c.request_sequence(sequence);
    EXPECT_TRUE(cancels->write(&c));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  };
  auto plan = [&](const std::string& id) {
    fg::idl::PlanRequest r = request(id);
    EXPECT_TRUE(requests->write(&r));
    return reply_to(id);
  };
  // The cancel of the writer's first request (sequence number 1), then the request.
  cancel("first", 1);
  const fg::idl::PlanReply r1 = plan("first");
  EXPECT_EQ(r1.code(), fg::idl::STATUS_CANCELLED) << r1.message();
  EXPECT_NE(r1.message().find("before the request arrived"), std::string::npos) << r1.message();
  // Planned and answered, then a cancel of it comes (too late): the next request of the id plans.
  const fg::idl::PlanReply r2 = plan("second");
  EXPECT_NE(r2.code(), fg::idl::STATUS_CANCELLED) << r2.message();
  cancel("second", 2);
  const fg::idl::PlanReply r3 = plan("second");
  EXPECT_NE(r3.code(), fg::idl::STATUS_CANCELLED) << r3.message();
  EXPECT_GT(r3.iterations(), 0) << r3.message();
  // A long request under way (the writer's 4th), and the cancel of its resend (the 5th) before
  // the resend: the resend is cancelled as it comes, not the one under way again.
  fg::idl::PlanRequest slow = request("long");
  slow.options().max_iterations(100000);
  slow.options().duration_s(30.0);
  slow.options().tolerance(1e-12);
  slow.options().absolute_tolerance(1e-12);
  slow.options().time_budget_s(30.0);
  ASSERT_TRUE(requests->write(&slow));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  cancel("long", 5);
  ASSERT_TRUE(requests->write(&slow));
  const fg::idl::PlanReply r4 = reply_to("long");
  EXPECT_EQ(r4.code(), fg::idl::STATUS_CANCELLED) << r4.message();
  EXPECT_NE(r4.message().find("before the request arrived"), std::string::npos) << r4.message();
  raw.participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(raw.participant);
}

// A service whose liveliness lease is longer than the client's readers request is never
// matched (DDS finds the QoS incompatible): the client says so instead of "no service".
TEST_F(ServiceTest, AServiceWithALongerLeaseIsNamedNotMissing) {
  const int domain = DomainFor(18);
  ServiceProcess service(domain, 1, 4, {"--lease", "3", "--heartbeat", "0.5"});
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "short-lease-client"));
  EXPECT_FALSE(client.WaitForService(seconds(4)));
  const ClientPlanReply r = client.Plan(QuickRequest("unmatched"), seconds(5)).get();
  EXPECT_EQ(r.status, ReplyStatus::kNoService) << r.status_name << ": " << r.message;
  EXPECT_NE(r.message.find("offers a liveliness lease longer than this client's 1 s"), std::string::npos) << r.message;
  EXPECT_GE(client.stats().incompatible_services, 1u);
  // A client that requests the longer lease plans with it.
  ClientOptions patient = OptionsFor(domain, "long-lease-client");
  patient.liveliness_lease_s = 3.0;
  patient.service_silence_s = 3.0;
  PlanningClient other(patient);
  ASSERT_TRUE(other.WaitForService(seconds(30)));
  const ClientPlanReply ok = other.Plan(QuickRequest("matched"), seconds(60)).get();
  EXPECT_TRUE(Planned(ok.status)) << ok.status_name << ": " << ok.message;
  EXPECT_TRUE(other.stats().incompatible_why.empty()) << other.stats().incompatible_why;
}

// A reply that comes after its request timed out at the client is dropped, not taken for the
// reply of a newer request sent under the same id (it resolved that one as a protocol error);
// a timeout of milliseconds::max() is no timeout (it overflowed into an immediate one).
TEST_F(ServiceTest, LateReplyIsNotTheNextRequestsOfItsId) {
  const int domain = DomainFor(14);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "late-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  ClientPlanRequest slow = QuickRequest("same-id");
  slow.options.max_iterations = 20;
  slow.options.duration_s = 10.0;  // 1000 steps: most of a second per plan
  const ClientPlanReply gone = client.Plan(slow, std::chrono::milliseconds(50)).get();
  EXPECT_EQ(gone.status, ReplyStatus::kReplyTimeout) << gone.status_name << ": " << gone.message;
  const ClientPlanReply again = client.Plan(slow, std::chrono::milliseconds::max()).get();
  EXPECT_TRUE(Planned(again.status)) << again.status_name << ": " << again.message;
  EXPECT_EQ(again.request_id, "same-id");
  EXPECT_GE(client.stats().unmatched_replies, 1u) << "the first request's late reply";
}

// A request the client gives up on (its timeout) is cancelled at the service: a one-worker
// service is free for the next request at once, not after the first one's 30 s budget.
TEST_F(ServiceTest, ARequestTimedOutAtTheClientIsCancelledAtTheService) {
  const int domain = DomainFor(16);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "give-up-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  const ClientPlanRequest r = UnendingRequest("given-up", 30.0);
  const ClientPlanReply gone = client.Plan(r, std::chrono::milliseconds(500)).get();
  EXPECT_EQ(gone.status, ReplyStatus::kReplyTimeout) << gone.status_name << ": " << gone.message;
  EXPECT_NE(gone.message.find("cancelled at the service"), std::string::npos) << gone.message;
  const ClientPlanReply next = client.Plan(QuickRequest("next"), seconds(20)).get();
  std::printf("[ timing ] the next request after a given-up one: %s in %.0f ms\n", next.status_name.c_str(),
              next.round_trip_ms);
  EXPECT_TRUE(Planned(next.status)) << next.status_name << ": " << next.message;
  EXPECT_LT(next.round_trip_ms, 10e3) << "the worker was still planning the request given up";
}

TEST_F(ServiceTest, TimeBudgetHonoured) {
  const int domain = DomainFor(6);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "budget-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  const ClientPlanRequest r = UnendingRequest("budget", 0.8);  // its optimization outlasts the budget
  const ClientPlanReply reply = client.Plan(r, seconds(30)).get();
  double total_ms = -1.0;
  for (const StageTime& t : reply.timings_ms) {
    if (t.stage == "total") total_ms = t.ms;
  }
  std::printf(
      "[ timing ] budget 800 ms: %d iterations, service total %.0f ms, round trip %.0f ms\n",
      reply.iterations, total_ms, reply.round_trip_ms);
  EXPECT_EQ(reply.status, ReplyStatus::kTimeout) << reply.status_name << ": " << reply.message;
  EXPECT_GT(reply.iterations, 0);
  EXPECT_GT(reply.q_trajectory.cols(), 0) << "the best so far";
  // The deadline is checked once per iteration (one rollout and gradient, under 100 ms here).
  EXPECT_GT(total_ms, 700.0);
  EXPECT_LT(total_ms, 800.0 + 400.0);
}

// A full queue answers "busy" at once, the rest are planned.
TEST_F(ServiceTest, FullQueueAnswersBusy) {
  const int domain = DomainFor(4);
  ServiceProcess service(domain, 1, 1);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "busy-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  std::vector<std::future<ClientPlanReply>> futures;
  // The first one running (its first progress seen), then five at once: one fits the queue.
  std::atomic<bool> running{false};
  ClientPlanRequest first = QuickRequest("q0");
  first.options.max_iterations = 60;
  futures.push_back(client.Plan(first, seconds(120), [&](const PlanProgress&) { running = true; }));
  for (int i = 0; i < 1000 && !running; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(running) << "the first request did not start";
  for (int i = 1; i < 6; ++i) {
    ClientPlanRequest r = QuickRequest("q" + std::to_string(i));
    r.options.max_iterations = 20;
    futures.push_back(client.Plan(r, seconds(120)));
  }
  int busy = 0, planned = 0;
  for (auto& f : futures) {
    const ClientPlanReply reply = f.get();
    if (reply.status == ReplyStatus::kBusy) {
      ++busy;
      EXPECT_NE(reply.message.find("queue is full"), std::string::npos) << reply.message;
      EXPECT_LT(reply.round_trip_ms, 5000.0);
    } else {
      EXPECT_TRUE(Planned(reply.status)) << reply.status_name << ": " << reply.message;
      ++planned;
    }
  }
  std::printf("[ result ] 6 requests, 1 worker, queue 1: %d planned, %d busy\n", planned, busy);
  EXPECT_GE(busy, 1);
  EXPECT_GE(planned, 2);  // the one running and the one queued
}

// SIGTERM mid-plan: the running request is answered (cancelled, best so far) and the service
// exits with 0.
TEST_F(ServiceTest, SigtermCancelsAndExitsCleanly) {
  const int domain = DomainFor(5);
  ServiceProcess service(domain, 1, 4);
  ASSERT_TRUE(service.started());
  PlanningClient client(OptionsFor(domain, "term-client"));
  ASSERT_TRUE(client.WaitForService(seconds(30)));
  ClientPlanRequest running = QuickRequest("running");
  running.options.max_iterations = 100000;
  running.options.time_budget_s = 300.0;
  std::atomic<int> iterations{0};
  auto first = client.Plan(running, seconds(60), [&](const PlanProgress&) { ++iterations; });
  auto queued = client.Plan(QuickRequest("queued"), seconds(60));
  const Clock::time_point wait_start = Clock::now();
  while (iterations.load() < 2 && Clock::now() - wait_start < seconds(60)) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  ASSERT_GE(iterations.load(), 2);
  const int status = service.Kill(SIGTERM, milliseconds(20000));
  ASSERT_TRUE(WIFEXITED(status)) << "wait status " << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const ClientPlanReply a = first.get(), b = queued.get();
  EXPECT_EQ(a.status, ReplyStatus::kCancelled) << a.status_name << ": " << a.message;
  EXPECT_GT(a.q_trajectory.cols(), 0) << "the best so far comes with the cancellation";
  EXPECT_EQ(b.status, ReplyStatus::kShuttingDown) << b.status_name << ": " << b.message;
}

}  // namespace
}  // namespace fg::client

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new fg::client::ShmCleanup);
  return RUN_ALL_TESTS();
}
