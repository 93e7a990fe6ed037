#pragma once
// The service's cache of scene models: a scenario at a placement, with objects moved, built
// once (URDF loading, the kinematic tree, the task vector, the collision pairs) and shared
// read-only by every worker that plans in it. Task maps will be cached beside them.

#include <cstddef>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "fg/models/scenario.h"
#include "plan_job.h"

namespace fg::service {

class SceneCache {
 public:
  /// Keeps at most `capacity` (≥ 1) scenes, dropping the least recently used.
  explicit SceneCache(std::size_t capacity = 16);

  struct Entry {
    std::shared_ptr<const models::Scenario> scenario;
    bool hit = false;  ///< it was in the cache (or being built by another worker)
  };

  /// The scene, built on first use; concurrent callers for the same scene wait for one build.
  /// @throws InputError for an unknown scenario, placement or object, or an object that is
  ///         not fixed to the world.
  Entry Get(const std::string& scenario, const std::string& placement,
            const std::vector<ObjectPlacement>& objects);

  /// The scenes built so far, most recently used first ("paper-basket/near", ...).
  std::vector<std::string> Keys() const;

 private:
  using Future = std::shared_future<std::shared_ptr<const models::Scenario>>;
  Entry GetByKey(const std::string& key, const std::function<models::Scenario()>& build);

  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::list<std::string> order_;  // most recently used first
  struct Slot {
    Future future;
    std::list<std::string>::iterator position;
  };
  std::map<std::string, Slot> slots_;
};

/// The name of a scenario's robot: the stem of its first URDF ("humanoid").
std::string RobotName(const models::Scenario& scenario);

}  // namespace fg::service
