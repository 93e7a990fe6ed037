#pragma once
// The service's task maps: in memory once loaded, backed by the on-disk task-map store (one
// file per object signature). A map missing from both is built (sampled and clustered) and
// saved on a thread of its own, started by the first request that needs it; that request and
// any others for the same map wait for that one build, each as long as it wants: a request
// cancelled or out of time while it waits stops waiting, and the build goes on to be stored
// for the next one. Bounded: Limits says how many lookups may be under way (more are refused
// as busy), how many of them build at once (the others wait their turn; a load from the store
// does not), and how many maps stay in memory (the least recently used go first).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "fg/planning/grasp_sampler.h"
#include "fg/planning/task_map.h"
#include "fg/planning/task_map_builder.h"

namespace fg::service {

/// How much a TaskMapCache takes on at once.
struct TaskMapCacheLimits {
  int max_lookups = 16;  ///< loads and builds under way at once, ≥ 1; more are refused as busy
  int max_builds = 1;    ///< of them building at once (each builds on every core), ≥ 1
  int max_maps = 64;     ///< maps kept in memory, ≥ 1 (a stored map is loaded again in ms)
};

class TaskMapCache {
 public:
  /// What the destructor does with a build still running: stop it (not stored; a service
  /// shutting down) or let it finish and be stored (an in-process planner whose request gave
  /// up on the map before its process ends).
  enum class OnExit { kStopBuilds, kFinishBuilds };

  using Limits = TaskMapCacheLimits;

  /// `directory`: the store; empty = planning::DefaultTaskMapDirectory().
  explicit TaskMapCache(std::filesystem::path directory = {}, OnExit on_exit = OnExit::kStopBuilds,
                        Limits limits = {});
  /// Waits for the lookups' threads, stopping the builds first unless kFinishBuilds.
  ~TaskMapCache();
  TaskMapCache(const TaskMapCache&) = delete;
  TaskMapCache& operator=(const TaskMapCache&) = delete;

  struct Entry {
    std::shared_ptr<const planning::TaskMap> map;  ///< null if the wait was given up
    bool hit = false;          ///< in memory or in the store; false: built for this request
    double build_ms = 0.0;     ///< when built
    std::string store_note;    ///< why a stored file was not used, or why a save failed
    /// The wait ended because `give_up` said so, before the map was there (it is still being
    /// loaded or built, and kept when done).
    bool gave_up = false;
    /// No lookup was started: Limits::max_lookups are under way (`busy` says so).
    std::string busy;
  };

  /// Polled while a request waits for a map (every few milliseconds): true to stop waiting.
  using GiveUp = std::function<bool()>;

  /// The map of a model object for `hand`.
  /// @throws InputError if the object has no recipe or its map cannot be built.
  Entry Get(const planning::ObjectTaskMapSpec& object, const planning::HandSpec& hand,
            const GiveUp& give_up = nullptr);
  /// The map of a perceived object: its collision shapes in its own frame, by its signature.
  /// @throws InputError if its map cannot be built.
  Entry Get(const std::string& signature, const std::vector<models::Shape>& shapes, const planning::HandSpec& hand,
            const GiveUp& give_up = nullptr);

  /// The map of `signature` for `hand` if there is one — in memory, or in the store and fitting
  /// the hand and the build options (then kept in memory) — never building one; null if not
  /// (also while it is still being loaded or built). For a perceived object seen near a
  /// signature's bucket edge: a neighbouring signature's map is used before one is built.
  std::shared_ptr<const planning::TaskMap> Find(const std::string& signature, const planning::HandSpec& hand);

  /// The signatures of the maps in memory.
  std::vector<std::string> Signatures() const;
  const std::filesystem::path& directory() const { return store_.directory(); }

 private:
  // What the lookup found: the map and how it came (a hit, or built in build_ms).
  struct Found {
    std::shared_ptr<const planning::TaskMap> map;
    bool hit = false;
    double build_ms = 0.0;
    std::string store_note;
  };
  using Build = std::function<planning::TaskMap(const planning::TaskMapBuildOptions&, const std::function<bool()>& cancel)>;
  Entry Get(const std::string& signature, const planning::HandSpec& hand, Build build, const GiveUp& give_up);
  void JoinFinishedLookups();  // with mutex_ held
  void EvictLeastRecentlyUsed();  // with mutex_ held

  struct Lookup {  // a thread loading or building one map
    std::thread thread;
    std::shared_ptr<std::atomic<bool>> done;
  };

  planning::TaskMapStore store_;
  mutable std::mutex mutex_;
  // A map's lookup, and whether a request was given how it came (hit or built): the first
  // request to receive the map is, whichever started it.
  struct Pending {
    std::shared_future<Found> future;
    std::shared_ptr<std::atomic<bool>> told;
    std::uint64_t last_used = 0;  // use_count_ at its last Get
    // When its lookup failed (its future holds the error): answered so for kFailureMemory,
    // not built again for every request (an object the hand can hardly grasp samples 100 000
    // attempts each time, holding the build turn).
    std::optional<std::chrono::steady_clock::time_point> failed;
  };
  static constexpr std::chrono::minutes kFailureMemory{5};
  // Whether the store holds a map of `signature` for `hand` that fits its build options.
  bool StoreHasFitting(const std::string& signature, const planning::HandSpec& hand) const;
  std::map<std::string, Pending> maps_;
  std::uint64_t use_count_ = 0;
  std::vector<Lookup> lookups_;
  OnExit on_exit_;
  Limits limits_;
  std::atomic<bool> stopping_{false};
  // Builds running (≤ limits_.max_builds); a lookup that must build waits here for its turn.
  std::mutex build_mutex_;
  std::condition_variable build_turn_;
  int building_ = 0;
};

}  // namespace fg::service
