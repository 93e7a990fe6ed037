#pragma once
// The service's task maps: in memory once loaded, backed by the on-disk task-map store (one
// file per object signature). A map missing from both is built (sampled and clustered) by the
// first worker that needs it and saved; concurrent requests for it wait for that one build.

#include <filesystem>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "fg/planning/grasp_sampler.h"
#include "fg/planning/task_map.h"
#include "fg/planning/task_map_builder.h"

namespace fg::service {

class TaskMapCache {
 public:
  /// `directory`: the store; empty = planning::DefaultTaskMapDirectory().
  explicit TaskMapCache(std::filesystem::path directory = {});

  struct Entry {
    std::shared_ptr<const planning::TaskMap> map;
    bool hit = false;          ///< in memory or in the store; false: built for this request
    double build_ms = 0.0;     ///< when built
    std::string store_note;    ///< why a stored file was not used, or why a save failed
  };

  /// The map of a model object for `hand`.
  /// @throws InputError if the object has no recipe or its map cannot be built.
  Entry Get(const planning::ObjectTaskMapSpec& object, const planning::HandSpec& hand);
  /// The map of a perceived object: its collision shapes in its own frame, by its signature.
  /// @throws InputError if its map cannot be built.
  Entry Get(const std::string& signature, const std::vector<models::Shape>& shapes, const planning::HandSpec& hand);

  /// The signatures of the maps in memory.
  std::vector<std::string> Signatures() const;
  const std::filesystem::path& directory() const { return store_.directory(); }

 private:
  Entry Get(const std::string& signature, const planning::HandSpec& hand,
            const std::function<planning::TaskMap(const planning::TaskMapBuildOptions&)>& build);

  planning::TaskMapStore store_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_future<std::shared_ptr<const planning::TaskMap>>> maps_;
};

}  // namespace fg::service
