// The service's task-map cache (its source compiled in: it is part of the service, not of a
// library): a request stops waiting when it gives up while the lookup goes on, lookups beyond
// the limit are refused as busy, and the least recently used map leaves memory first.

#include "task_map_cache.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "fg/models/error.h"
#include "fg/models/scenario.h"
#include "fg/planning/grasp_planner.h"

namespace fg::service {
namespace {

using Clock = std::chrono::steady_clock;

TEST(TaskMapCacheTest, BoundedLookupsGiveUpAndEviction) {
  const std::filesystem::path store =
      std::filesystem::temp_directory_path() / ("fg_task_map_cache_test_" + std::to_string(getpid()));
  std::filesystem::remove_all(store);
  const models::Scenario scene = models::MakeScenario("arm7-mug", "near");
  const planning::HandSpec hand = planning::ScenarioHandSpec(scene);
  const planning::ObjectTaskMapSpec mug = planning::ModelObjectTaskMapSpec("mug");
  const planning::ObjectTaskMapSpec box = planning::ModelObjectTaskMapSpec("box");
  TaskMapCacheLimits limits;
  limits.max_lookups = 1;
  limits.max_maps = 1;
  {
    TaskMapCache cache(store, TaskMapCache::OnExit::kStopBuilds, limits);
    // A request that gives up after 50 ms: answered then, the build goes on.
    const auto start = Clock::now();
    const TaskMapCache::Entry hasty = cache.Get(mug, hand, [&] { return Clock::now() - start > std::chrono::milliseconds(50); });
    const double waited_s = std::chrono::duration<double>(Clock::now() - start).count();
    EXPECT_TRUE(hasty.gave_up);
    EXPECT_EQ(hasty.map, nullptr);
    EXPECT_LT(waited_s, 1.0);
    // The one lookup allowed is under way: another object's is refused, saying why.
    const TaskMapCache::Entry refused = cache.Get(box, hand, [] { return true; });
    EXPECT_FALSE(refused.busy.empty());
    EXPECT_EQ(refused.map, nullptr);
    // The first request to receive the mug's map is told it was built.
    const TaskMapCache::Entry patient = cache.Get(mug, hand);
    ASSERT_NE(patient.map, nullptr);
    EXPECT_FALSE(patient.hit);
    EXPECT_GT(patient.build_ms, 0.0);
    const double built_s = std::chrono::duration<double>(Clock::now() - start).count();
    std::printf("[ cache ] gave up after %.3f s; the mug's map was built in %.2f s\n", waited_s, built_s);
    EXPECT_GT(built_s, waited_s);
    const TaskMapCache::Entry again = cache.Get(mug, hand);
    EXPECT_TRUE(again.hit);
    EXPECT_EQ(again.map, patient.map);  // the one in memory
    // A second map in memory with room for one: the mug's leaves memory (it stays in the store).
    const TaskMapCache::Entry boxes = cache.Get(box, hand);
    ASSERT_NE(boxes.map, nullptr);
    EXPECT_EQ(cache.Signatures(), std::vector<std::string>{box.signature});
    const TaskMapCache::Entry reloaded = cache.Get(mug, hand);
    ASSERT_NE(reloaded.map, nullptr);
    EXPECT_TRUE(reloaded.hit) << "loaded from the store, not built again";
    EXPECT_NE(reloaded.map, patient.map);
  }
  {
    // Find never builds: a map that is nowhere is null at once (and stays nowhere); one in the
    // store is loaded and kept in memory, the one later lookups get.
    TaskMapCache cache(store);
    const auto start = Clock::now();
    EXPECT_EQ(cache.Find("cylinder:d50xh100@10mm", hand), nullptr);
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 0.5);
    EXPECT_FALSE(std::filesystem::exists(planning::TaskMapStore(store).PathFor("cylinder:d50xh100@10mm", hand.name)));
    const std::shared_ptr<const planning::TaskMap> found = cache.Find(mug.signature, hand);
    ASSERT_NE(found, nullptr);
    EXPECT_EQ(found->object_signature(), mug.signature);
    EXPECT_EQ(cache.Find(mug.signature, hand), found);
    EXPECT_EQ(cache.Get(mug, hand).map, found);
  }
  EXPECT_THROW(TaskMapCache(store, TaskMapCache::OnExit::kStopBuilds, TaskMapCacheLimits{0, 1, 1}), fg::InputError);
  std::filesystem::remove_all(store);
}

// A map that cannot be built is not built again for every request: the failure is answered
// at once for a while (the build of an object the hand cannot grasp samples every attempt).
TEST(TaskMapCacheTest, AFailedBuildIsRememberedNotRepeated) {
  const std::filesystem::path store =
      std::filesystem::temp_directory_path() / ("fg_task_map_cache_fail_" + std::to_string(getpid()));
  std::filesystem::remove_all(store);
  const planning::HandSpec hand = planning::ScenarioHandSpec(models::MakeScenario("arm7-mug", "near"));
  models::Shape ball;  // of 1 m radius: the fingers close on no side of it
  ball.type = models::ShapeType::kSphere;
  ball.radius = 1.0;
  TaskMapCache cache(store);
  // The lookup's error and how long it took to come.
  auto failing_get = [&](double* seconds) {
    const auto start = Clock::now();
    std::string error;
    try {
      cache.Get("sphere:d2000@10mm", {ball}, hand);
    } catch (const std::exception& e) {
      error = e.what();
    }
    *seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return error;
  };
  double first_s = 0.0, second_s = 0.0;
  const std::string first_error = failing_get(&first_s);
  ASSERT_FALSE(first_error.empty()) << "a ball of 2 m got a task map";
  const std::string second_error = failing_get(&second_s);
  std::printf("[ cache ] a failed build in %.2f s, answered again in %.4f s: %s\n", first_s, second_s,
              first_error.c_str());
  EXPECT_EQ(second_error, first_error);
  EXPECT_LT(second_s, 0.25 * first_s) << "built again";
  EXPECT_TRUE(cache.Signatures().empty()) << "a failed lookup is no cached map";
  std::filesystem::remove_all(store);
}

}  // namespace
}  // namespace fg::service
