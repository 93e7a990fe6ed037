#include "task_map_cache.h"

#include <chrono>

namespace fg::service {

TaskMapCache::TaskMapCache(std::filesystem::path directory)
    : store_(directory.empty() ? planning::DefaultTaskMapDirectory() : std::move(directory)) {}

TaskMapCache::Entry TaskMapCache::Get(const planning::ObjectTaskMapSpec& object,
                                      const planning::HandSpec& hand) {
  return Get(object.signature, hand, [&](const planning::TaskMapBuildOptions& options) {
    return planning::BuildTaskMap(hand, object, options);
  });
}

TaskMapCache::Entry TaskMapCache::Get(const std::string& signature, const std::vector<models::Shape>& shapes,
                                      const planning::HandSpec& hand) {
  return Get(signature, hand, [&](const planning::TaskMapBuildOptions& options) {
    return planning::BuildTaskMap(hand, shapes, signature, options);
  });
}

TaskMapCache::Entry TaskMapCache::Get(const std::string& signature, const planning::HandSpec& hand,
                                      const std::function<planning::TaskMap(const planning::TaskMapBuildOptions&)>& build) {
  const std::string key = signature + "\n" + hand.name;
  std::shared_future<std::shared_ptr<const planning::TaskMap>> future;
  std::promise<std::shared_ptr<const planning::TaskMap>> promise;
  bool builder = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = maps_.find(key);
    if (it != maps_.end()) {
      future = it->second;
    } else {
      future = promise.get_future().share();
      maps_.emplace(key, future);
      builder = true;
    }
  }
  Entry entry;
  if (!builder) {
    entry.map = future.get();  // rethrows the builder's error
    entry.hit = true;
    return entry;
  }
  try {
    planning::TaskMapLookup lookup;
    const planning::TaskMapBuildOptions options = planning::TaskMapBuildOptionsFor(hand);
    auto map = std::make_shared<const planning::TaskMap>(planning::FindOrBuildTaskMap(
        store_, signature, hand.name, [&] { return build(options); },
        &lookup, &options));
    entry.map = map;
    entry.hit = lookup.cache_hit;
    entry.build_ms = lookup.build_time_ms;
    if (lookup.rebuilt && lookup.load.code != planning::TaskMapStoreCode::kNotFound) entry.store_note = lookup.load.message;
    if (!lookup.save.ok()) entry.store_note += (entry.store_note.empty() ? "" : "; ") + lookup.save.message;
    promise.set_value(map);
  } catch (...) {
    promise.set_exception(std::current_exception());
    std::lock_guard<std::mutex> lock(mutex_);
    maps_.erase(key);  // the next request tries again
    throw;
  }
  return entry;
}

std::vector<std::string> TaskMapCache::Signatures() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [key, future] : maps_) {
    if (future.wait_for(std::chrono::seconds(0)) == std::future_status::ready) out.push_back(key.substr(0, key.find('\n')));
  }
  return out;
}

}  // namespace fg::service
