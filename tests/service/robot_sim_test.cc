// Multi-process tests of fluentgrasp-robot-sim with fluentgrasp-service, fg::client's
// RobotClient and the `fluentgrasp execute` CLI: each test starts its processes on its own DDS
// domain with the localhost-only profile (FASTRTPS_DEFAULT_PROFILES_FILE), and kills them at the
// end; the robot executes faster than real time except where the test needs it to take time.
//
// Environment: FG_TEST_DOMAIN_ID (first domain id; each test adds its index; default from the
// PID), FG_SERVICE_BINARY, FG_ROBOT_SIM_BINARY, FG_CLI_BINARY and FG_LOCALHOST_PROFILE
// override the compiled-in paths.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "child_process.h"
#include "fg/client/planning_client.h"
#include "fg/client/robot_client.h"
#include "fg/idl/wire.h"
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include "fg/models/robot_description.h"
#include "fg/planning/grasp_sampler.h"
#include "fg/planning/task_map.h"
#include "fg/planning/task_map_builder.h"

namespace fg::client {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;
using fg::testing::ChildProcess;
using fg::testing::RunCommand;

std::string Env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

int DomainFor(int test_index) {
  static const int base = [] {
    const char* v = std::getenv("FG_TEST_DOMAIN_ID");
    if (v != nullptr && *v != '\0') return std::atoi(v);
    return 15 + static_cast<int>(getpid() % 40) * 5;  // [15, 215)
  }();
  return base + test_index;
}

std::vector<std::string> ServiceArgs(int domain) {
  return {Env("FG_SERVICE_BINARY", FG_SERVICE_BINARY), "--domain", std::to_string(domain),
          "--workers", "1"};
}

std::vector<std::string> RobotArgs(int domain, const std::string& speed,
                                   const std::string& placement = "near",
                                   const std::string& scenario = "paper-basket") {
  return {Env("FG_ROBOT_SIM_BINARY", FG_ROBOT_SIM_BINARY), "--domain", std::to_string(domain),
          "--scenario", scenario, "--placement", placement, "--speed", speed, "--camera-hz", "2"};
}

RobotClientOptions RobotOptions(int domain) {
  RobotClientOptions o;
  o.domain_id = domain;
  return o;
}

ClientOptions PlanOptions(int domain) {
  ClientOptions o;
  o.domain_id = domain;
  return o;
}

// A quick plan from the robot's current state (a few iterations: a movement to execute, not
// necessarily a good one).
ClientPlanReply QuickPlanFrom(PlanningClient* planner, const RobotStateInfo& state) {
  ClientPlanRequest r;
  r.start_dof_names = state.dof_names;
  r.q_start = state.q;
  r.options.max_iterations = 3;
  r.options.time_budget_s = 60.0;
  return planner->Plan(r, seconds(90)).get();
}

// Waits for the robot and the service, then QuickPlanFrom the robot's state (an empty reply,
// its message saying which did not come, if either did not).
ClientPlanReply QuickPlanWhenReady(RobotClient* client, PlanningClient* planner) {
  ClientPlanReply none;
  if (!client->WaitForRobot(seconds(30))) {
    none.message = "no robot within 30 s";
  } else if (!planner->WaitForService(seconds(30))) {
    none.message = "no service within 30 s";
  } else {
    return QuickPlanFrom(planner, *client->LatestState());
  }
  return none;
}

// What most of these tests start with: the service and a robot-sim (`robot_args`) on a domain,
// a RobotClient and a PlanningClient there, and a quick plan from the robot's state
// (QuickPlanWhenReady: empty if either did not come).
struct ServiceAndRobot {
  ServiceAndRobot(int domain, const std::vector<std::string>& robot_args)
      : service(ServiceArgs(domain)),
        robot(robot_args, /*quiet_stdout=*/true),
        client(RobotOptions(domain)),
        planner(PlanOptions(domain)),
        plan(QuickPlanWhenReady(&client, &planner)) {}
  ChildProcess service, robot;
  RobotClient client;
  PlanningClient planner;
  ClientPlanReply plan;
};

// An order executed (its report a success or a failure of the robot's), for long (a second of
// motion at least), and answered within its own execution (not after another order's): what
// the tests of cancels check of the order after a cancelled one.
void ExpectExecutedAlone(const ExecutionResult& r, const char* otherwise) {
  ASSERT_TRUE(r.status == ExecutionStatus::kSuccess || r.status == ExecutionStatus::kFailed)
      << ToString(r.status) << ": " << r.message;
  EXPECT_EQ(r.message.find("cancelled"), std::string::npos) << r.message;
  ASSERT_GT(r.execution_time_s, 1.0) << r.message;
  EXPECT_LT(r.round_trip_ms, 1e3 * r.execution_time_s + 1500.0) << otherwise;
}

// What `fluentgrasp execute ... --json` printed: stdout, exit status and the parsed object.
struct ExecuteOutput {
  std::string out;
  int status = 0;
  nlohmann::json json;
};

// Runs it; fails the test unless it printed one JSON object with an "execution" part.
void RunExecute(const std::string& command, ExecuteOutput* run) {
  run->out = RunCommand(command, &run->status);
  ASSERT_FALSE(run->out.empty()) << command;
  run->json = nlohmann::json::parse(run->out, nullptr, false);
  ASSERT_FALSE(run->json.is_discarded()) << run->out;
  ASSERT_TRUE(run->json.contains("execution")) << run->out;
}

class RobotSimTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE", Env("FG_LOCALHOST_PROFILE", FG_LOCALHOST_PROFILE).c_str(), 1);
    // The service's task maps in a store of this run's own (built on first use), removed after.
    TaskMapDirectory() = std::filesystem::temp_directory_path() / ("fg_robot_sim_test_maps_" + std::to_string(getpid()));
    std::filesystem::remove_all(TaskMapDirectory());
    setenv("FLUENTGRASP_TASKMAP_DIR", TaskMapDirectory().c_str(), 1);
  }
  static std::filesystem::path& TaskMapDirectory() {
    static std::filesystem::path directory;
    return directory;
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(TaskMapDirectory());
    const int rc = std::system("fastdds shm clean >/dev/null 2>&1");  // fastdds-tools may be absent
    (void)rc;
  }
};

// End to end: the robot's camera cloud → the service → a plan to a grasp from the basket's task
// map → executed → the report. The basket near the robot, far in front of it and at its left
// is grasped, lifted, with no collision, by `fluentgrasp execute`; the planner's check of the
// final posture's grasp (force closure) is what the robot then grasps.
TEST_F(RobotSimTest, BasketGraspExecutedSuccessfully) {
  const int domain = DomainFor(0);
  ChildProcess service(ServiceArgs(domain));
  ASSERT_TRUE(service.started());
  for (const std::string placement : {"near", "far", "left"}) {
  SCOPED_TRACE("basket " + placement);
  ChildProcess robot(RobotArgs(domain, "0", placement), /*quiet_stdout=*/true);
  ASSERT_TRUE(robot.started());

  // The robot as a client sees it: its state and a 640 × 480 organized camera cloud.
  {
    RobotClient client(RobotOptions(domain));
    ASSERT_TRUE(client.WaitForRobot(seconds(30))) << "no robot on domain " << domain;
    ASSERT_TRUE(client.WaitForCloud(seconds(10))) << "no camera cloud";
    const std::optional<RobotStateInfo> state = client.LatestState();
    ASSERT_TRUE(state.has_value());
    EXPECT_EQ(state->robot, "humanoid");
    EXPECT_EQ(static_cast<size_t>(state->q.size()), state->dof_names.size());
    EXPECT_FALSE(state->executing);
    const std::optional<PointCloud> cloud = client.LatestCloud();
    ASSERT_TRUE(cloud.has_value());
    EXPECT_EQ(cloud->width, 640u);
    EXPECT_EQ(cloud->height, 480u);
    EXPECT_EQ(cloud->frame_id, "camera");
    ASSERT_EQ(cloud->point_step, 12u);
    ASSERT_EQ(cloud->data.size(), 640u * 480u * 12u);
    int finite = 0;
    for (size_t i = 0; i < cloud->data.size(); i += 12) {
      float p[3];
      std::memcpy(p, cloud->data.data() + i, sizeof(p));
      finite += std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
    }
    EXPECT_GT(finite, 10000) << "the head camera does not see the table and the basket";
  }

  const std::string command = Env("FG_CLI_BINARY", FG_CLI_BINARY) +
                              std::string(" execute --placement ") + placement +
                              std::string(" --use-cloud --json --wait 30 --domain ") +
                              std::to_string(domain);
  ExecuteOutput run;
  ASSERT_NO_FATAL_FAILURE(RunExecute(command, &run));
  const std::string& out = run.out;
  const nlohmann::json& j = run.json;
  const int status = run.status;
  EXPECT_EQ(j["plan"]["status"], "success") << out;
  EXPECT_GE(j["plan"]["cluster"].get<int>(), 0) << out;
  // The service perceived the camera cloud: the table top and the basket where the model has it.
  ASSERT_TRUE(j["plan"].contains("perception")) << out;
  const nlohmann::json& p = j["plan"]["perception"];
  EXPECT_EQ(p["status"], "success") << p["message"];
  EXPECT_NEAR(p["table_height_m"].get<double>(), 0.60, 0.01) << p["message"];
  EXPECT_TRUE(p["target_found"].get<bool>()) << p["message"];
  // Within 5 cm: seen from close above (near) the basket is fit as a 32 cm sphere whose centre
  // sits 3.5 cm off the box's; far it is a box 2 mm off.
  EXPECT_LT(p["target_offset_m"].get<double>(), 0.05) << p["message"];
  EXPECT_TRUE(j["plan"]["force_closure"].get<bool>()) << out;
  EXPECT_TRUE(j["plan"]["final_grasp"]["checked"].get<bool>()) << out;
  EXPECT_TRUE(j["plan"]["final_grasp"]["force_closure"].get<bool>()) << out;
  EXPECT_GT(j["cloud"]["finite_points"].get<int>(), 10000) << out;
  const nlohmann::json& e = j["execution"];
  EXPECT_EQ(e["status"], "success") << e["message"];
  EXPECT_TRUE(e["grasped"].get<bool>()) << e["message"];
  EXPECT_EQ(e["collisions"].get<int>(), 0) << e["message"];
  EXPECT_GT(e["epsilon"].get<double>(), 0.0) << e["message"];
  EXPECT_TRUE(e["force_closure"].get<bool>()) << e["message"];
  // The grasp the robot makes is the one the planner's check predicted: ε within a third
  // (measured 1 %, 3 %, 23 % off at near, far, left; the whole-body controller's null-space
  // motion during the final approach turns the palm by ~0.005 rad).
  const double predicted = -j["plan"]["final_grasp"]["quality"].get<double>();
  std::cout << "basket " << placement << ": predicted ε " << predicted << ", executed " << e["epsilon"].get<double>() << "\n";
  EXPECT_NEAR(e["epsilon"].get<double>(), predicted, predicted / 3.0) << e["message"];
  EXPECT_GT(e["min_clearance_m"].get<double>(), 0.0) << e["message"];
  EXPECT_GT(e["execution_time_s"].get<double>(), 3.0) << "the 3 s reach, the approach, the grasp and the lift";
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_TRUE(robot.running()) << "the robot-sim died";
  }
}

// Two robots on one domain: a client hears the first whose state arrives and its orders reach
// that one alone (they went to both, and the first report, perhaps the other's rejection, won).
TEST_F(RobotSimTest, TwoRobotsOnADomainEachOrderReachesOne) {
  const int domain = DomainFor(4);
  ChildProcess service(ServiceArgs(domain));
  std::vector<std::string> once = RobotArgs(domain, "0");
  once.insert(once.end(), {"--exit-after", "1"});
  ChildProcess first(once, /*quiet_stdout=*/true), second(once, /*quiet_stdout=*/true);
  RobotClient client(RobotOptions(domain));
  PlanningClient planner(PlanOptions(domain));
  ASSERT_TRUE(client.WaitForRobot(seconds(30)));
  ASSERT_TRUE(planner.WaitForService(seconds(30)));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // both robots heard by now
  const RobotStateInfo state = *client.LatestState();
  EXPECT_EQ(state.address.rfind("guid:", 0), 0u) << state.address;
  const ClientPlanReply plan = QuickPlanFrom(&planner, state);
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;
  const ExecutionResult r = client.Execute(OrderFromPlan(plan), seconds(60)).get();
  std::printf("[ two robots ] %s: %s\n", ToString(r.status), r.message.c_str());
  EXPECT_TRUE(r.status == ExecutionStatus::kSuccess || r.status == ExecutionStatus::kFailed)
      << ToString(r.status) << ": " << r.message;
  EXPECT_EQ(r.message.find("not this robot"), std::string::npos) << r.message;
  // The robot that executed exits after its one report; the other heard no order for it.
  for (int i = 0; i < 1000 && first.Poll() && second.Poll(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_NE(first.Poll(), second.Poll()) << "exactly one robot executed the order";
}

// A client bound to a kind of robot (RobotClientOptions::robot, as `execute --scenario` binds)
// takes only a robot of that name: with a humanoid and an arm7 on one domain `execute
// --scenario arm7-mug` took whichever it heard first and failed on the humanoid.
TEST_F(RobotSimTest, AClientOfOneKindOfRobotBindsOnlyToThatKind) {
  const int domain = DomainFor(6);
  ChildProcess humanoid(RobotArgs(domain, "0"), /*quiet_stdout=*/true);
  ChildProcess arm(RobotArgs(domain, "0", "near", "arm7-mug"), /*quiet_stdout=*/true);
  for (const std::string kind : {"arm7", "humanoid"}) {
    RobotClientOptions options = RobotOptions(domain);
    options.robot = kind;
    RobotClient client(options);
    ASSERT_TRUE(client.WaitForRobot(seconds(30))) << kind;
    for (int i = 0; i < 10; ++i) {  // and stays bound to it
      EXPECT_EQ(client.LatestState()->robot, kind);
      std::this_thread::sleep_for(milliseconds(50));
    }
    // It still lists both robots of the domain (RobotClient::Robots()), once it has discovered
    // the other (a new participant may take a moment).
    std::multiset<std::string> names;
    for (int i = 0; i < 200 && names.size() < 2; ++i) {
      if (i > 0) std::this_thread::sleep_for(milliseconds(50));
      names.clear();
      for (const RobotStateInfo& r : client.Robots()) names.insert(r.robot);
    }
    EXPECT_EQ(names, (std::multiset<std::string>{"arm7", "humanoid"})) << kind;
  }
  // So does `fluentgrasp status` (it showed one of them, either).
  int status = 0;
  const std::string out = RunCommand(Env("FG_CLI_BINARY", FG_CLI_BINARY) + " status --json --wait 1 --domain " +
                                         std::to_string(domain) + " 2>/dev/null",
                                     &status);
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  std::multiset<std::string> listed;
  for (const auto& r : j["robots"]) listed.insert(r["name"].get<std::string>());
  EXPECT_EQ(listed, (std::multiset<std::string>{"arm7", "humanoid"})) << out;
}

// A robot that executes slowly (--speed 0.01: a control step a second) with a slow state rate
// is not taken for lost while it executes: it was reported lost a second into the order (its
// state silent while a step waited), and at once when the order went out 2 s after its last
// state. Orders beyond its queue are refused at once. Killed, it is reported lost as before.
TEST_F(RobotSimTest, ASlowRobotIsNotLostWhileItExecutes) {
  const int domain = DomainFor(7);
  std::vector<std::string> args = RobotArgs(domain, "0.01");
  args.insert(args.end(), {"--rate-hz", "0.5"});
  ServiceAndRobot sr(domain, args);
  ChildProcess& robot = sr.robot;
  RobotClient& client = sr.client;
  const ClientPlanReply& plan = sr.plan;
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;
  std::future<ExecutionResult> future = client.Execute(plan, seconds(120));
  ASSERT_EQ(future.wait_for(seconds(3)), std::future_status::timeout)
      << "resolved while the robot executes: " << future.get().message;
  // 17 more orders: 16 are queued behind it, the last is refused at once (it was refused only
  // when the execution under way ended, minutes later here).
  std::vector<std::future<ExecutionResult>> more;
  for (int i = 0; i < 17; ++i) more.push_back(client.Execute(plan, seconds(120)));
  std::this_thread::sleep_for(seconds(2));
  int refused = 0;
  for (auto& f : more) {
    if (f.wait_for(milliseconds(0)) != std::future_status::ready) continue;
    const ExecutionResult r = f.get();
    EXPECT_EQ(r.status, ExecutionStatus::kFailed) << r.message;
    EXPECT_NE(r.message.find("the robot is busy"), std::string::npos) << r.message;
    ++refused;
  }
  EXPECT_EQ(refused, 1);
  robot.Kill(SIGKILL);
  ASSERT_EQ(future.wait_for(seconds(5)), std::future_status::ready);
  EXPECT_EQ(future.get().status, ExecutionStatus::kRobotLost);
}

// An order that timed out at the client is cancelled at the robot, which stops it; sent again
// under the same id, the second order resolves with its own report, not with the first's
// ("cancelled by the client"; reports are matched by the order's sample, not by the id alone).
// The robot runs in real time: had the first run on, the second would have waited its 3 s.
TEST_F(RobotSimTest, AReportIsOfItsOwnOrderNotOfAnEarlierOneOfTheSameId) {
  const int domain = DomainFor(10);
  ServiceAndRobot sr(domain, RobotArgs(domain, "1"));
  RobotClient& client = sr.client;
  const ClientPlanReply& plan = sr.plan;
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;
  ExecuteOrder order = OrderFromPlan(plan);
  order.request_id = "again";
  const ExecutionResult first = client.Execute(order, milliseconds(200)).get();
  ASSERT_EQ(first.status, ExecutionStatus::kReportTimeout) << first.message;
  EXPECT_NE(first.message.find("cancelled at the robot"), std::string::npos) << first.message;
  const ExecutionResult second = client.Execute(order, seconds(60)).get();
  std::printf("[ again ] %s after %.0f ms, the execution %.2f s: %s\n", ToString(second.status),
              second.round_trip_ms, second.execution_time_s, second.message.c_str());
  EXPECT_EQ(second.request_id, "again");
  // (Resolved by the first order's report, it would say "cancelled".)
  ExpectExecutedAlone(second, "the first order ran on after its client gave up");
}

// An order that times out while queued behind another is not started: the next order after
// the first comes right after it, not after the timed-out one's execution.
TEST_F(RobotSimTest, AnOrderTimedOutInTheQueueIsNotExecuted) {
  const int domain = DomainFor(14);
  ServiceAndRobot sr(domain, RobotArgs(domain, "1"));
  RobotClient& client = sr.client;
  const ClientPlanReply& plan = sr.plan;
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;
  std::future<ExecutionResult> first = client.Execute(plan, seconds(60));
  const ExecutionResult queued = client.Execute(plan, milliseconds(300)).get();
  ASSERT_EQ(queued.status, ExecutionStatus::kReportTimeout) << queued.message;
  const ExecutionResult done = first.get();
  ASSERT_TRUE(done.status == ExecutionStatus::kSuccess || done.status == ExecutionStatus::kFailed)
      << ToString(done.status) << ": " << done.message;
  ExpectExecutedAlone(client.Execute(plan, seconds(60)).get(), "the timed-out order was executed before it");
}

// A client closed while its order runs cancels it: the robot stops (it went on executing for
// nobody). Real time, a 3 s reach.
TEST_F(RobotSimTest, TheOrderOfAClosedClientIsCancelled) {
  const int domain = DomainFor(17);
  ServiceAndRobot sr(domain, RobotArgs(domain, "1"));
  const ClientPlanReply& plan = sr.plan;
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;
  std::future<ExecutionResult> closed;
  {
    RobotClient other(RobotOptions(domain));
    ASSERT_TRUE(other.WaitForRobot(seconds(30)));
    closed = other.Execute(plan, seconds(60));
    bool executing = false;
    for (const auto until = Clock::now() + seconds(10); !executing && Clock::now() < until;) {
      std::this_thread::sleep_for(milliseconds(20));
      const std::optional<RobotStateInfo> s = sr.client.LatestState();
      executing = s.has_value() && s->executing;
    }
    ASSERT_TRUE(executing) << "the robot did not start the order";
  }
  // Resolved at the close, or by the robot's report of the cancel if it came meanwhile.
  const ExecutionResult r = closed.get();
  EXPECT_TRUE(r.status == ExecutionStatus::kClientClosed ||
              (r.status == ExecutionStatus::kFailed && r.message.rfind("cancelled by the client", 0) == 0))
      << ToString(r.status) << ": " << r.message;
  bool idle = false;
  for (const auto until = Clock::now() + seconds(2); !idle && Clock::now() < until;) {
    std::this_thread::sleep_for(milliseconds(20));
    const std::optional<RobotStateInfo> s = sr.client.LatestState();
    idle = s.has_value() && !s->executing;
  }
  EXPECT_TRUE(idle) << "the robot still executes the closed client's order";
}

// A cancel that overtakes its order (another writer's sample may come first) is kept for it:
// the order is answered "cancelled" as it comes, not executed; the next order of that writer
// is not touched by it. Raw DDS, the cancel written first (naming the writer's first sample).
TEST_F(RobotSimTest, ACancelThatComesBeforeItsOrderCancelsIt) {
  namespace dds = eprosima::fastdds::dds;
  const int domain = DomainFor(16);
  ServiceAndRobot sr(domain, RobotArgs(domain, "0"));
  const ClientPlanReply& plan = sr.plan;
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;
  const ExecuteOrder order = OrderFromPlan(plan);
  fg::idl::Participant raw = fg::idl::CreateParticipant(domain, Env("FG_LOCALHOST_PROFILE", FG_LOCALHOST_PROFILE),
                                                        "", "raw-orderer");
  const fg::idl::RobotTopics topics = fg::idl::CreateRobotTopics(raw.participant);
  dds::DataWriter* orders = raw.publisher->create_datawriter(
      topics.execute, fg::idl::ExecuteWriterQos(raw.publisher->get_default_datawriter_qos()));
  dds::DataWriter* cancels = raw.publisher->create_datawriter(
      topics.cancel, fg::idl::ExecuteWriterQos(raw.publisher->get_default_datawriter_qos()));
  dds::DataReader* reports = raw.subscriber->create_datareader(
      topics.report, fg::idl::ReportReaderQos(raw.subscriber->get_default_datareader_qos(), 1.0));
  ASSERT_TRUE(orders != nullptr && cancels != nullptr && reports != nullptr);
  for (int i = 0; i < 100; ++i) {
    dds::PublicationMatchedStatus a, b;
    dds::SubscriptionMatchedStatus c;
    orders->get_publication_matched_status(a);
    cancels->get_publication_matched_status(b);
    reports->get_subscription_matched_status(c);
    if (a.current_count > 0 && b.current_count > 0 && c.current_count > 0) break;
    std::this_thread::sleep_for(milliseconds(100));
  }
  auto send = [&](const std::string& id) {
    fg::idl::ExecuteRequest w;
    w.request_id(id);
    w.client_id("raw-orderer");
    w.task_layout(order.task_layout);
    w.num_attractors(static_cast<int32_t>(order.attractors.cols()));
    w.dt_s(order.dt_s);
    w.duration_s(order.duration_s);
    w.attractors(std::vector<double>(order.attractors.data(), order.attractors.data() + order.attractors.size()));
    w.dof_names(order.dof_names);
    w.q_start(std::vector<double>(order.q_start.data(), order.q_start.data() + order.q_start.size()));
    EXPECT_TRUE(orders->write(&w));
  };
  auto report_of = [&](const std::string& id) {
    for (const Clock::time_point until = Clock::now() + seconds(30); Clock::now() < until;) {
      fg::idl::ExecutionReport r;
      dds::SampleInfo info;
      if (reports->take_next_sample(&r, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (info.valid_data && r.request_id() == id) return r;
      } else {
        std::this_thread::sleep_for(milliseconds(10));
      }
    }
    return fg::idl::ExecutionReport();
  };
  fg::idl::ExecuteCancel cancel;
  cancel.request_id("early");
  cancel.request_sequence(1);  // the orders writer's first sample
  ASSERT_TRUE(cancels->write(&cancel));
  std::this_thread::sleep_for(milliseconds(300));  // taken by the robot before the order comes
  send("early");
  const fg::idl::ExecutionReport early = report_of("early");
  EXPECT_FALSE(early.success()) << early.message();
  EXPECT_EQ(early.message(), "cancelled by the client: not executed");
  EXPECT_EQ(early.execution_time_s(), 0.0);
  send("early");  // the writer's second sample under the same id: executed
  const fg::idl::ExecutionReport again = report_of("early");
  EXPECT_EQ(again.message().find("cancelled"), std::string::npos) << again.message();
  EXPECT_GT(again.execution_time_s(), 1.0) << again.message();
  raw.participant->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(raw.participant);
}

// Ctrl-C while `fluentgrasp execute` waits for the robot cancels the order: the robot stops
// where it is and reports, and the command answers with that report (it said the robot goes on).
TEST_F(RobotSimTest, CtrlCWhileTheRobotExecutesCancelsTheOrder) {
  const int domain = DomainFor(15);
  ChildProcess service(ServiceArgs(domain));
  ChildProcess robot(RobotArgs(domain, "0.2"), /*quiet_stdout=*/true);  // a 3 s reach takes 15 s
  RobotClient watcher(RobotOptions(domain));
  ASSERT_TRUE(watcher.WaitForRobot(seconds(30))) << "no robot on domain " << domain;
  const std::filesystem::path executing =
      std::filesystem::temp_directory_path() / ("fg_executing_" + std::to_string(getpid()));
  std::filesystem::remove(executing);
  const std::string cli = Env("FG_CLI_BINARY", FG_CLI_BINARY) + std::string(" execute --json --wait 30 --domain ") +
                          std::to_string(domain);
  // The command in the background, interrupted once the robot is seen executing.
  std::future<ExecuteOutput> run = std::async(std::launch::async, [&] {
    ExecuteOutput r;
    r.out = RunCommand("(" + cli + " 2>/dev/null & p=$!; for i in $(seq 1200); do test -e " + executing.string() +
                           " && break; sleep 0.05; done; kill -INT $p; wait $p)",
                       &r.status);
    r.json = nlohmann::json::parse(r.out, nullptr, false);
    return r;
  });
  bool seen = false;
  for (const auto until = Clock::now() + seconds(60); !seen && Clock::now() < until;) {
    std::this_thread::sleep_for(milliseconds(20));
    const std::optional<RobotStateInfo> s = watcher.LatestState();
    seen = s.has_value() && s->executing;
  }
  std::ofstream(executing.string()) << "1";
  const ExecuteOutput out = run.get();
  std::filesystem::remove(executing);
  ASSERT_TRUE(seen) << "the robot never executed: " << out.out;
  ASSERT_FALSE(out.json.is_discarded()) << out.out;
  EXPECT_EQ(out.json.value("status", ""), "cancelled") << out.out;
  EXPECT_NE(out.status, 0);
  ASSERT_TRUE(out.json.contains("execution")) << out.out;
  const std::string message = out.json["execution"].value("message", "");
  EXPECT_EQ(message.rfind("cancelled by the client", 0), 0u) << out.out;
  EXPECT_FALSE(out.json["execution"].value("grasped", true)) << out.out;
  // Stopped, not going on: idle again at once.
  bool idle = false;
  for (const auto until = Clock::now() + seconds(2); !idle && Clock::now() < until;) {
    std::this_thread::sleep_for(milliseconds(20));
    const std::optional<RobotStateInfo> s = watcher.LatestState();
    idle = s.has_value() && !s->executing;
  }
  EXPECT_TRUE(idle) << "the robot still executes after the cancel";
}

// A robot-sim that stops (here: --exit-after 1) answers the orders still queued behind the last
// one it executes, instead of leaving their clients to report a lost robot.
TEST_F(RobotSimTest, OrdersQueuedWhenTheRobotStopsAreAnswered) {
  const int domain = DomainFor(11);
  std::vector<std::string> args = RobotArgs(domain, "4");
  args.insert(args.end(), {"--exit-after", "1"});
  ServiceAndRobot sr(domain, args);
  RobotClient& client = sr.client;
  const ClientPlanReply& plan = sr.plan;
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;
  std::vector<std::future<ExecutionResult>> orders;
  for (int i = 0; i < 3; ++i) orders.push_back(client.Execute(plan, seconds(60)));
  int stopping = 0;
  for (auto& f : orders) {
    const ExecutionResult r = f.get();
    EXPECT_TRUE(r.status == ExecutionStatus::kSuccess || r.status == ExecutionStatus::kFailed)
        << ToString(r.status) << ": " << r.message;
    stopping += r.message.find("the robot-sim is stopping") != std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(stopping, 2);
}

// A robot-sim whose liveliness lease is longer than the client's reader requests is never
// matched: the client and `fluentgrasp execute` say so instead of "no robot".
TEST_F(RobotSimTest, ARobotWithALongerLeaseIsNamedNotMissing) {
  const int domain = DomainFor(12);
  std::vector<std::string> args = RobotArgs(domain, "0");
  args.insert(args.end(), {"--lease", "3"});
  ChildProcess robot(args, /*quiet_stdout=*/true);
  RobotClient client(RobotOptions(domain));
  EXPECT_FALSE(client.WaitForRobot(seconds(4)));
  EXPECT_NE(client.IncompatibleRobot().find("offers a liveliness lease longer than this client's 1 s"),
            std::string::npos)
      << client.IncompatibleRobot();
  RobotClientOptions patient = RobotOptions(domain);
  patient.liveliness_lease_s = 3.0;
  RobotClient other(patient);
  EXPECT_TRUE(other.WaitForRobot(seconds(30)));
  EXPECT_EQ(other.IncompatibleRobot(), "");
}

// While the robot executes its camera publishes no cloud (one would show the arm in view and
// the head turned, and be taken after the execution for the posture then); idle, it does.
TEST_F(RobotSimTest, NoCameraCloudWhileTheRobotExecutes) {
  const int domain = DomainFor(13);
  std::vector<std::string> args = RobotArgs(domain, "1");
  *(std::find(args.begin(), args.end(), "--camera-hz") + 1) = "5";  // a cloud every 0.2 s
  ServiceAndRobot sr(domain, args);
  RobotClient& client = sr.client;
  const ClientPlanReply& plan = sr.plan;
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;
  ASSERT_TRUE(client.WaitForCloud(seconds(10))) << "no cloud from the idle robot";
  std::future<ExecutionResult> execution = client.Execute(plan, seconds(60));
  const Clock::time_point until = Clock::now() + seconds(10);
  while (Clock::now() < until && !(client.LatestState() && client.LatestState()->executing)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(client.LatestState()->executing);
  EXPECT_FALSE(client.WaitForCloud(milliseconds(1500))) << "a cloud came while the robot moved";
  const ExecutionResult r = execution.get();
  EXPECT_TRUE(r.status == ExecutionStatus::kSuccess || r.status == ExecutionStatus::kFailed) << r.message;
  EXPECT_TRUE(client.WaitForCloud(seconds(5))) << "no cloud after the execution";
}

// A client whose robot is lost takes the next robot it hears that can take orders: a
// restarted robot-sim (a new participant) was ignored for good before.
TEST_F(RobotSimTest, ClientTakesTheNextRobotAfterItsOwnIsLost) {
  const int domain = DomainFor(5);
  RobotClient client(RobotOptions(domain));
  std::string first_address;
  {
    ChildProcess first(RobotArgs(domain, "0"), /*quiet_stdout=*/true);
    ASSERT_TRUE(client.WaitForRobot(seconds(30)));
    first_address = client.LatestState()->address;
    first.Kill(SIGKILL);
  }
  // Its liveliness lease (1 s) runs out: the client has no robot.
  for (int i = 0; i < 100 && client.WaitForRobot(std::chrono::milliseconds(10)); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_FALSE(client.WaitForRobot(std::chrono::milliseconds(10)));
  ChildProcess second(RobotArgs(domain, "0"), /*quiet_stdout=*/true);
  ASSERT_TRUE(client.WaitForRobot(seconds(30))) << "the new robot is not taken";
  const std::optional<RobotStateInfo> state = client.LatestState();
  ASSERT_TRUE(state.has_value());
  EXPECT_NE(state->address, first_address);
  std::printf("[ rebind ] %s -> %s\n", first_address.c_str(), state->address.c_str());
}

// Malformed and invalid execute requests are each answered with a failure that names the
// problem; the robot keeps running and publishing.
TEST_F(RobotSimTest, MalformedExecuteRequestsGetErrorReports) {
  const int domain = DomainFor(1);
  ServiceAndRobot sr(domain, RobotArgs(domain, "0"));
  ChildProcess& robot = sr.robot;
  RobotClient& client = sr.client;
  const ClientPlanReply& plan = sr.plan;
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;
  const ExecuteOrder good = OrderFromPlan(plan);

  struct Case {
    const char* what;
    ExecuteOrder order;
    const char* message;  // a part of the report's message
  };
  std::vector<Case> cases;
  cases.push_back({"a NaN attractor", good, "is not finite"});
  cases.back().order.attractors(2, 3) = std::nan("");
  cases.push_back({"a short task layout", good, "task layout has"});
  cases.back().order.task_layout.pop_back();
  cases.push_back({"attractors short of their layout", good, "attractors has"});
  cases.back().order.attractors.conservativeResize(plan.attractors.rows() - 1, Eigen::NoChange);
  cases.push_back({"a zero time step", good, "dt_s"});
  cases.back().order.dt_s = 0.0;
  cases.push_back({"an infinite duration", good, "duration_s"});
  cases.back().order.duration_s = INFINITY;
  cases.push_back({"a start far from the robot", good, "plan from the robot's state"});
  cases.back().order.q_start[cases.back().order.q_start.size() - 1] += 1.0;
  cases.push_back({"an unknown DoF", good, "unknown DoF"});
  cases.back().order.dof_names[0] = "no_such_joint";
  cases.push_back({"an unknown object", good, "target object"});
  cases.back().order.target_object = "mug";
  // Finite, but beyond anything the controller can follow: the motion diverges (a failure of
  // the order, not the robot-sim's internal error).
  cases.push_back({"an attractor at 1e300", good, "the order could not be executed"});
  cases.back().order.attractors.setConstant(1e300);

  for (const Case& c : cases) {
    const ExecutionResult r = client.Execute(c.order, seconds(30)).get();
    EXPECT_EQ(r.status, ExecutionStatus::kFailed) << c.what << ": " << ToString(r.status) << " " << r.message;
    EXPECT_NE(r.message.find(c.message), std::string::npos) << c.what << ": " << r.message;
    EXPECT_FALSE(r.grasped) << c.what;
    EXPECT_EQ(r.execution_time_s, 0.0) << c.what << ": the robot moved";
  }
  // An order for another robot than the client's (the first it heard): refused by the client,
  // naming both; nothing is sent.
  ExecuteOrder other = good;
  other.robot = "arm7";
  const ExecutionResult refused = client.Execute(other, seconds(30)).get();
  EXPECT_EQ(refused.status, ExecutionStatus::kNoRobot) << refused.message;
  EXPECT_NE(refused.message.find("the order is for robot \"arm7\"; this client's robot is \"humanoid\" (guid:"),
            std::string::npos)
      << refused.message;
  // Still alive, still publishing, still at rest.
  std::this_thread::sleep_for(milliseconds(200));
  const std::optional<RobotStateInfo> after = client.LatestState();
  ASSERT_TRUE(after.has_value());
  EXPECT_LT(after->age_s, 0.5);
  EXPECT_FALSE(after->executing);
  EXPECT_TRUE(robot.running());
  EXPECT_EQ(client.pending(), 0);
}

// The robot killed while it executes (in real time) → the client reports it lost within 2 s.
TEST_F(RobotSimTest, RobotKilledMidExecutionReportedLostWithinTwoSeconds) {
  const int domain = DomainFor(2);
  ServiceAndRobot sr(domain, RobotArgs(domain, "1"));
  ChildProcess& robot = sr.robot;
  RobotClient& client = sr.client;
  const ClientPlanReply& plan = sr.plan;
  ASSERT_GT(plan.attractors.size(), 0) << plan.status_name << ": " << plan.message;

  std::future<ExecutionResult> future = client.Execute(plan, seconds(60));
  // Wait until the robot says it is executing this plan.
  const Clock::time_point give_up = Clock::now() + seconds(5);
  bool executing = false;
  while (!executing && Clock::now() < give_up) {
    const std::optional<RobotStateInfo> s = client.LatestState();
    executing = s && s->executing;
    std::this_thread::sleep_for(milliseconds(10));
  }
  ASSERT_TRUE(executing) << "the robot never reported executing";
  ASSERT_EQ(future.wait_for(milliseconds(0)), std::future_status::timeout) << "done before the kill";

  const Clock::time_point killed = Clock::now();
  robot.Kill(SIGKILL);
  ASSERT_EQ(future.wait_for(seconds(5)), std::future_status::ready) << "no resolution within 5 s";
  const double lost_s = std::chrono::duration<double>(Clock::now() - killed).count();
  const ExecutionResult r = future.get();
  EXPECT_EQ(r.status, ExecutionStatus::kRobotLost) << ToString(r.status) << ": " << r.message;
  EXPECT_LT(lost_s, 2.0) << r.message;
  std::printf("robot lost reported %.0f ms after the kill: %s\n", lost_s * 1000.0, r.message.c_str());
  // A new request finds no robot.
  EXPECT_EQ(client.Execute(plan, seconds(5)).get().status, ExecutionStatus::kNoRobot);
}

// The second robot end to end: the arm7 beside the table, its camera on a post; `fluentgrasp
// execute` plans from its state and cloud with the mug's task map of the arm7's three-finger
// hand (built by the service into this run's store), and the arm grasps and lifts the mug.
TEST_F(RobotSimTest, Arm7MugGraspExecutedSuccessfully) {
  const int domain = DomainFor(3);
  ChildProcess service(ServiceArgs(domain));
  ASSERT_TRUE(service.started());
  ChildProcess robot(RobotArgs(domain, "0", "near", "arm7-mug"), /*quiet_stdout=*/true);
  ASSERT_TRUE(robot.started());
  {
    RobotClient client(RobotOptions(domain));
    ASSERT_TRUE(client.WaitForRobot(seconds(30))) << "no robot on domain " << domain;
    const std::optional<RobotStateInfo> state = client.LatestState();
    ASSERT_TRUE(state.has_value());
    EXPECT_EQ(state->robot, "arm7");
    EXPECT_EQ(state->dof_names.size(), 8u);
  }
  const std::string command = Env("FG_CLI_BINARY", FG_CLI_BINARY) +
                              std::string(" execute --scenario arm7-mug --placement near") +
                              // The budget includes building the map (10 s on one core).
                              std::string(" --use-cloud --json --wait 30 --time-budget 60 --domain ") +
                              std::to_string(domain);
  ExecuteOutput run;
  ASSERT_NO_FATAL_FAILURE(RunExecute(command, &run));
  const std::string& out = run.out;
  const nlohmann::json& j = run.json;
  const int status = run.status;
  EXPECT_EQ(j["plan"]["status"], "success") << out;
  EXPECT_GT(j["cloud"]["finite_points"].get<int>(), 10000) << "the camera does not see the table and the mug";
  // The service perceived the mug where the scene model has it, on the table top.
  ASSERT_TRUE(j["plan"].contains("perception")) << out;
  const nlohmann::json& p = j["plan"]["perception"];
  EXPECT_EQ(p["status"], "success") << p["message"];
  EXPECT_NEAR(p["table_height_m"].get<double>(), 0.60, 0.01) << p["message"];
  EXPECT_TRUE(p["target_found"].get<bool>()) << p["message"];
  EXPECT_LT(p["target_offset_m"].get<double>(), 0.02) << p["message"];
  EXPECT_TRUE(j["plan"]["final_grasp"]["force_closure"].get<bool>()) << out;
  const nlohmann::json& e = j["execution"];
  EXPECT_EQ(e["status"], "success") << e["message"];
  EXPECT_EQ(e["robot"], "arm7") << e["message"];
  EXPECT_TRUE(e["grasped"].get<bool>()) << e["message"];
  EXPECT_EQ(e["collisions"].get<int>(), 0) << e["message"];
  EXPECT_GT(e["epsilon"].get<double>(), 0.0) << e["message"];
  EXPECT_TRUE(e["force_closure"].get<bool>()) << e["message"];
  const double predicted = -j["plan"]["final_grasp"]["quality"].get<double>();  // measured 0.2243 → 0.2233
  std::cout << "arm7 mug: predicted ε " << predicted << ", executed " << e["epsilon"].get<double>() << "\n";
  EXPECT_NEAR(e["epsilon"].get<double>(), predicted, predicted / 3.0) << e["message"];
  EXPECT_GT(e["min_clearance_m"].get<double>(), 0.0) << e["message"];
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_TRUE(robot.running()) << "the robot-sim died";
}

}  // namespace
// `fluentgrasp-robot-sim --save-cloud FILE` writes the camera's view from the start posture and
// prints the plan command for it; `fluentgrasp plan --local --cloud FILE --start ...` perceives
// the table and the basket in that file.
TEST_F(RobotSimTest, SavedCameraCloudFeedsThePlanner) {
  const std::string file = (std::filesystem::temp_directory_path() /
                            ("fg_robot_sim_view_" + std::to_string(getpid()) + ".pcd")).string();
  int status = 0;
  const std::string saved = RunCommand(Env("FG_ROBOT_SIM_BINARY", FG_ROBOT_SIM_BINARY) +
                                           " --placement far --save-cloud " + file, &status);
  ASSERT_EQ(status, 0) << saved;
  ASSERT_TRUE(std::filesystem::exists(file)) << saved;
  const size_t start = saved.find("--start ");
  ASSERT_NE(start, std::string::npos) << saved;
  const std::string start_option = saved.substr(start, saved.find_first_of(" \n", start + 8) - start);
  const std::string out = RunCommand(Env("FG_CLI_BINARY", FG_CLI_BINARY) +
                                         " plan --local --placement far --goal fixed --max-iterations 5 --json --cloud " +
                                         file + " " + start_option, &status);
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  ASSERT_TRUE(j.contains("perception")) << out;
  EXPECT_EQ(j["perception"]["status"], "success") << out;
  EXPECT_NEAR(j["perception"]["table_height_m"].get<double>(), 0.60, 0.01) << out;
  EXPECT_TRUE(j["perception"]["target_found"].get<bool>()) << out;
  EXPECT_EQ(j["iterations"], 5) << out;
  std::filesystem::remove(file);
  // A file that cannot be written: an error naming it, a non-zero exit.
  const std::string refused = RunCommand(Env("FG_ROBOT_SIM_BINARY", FG_ROBOT_SIM_BINARY) +
                                             " --save-cloud /nonexistent/view.pcd 2>&1", &status);
  EXPECT_NE(status, 0) << refused;
  EXPECT_NE(refused.find("/nonexistent/view.pcd"), std::string::npos) << refused;
  // With --json: one object, for the saved view and for a refusal (an option out of range).
  const std::string saved_json = RunCommand(Env("FG_ROBOT_SIM_BINARY", FG_ROBOT_SIM_BINARY) +
                                                " --placement far --json --save-cloud " + file + " 2>/dev/null", &status);
  const nlohmann::json sj = nlohmann::json::parse(saved_json, nullptr, false);
  ASSERT_FALSE(sj.is_discarded()) << saved_json;
  EXPECT_EQ(sj.value("status", ""), "success") << saved_json;
  EXPECT_GT(sj.value("points", 0), 0) << saved_json;
  EXPECT_NE(sj.value("plan_command", "").find("--start "), std::string::npos) << saved_json;
  std::filesystem::remove(file);
  const std::string bad = RunCommand(Env("FG_ROBOT_SIM_BINARY", FG_ROBOT_SIM_BINARY) + " --json --proximity -1 2>/dev/null",
                                     &status);
  const nlohmann::json bj = nlohmann::json::parse(bad, nullptr, false);
  ASSERT_FALSE(bj.is_discarded()) << bad;
  EXPECT_NE(status, 0);
  EXPECT_EQ(bj.value("status", ""), "invalid_options") << bad;
  EXPECT_NE(bj.value("message", "").find("--proximity"), std::string::npos) << bad;
}

// A robot given by its description file (URDF, hand, camera, clearances) plans in the scene
// its camera saw, without a scenario: the arm7's camera cloud of a box on the table (saved by
// the robot-sim), the object nearest the hint perceived (its signature's map built on first
// use), the table from the plane; planned in this process and by a service that loaded the
// same description, with the same outcome. Without the description the service names it
// unknown; a hint where nothing stands is answered, not planned.
TEST_F(RobotSimTest, DescribedRobotPlansInItsCameraCloud) {
  const std::string cloud = (std::filesystem::temp_directory_path() /
                             ("fg_described_robot_" + std::to_string(getpid()) + ".pcd")).string();
  int status = 0;
  const std::string saved = RunCommand(Env("FG_ROBOT_SIM_BINARY", FG_ROBOT_SIM_BINARY) +
                                           " --scenario arm7-box --placement near --save-cloud " + cloud, &status);
  ASSERT_EQ(status, 0) << saved;
  const std::string robot = std::string(FG_ROBOTS_DIR) + "/arm7.json";
  const std::string plan = Env("FG_CLI_BINARY", FG_CLI_BINARY) + " plan --robot " + robot + " --cloud " + cloud +
                           " --json --no-progress";
  auto check = [&](const nlohmann::json& j, const std::string& out) {
    EXPECT_EQ(j["status"], "success") << out;
    EXPECT_EQ(j["scenario"], "perceived") << out;
    EXPECT_EQ(j["robot"], "arm7") << out;
    EXPECT_EQ(j["perception"]["target_signature"], "box:60x100x160@10mm") << out;
    EXPECT_NEAR(j["perception"]["table_height_m"].get<double>(), 0.60, 0.01) << out;
    // The arm's own links are cut out of the cloud: the box is the only object.
    EXPECT_EQ(j["perception"]["num_objects"], 1) << out;
    EXPECT_TRUE(j["grasp"]["final_grasp"]["force_closure"].get<bool>()) << out;
    EXPECT_GE(j["min_clearance_m"].get<double>(), 0.0) << out;
    EXPECT_EQ(j["taskmap"]["signature"], "box:60x100x160@10mm") << out;
  };
  // The first request for the box needs its map built (a few seconds): with one second it times
  // out while the build goes on, saying so, and the map is stored for the next.
  const std::string first = RunCommand(plan + " --local --hint 0.52,-0.05,0.7 --time-budget 1", &status);
  EXPECT_NE(status, 0) << first;
  EXPECT_NE(first.find("\"status\":\"timeout\""), std::string::npos) << first;
  EXPECT_NE(first.find("ran out while the task map of box:60x100x160@10mm was being built"), std::string::npos) << first;
  EXPECT_NE(first.find("is stored"), std::string::npos) << first;
  const std::string local = RunCommand(plan + " --local --hint 0.52,-0.05,0.7", &status);
  const nlohmann::json l = nlohmann::json::parse(local, nullptr, false);
  ASSERT_FALSE(l.is_discarded()) << local;
  EXPECT_EQ(status, 0) << local;
  check(l, local);
  EXPECT_TRUE(l["taskmap"]["cache_hit"].get<bool>()) << "the first run's build was not stored: " << local;

  const int domain = DomainFor(9);
  std::vector<std::string> args = ServiceArgs(domain);
  args.insert(args.end(), {"--robot", robot});
  ChildProcess service(args);
  const std::string remote = RunCommand(plan + " --domain " + std::to_string(domain) + " --wait 30 --hint 0.52,-0.05,0.7", &status);
  const nlohmann::json r = nlohmann::json::parse(remote, nullptr, false);
  ASSERT_FALSE(r.is_discarded()) << remote;
  EXPECT_EQ(status, 0) << remote;
  check(r, remote);
  EXPECT_EQ(r["grasp"]["final_grasp"]["contacts"], l["grasp"]["final_grasp"]["contacts"]) << remote;
  EXPECT_EQ(r["iterations"], l["iterations"]) << remote;
  // Nothing within half a metre of the hint: an answer naming it.
  const std::string nothing = RunCommand(plan + " --domain " + std::to_string(domain) + " --hint 0.5,0.8,0.7", &status);
  EXPECT_NE(status, 0) << nothing;
  EXPECT_NE(nothing.find("no object within"), std::string::npos) << nothing;
  // Another description of the same name (another start posture): the service plans with its
  // own only if they are the same, else says they differ.
  const std::string other = (std::filesystem::temp_directory_path() /
                             ("fg_other_arm7_" + std::to_string(getpid()) + ".json")).string();
  {
    std::ifstream in(robot);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string urdf = "\"urdf\": \"../../models/urdf/arm7.urdf\"";
    ASSERT_NE(text.find(urdf), std::string::npos);
    text.replace(text.find(urdf), urdf.size(),
                 "\"urdf\": \"" + std::string(FG_ROBOTS_DIR) + "/../../models/urdf/arm7.urdf\"");
    ASSERT_NE(text.find("\"joint2\": -0.3"), std::string::npos);
    text.replace(text.find("\"joint2\": -0.3"), 14, "\"joint2\": -0.2");
    std::ofstream(other) << text;
  }
  const std::string differs = RunCommand(Env("FG_CLI_BINARY", FG_CLI_BINARY) + " plan --robot " + other + " --cloud " +
                                             cloud + " --json --no-progress --domain " + std::to_string(domain) +
                                             " --hint 0.52,-0.05,0.7",
                                         &status);
  std::filesystem::remove(other);
  EXPECT_NE(status, 0) << differs;
  EXPECT_NE(differs.find("\"status\":\"invalid_request\""), std::string::npos) << differs;
  EXPECT_NE(differs.find("differs from the one this service loaded"), std::string::npos) << differs;
  service.Kill(SIGTERM);
  // A service without the description: the robot is unknown to it.
  ChildProcess plain(ServiceArgs(domain));
  const std::string unknown = RunCommand(plan + " --domain " + std::to_string(domain) + " --wait 30 --hint 0.52,-0.05,0.7", &status);
  EXPECT_NE(status, 0) << unknown;
  EXPECT_NE(unknown.find("unknown robot"), std::string::npos) << unknown;
  std::filesystem::remove(cloud);
}

// A perceived object whose estimate lies near a signature's bucket edge (the arm7's box: 62 /
// 99 / 162 mm, key box:60x100x160) takes the stored map of a neighbouring signature
// (box:70x100x160, as another view may have seen it) instead of building its own: the lookup
// signature.h promises (rule 3), which the service did not make.
TEST_F(RobotSimTest, DescribedRobotTakesANeighbouringSignaturesMap) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("fg_neighbour_maps_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  const std::string cloud = (dir / "box.pcd").string();
  std::filesystem::create_directories(dir);
  int status = 0;
  const std::string saved = RunCommand(Env("FG_ROBOT_SIM_BINARY", FG_ROBOT_SIM_BINARY) +
                                           " --scenario arm7-box --placement near --save-cloud " + cloud, &status);
  ASSERT_EQ(status, 0) << saved;
  const std::string robot_file = std::string(FG_ROBOTS_DIR) + "/arm7.json";
  {
    // The neighbour's map, as the service builds one: the box at its signature's dimensions.
    const models::RobotDescription robot = models::LoadRobotDescription(robot_file);
    models::PerceivedScene scene;
    models::Shape box = models::Shape::Box(Eigen::Vector3d(0.07, 0.10, 0.16));
    box.name = "object";
    scene.object_shapes = {box};
    const planning::HandSpec hand = planning::ScenarioHandSpec(models::MakeRobotScenario(robot, scene));
    const planning::TaskMap map = planning::BuildTaskMap(hand, scene.object_shapes, "box:70x100x160@10mm",
                                                         planning::TaskMapBuildOptionsFor(hand));
    ASSERT_TRUE(planning::TaskMapStore(dir / "maps").Save(map).ok());
  }
  const std::string out = RunCommand(Env("FG_CLI_BINARY", FG_CLI_BINARY) + " plan --local --robot " + robot_file +
                                         " --cloud " + cloud + " --hint 0.52,-0.05,0.7 --json --no-progress --taskmap-dir " +
                                         (dir / "maps").string(),
                                     &status);
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_EQ(j["perception"]["target_signature"], "box:60x100x160@10mm") << out;
  EXPECT_EQ(j["taskmap"]["signature"], "box:70x100x160@10mm") << out;
  EXPECT_TRUE(j["taskmap"]["cache_hit"].get<bool>()) << out;
  EXPECT_NE(j["perception"]["message"].get<std::string>().find("neighbouring signature"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(planning::TaskMapStore(dir / "maps").PathFor("box:60x100x160@10mm", "arm7_hand")))
      << "a map was built for the key";
  // A plan without the task map (the fixed goal) takes no other signature's dimensions.
  const std::string fixed = RunCommand(Env("FG_CLI_BINARY", FG_CLI_BINARY) + " plan --local --goal fixed --robot " +
                                           robot_file + " --cloud " + cloud +
                                           " --hint 0.52,-0.05,0.7 --json --no-progress --taskmap-dir " +
                                           (dir / "maps").string(),
                                       &status);
  EXPECT_EQ(fixed.find("neighbouring signature"), std::string::npos) << fixed;
  std::filesystem::remove_all(dir);
}

// A close choice of primitive (perception/signature.h rule 5) end to end: the real Kinect
// scene's milk carton fits a cylinder (its estimate) nearly as well as a box (its alternative,
// which a slightly rolled sensor chooses). With only the box's map stored, the service plans
// with that map, the carton modelled as the box, and builds none for the cylinder.
TEST_F(RobotSimTest, DescribedRobotTakesTheStoredMapOfTheOtherPrimitive) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("fg_alternative_maps_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  const std::string robot_file = std::string(FG_TESTS_DATA_DIR) + "/robots/arm7_kinect_floor.json";
  const std::string plan = Env("FG_CLI_BINARY", FG_CLI_BINARY) + " plan --local --robot " + robot_file +
                           " --cloud " + FG_SHARED_DATA_DIR +
                           "/milk_cartoon_all_small_clorox.pcd --hint 0.45,0,0.12 --json --no-progress "
                           "--time-budget 120 --taskmap-dir " + (dir / "maps").string();
  int status = 0;
  // The estimate and its alternative, as the service perceives them (a fixed goal: no map).
  const nlohmann::json seen = nlohmann::json::parse(RunCommand(plan + " --goal fixed", &status), nullptr, false);
  ASSERT_FALSE(seen.is_discarded());
  const std::string own = seen["perception"]["target_signature"];
  const std::string other = seen["perception"]["target_alternative_signature"];
  ASSERT_EQ(own.rfind("cylinder:", 0), 0u) << seen.dump();
  ASSERT_EQ(other.rfind("box:", 0), 0u) << "the carton's choice is no longer close: " << seen.dump();
  int mm[3] = {0, 0, 0};
  ASSERT_EQ(std::sscanf(other.c_str(), "box:%dx%dx%d@10mm", &mm[0], &mm[1], &mm[2]), 3) << other;
  {
    // The box's map, as the service builds one: the box at its signature's dimensions.
    const models::RobotDescription robot = models::LoadRobotDescription(robot_file);
    models::PerceivedScene scene;
    models::Shape box = models::Shape::Box(Eigen::Vector3d(mm[0], mm[1], mm[2]) * 1e-3);
    box.name = "object";
    scene.object_shapes = {box};
    const planning::HandSpec hand = planning::ScenarioHandSpec(models::MakeRobotScenario(robot, scene));
    const planning::TaskMap map =
        planning::BuildTaskMap(hand, scene.object_shapes, other, planning::TaskMapBuildOptionsFor(hand));
    ASSERT_TRUE(planning::TaskMapStore(dir / "maps").Save(map).ok());
  }
  const std::string out = RunCommand(plan, &status);
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_EQ(j["perception"]["target_signature"], own) << out;
  EXPECT_EQ(j["taskmap"]["signature"], other) << out;
  EXPECT_TRUE(j["taskmap"]["cache_hit"].get<bool>()) << out;
  EXPECT_EQ(j["perception"]["target_primitive"], "box") << out;
  EXPECT_NE(j["perception"]["message"].get<std::string>().find("modelled as the box"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(planning::TaskMapStore(dir / "maps").PathFor(own, "arm7_hand")))
      << "a map was built for the estimate's own signature";
  // The store lists the one map; a store no map went into says it has no directory.
  const nlohmann::json listed = nlohmann::json::parse(
      RunCommand(Env("FG_CLI_BINARY", FG_CLI_BINARY) + " taskmap list --json --dir " + (dir / "maps").string(), &status),
      nullptr, false);
  ASSERT_FALSE(listed.is_discarded());
  EXPECT_TRUE(listed["directory_exists"].get<bool>()) << listed.dump();
  ASSERT_EQ(listed["maps"].size(), 1u) << listed.dump();
  EXPECT_EQ(listed["maps"][0]["signature"], other) << listed.dump();
  const nlohmann::json none = nlohmann::json::parse(
      RunCommand(Env("FG_CLI_BINARY", FG_CLI_BINARY) + " taskmap list --json --dir " + (dir / "none").string(), &status),
      nullptr, false);
  ASSERT_FALSE(none.is_discarded());
  EXPECT_EQ(status, 0);
  EXPECT_FALSE(none["directory_exists"].get<bool>()) << none.dump();
  EXPECT_TRUE(none["maps"].empty()) << none.dump();
  // The grasp planned on the box model holds on it, without collision.
  EXPECT_EQ(status, 0) << out;
  EXPECT_EQ(j["status"], "success") << out;
  EXPECT_TRUE(j["grasp"]["final_grasp"]["force_closure"].get<bool>()) << out;
  EXPECT_GE(j["min_clearance_m"].get<double>(), 0.0) << out;
  std::filesystem::remove_all(dir);
}

// Real sensor data: the Kinect scene of PCL's test data (a milk carton between a detergent and a
// bleach bottle on a carpet) with an arm7 described as standing on that floor, its camera where
// the Kinect was (tests/data/robots/arm7_kinect_floor.json). The floor is perceived at the
// arm's base, the carton nearest the hint is the object (its map built for its signature), the
// bottles become obstacles, and a grasp of the carton is planned that holds, without collision.
TEST_F(RobotSimTest, DescribedRobotGraspsInTheRealKinectScene) {
  int status = 0;
  const std::string out = RunCommand(
      Env("FG_CLI_BINARY", FG_CLI_BINARY) + " plan --local --robot " + FG_TESTS_DATA_DIR +
          "/robots/arm7_kinect_floor.json --cloud " + FG_SHARED_DATA_DIR +
          "/milk_cartoon_all_small_clorox.pcd --hint 0.45,0,0.12 --time-budget 120 --json --no-progress",
      &status);
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_EQ(status, 0) << out;
  EXPECT_EQ(j["status"], "success") << out;
  EXPECT_NEAR(j["perception"]["table_height_m"].get<double>(), 0.0, 0.01) << out;  // the floor
  const std::vector<double> centre = j["perception"]["target_center_m"];
  EXPECT_NEAR(centre[0], 0.45, 0.03) << out;
  EXPECT_NEAR(centre[1], 0.0, 0.03) << out;
  EXPECT_GT(j["perception"]["unmodelled_voxels"].get<int>(), 0) << out;  // the bottles and the rest
  EXPECT_TRUE(j["grasp"]["final_grasp"]["force_closure"].get<bool>()) << out;
  EXPECT_GE(j["min_clearance_m"].get<double>(), 0.0) << out;
}

}  // namespace fg::client
