#include "task_map_cache.h"

#include <chrono>

namespace fg::service {

TaskMapCache::TaskMapCache(std::filesystem::path directory, OnExit on_exit)
    : store_(directory.empty() ? planning::DefaultTaskMapDirectory() : std::move(directory)), on_exit_(on_exit) {}

TaskMapCache::~TaskMapCache() {
  // A build in progress stops at its next check and is not stored, or is finished.
  if (on_exit_ == OnExit::kStopBuilds) stopping_ = true;
  std::vector<Lookup> lookups;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    lookups.swap(lookups_);
  }
  for (Lookup& l : lookups) l.thread.join();
}

TaskMapCache::Entry TaskMapCache::Get(const planning::ObjectTaskMapSpec& object, const planning::HandSpec& hand,
                                      const GiveUp& give_up) {
  return Get(object.signature, hand,
             [object, hand](const planning::TaskMapBuildOptions& options, const std::function<bool()>& cancel) {
               return planning::BuildTaskMap(hand, object, options, nullptr, cancel);
             },
             give_up);
}

TaskMapCache::Entry TaskMapCache::Get(const std::string& signature, const std::vector<models::Shape>& shapes,
                                      const planning::HandSpec& hand, const GiveUp& give_up) {
  return Get(signature, hand,
             [signature, shapes, hand](const planning::TaskMapBuildOptions& options, const std::function<bool()>& cancel) {
               return planning::BuildTaskMap(hand, shapes, signature, options, nullptr, cancel);
             },
             give_up);
}

void TaskMapCache::JoinFinishedLookups() {
  for (auto it = lookups_.begin(); it != lookups_.end();) {
    if (it->done->load()) {
      it->thread.join();
      it = lookups_.erase(it);
    } else {
      ++it;
    }
  }
}

TaskMapCache::Entry TaskMapCache::Get(const std::string& signature, const planning::HandSpec& hand, Build build,
                                      const GiveUp& give_up) {
  const std::string key = signature + "\n" + hand.name;
  std::shared_future<Found> future;
  bool first = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    JoinFinishedLookups();
    const auto it = maps_.find(key);
    if (it != maps_.end()) {
      future = it->second;
    } else {
      // The store's map, or one built and saved, on a thread of its own: whoever waits for it
      // may stop waiting, the lookup goes on.
      auto promise = std::make_shared<std::promise<Found>>();
      future = promise->get_future().share();
      maps_.emplace(key, future);
      first = true;
      auto done = std::make_shared<std::atomic<bool>>(false);
      lookups_.push_back(Lookup{std::thread([this, key, signature, hand, build = std::move(build), promise, done] {
                                  try {
                                    planning::TaskMapLookup lookup;
                                    const planning::TaskMapBuildOptions options = planning::TaskMapBuildOptionsFor(hand);
                                    Found found;
                                    found.map = std::make_shared<const planning::TaskMap>(planning::FindOrBuildTaskMap(
                                        store_, signature, hand.name,
                                        [&] { return build(options, [this] { return stopping_.load(); }); },
                                        &lookup, &options));
                                    found.hit = lookup.cache_hit;
                                    found.build_ms = lookup.build_time_ms;
                                    if (lookup.rebuilt && lookup.load.code != planning::TaskMapStoreCode::kNotFound) {
                                      found.store_note = lookup.load.message;
                                    }
                                    if (!lookup.save.ok()) {
                                      found.store_note += (found.store_note.empty() ? "" : "; ") + lookup.save.message;
                                    }
                                    promise->set_value(std::move(found));
                                  } catch (...) {
                                    {
                                      std::lock_guard<std::mutex> lock(mutex_);
                                      maps_.erase(key);  // the next request tries again
                                    }
                                    promise->set_exception(std::current_exception());
                                  }
                                  *done = true;
                                }),
                                done});
    }
  }
  Entry entry;
  if (give_up) {
    while (future.wait_for(std::chrono::milliseconds(10)) != std::future_status::ready) {
      if (give_up()) {
        entry.gave_up = true;
        return entry;
      }
    }
  }
  const Found& found = future.get();  // rethrows the lookup's error
  entry.map = found.map;
  // A request that did not start the lookup found the map in memory (or waited for another's).
  entry.hit = first ? found.hit : true;
  entry.build_ms = first ? found.build_ms : 0.0;
  if (first) entry.store_note = found.store_note;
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
