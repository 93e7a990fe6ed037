#include "task_map_cache.h"

#include <algorithm>
#include <chrono>

#include "fg/models/error.h"

namespace fg::service {

TaskMapCache::TaskMapCache(std::filesystem::path directory, OnExit on_exit, Limits limits)
    : store_(directory.empty() ? planning::DefaultTaskMapDirectory() : std::move(directory)),
      on_exit_(on_exit),
      limits_(limits) {
  FG_THROW_UNLESS(limits_.max_lookups >= 1 && limits_.max_builds >= 1 && limits_.max_maps >= 1,
                  "task-map cache limits must be ≥ 1 (lookups ", limits_.max_lookups, ", builds ", limits_.max_builds,
                  ", maps ", limits_.max_maps, ")");
}

TaskMapCache::~TaskMapCache() {
  // A build in progress stops at its next check and is not stored, or is finished; a lookup
  // waiting for its turn to build gives up.
  if (on_exit_ == OnExit::kStopBuilds) {
    {
      std::lock_guard<std::mutex> lock(build_mutex_);
      stopping_ = true;
    }
    build_turn_.notify_all();
  }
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

void TaskMapCache::EvictLeastRecentlyUsed() {
  while (static_cast<int>(maps_.size()) > limits_.max_maps) {
    auto oldest = maps_.end();
    for (auto it = maps_.begin(); it != maps_.end(); ++it) {
      const bool ready = it->second.future.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
      if (ready && (oldest == maps_.end() || it->second.last_used < oldest->second.last_used)) oldest = it;
    }
    if (oldest == maps_.end()) return;  // every map is still being looked up
    maps_.erase(oldest);  // its waiters hold the future: the map lives on while they use it
  }
}

bool TaskMapCache::StoreHasFitting(const std::string& signature, const planning::HandSpec& hand) const {
  const planning::TaskMapLoadResult loaded = store_.Load(signature, hand.name);
  return loaded.status.ok() && planning::TaskMapFits(*loaded.map, planning::TaskMapBuildOptionsFor(hand), nullptr);
}

TaskMapCache::Entry TaskMapCache::Get(const std::string& signature, const planning::HandSpec& hand, Build build,
                                      const GiveUp& give_up) {
  const std::string key = signature + "\n" + hand.name;
  std::shared_future<Found> future;
  std::shared_ptr<std::atomic<bool>> told;
  Entry entry;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    JoinFinishedLookups();
    auto it = maps_.find(key);
    // A failed lookup is answered so for a while, unless the store has a map for it now (one
    // built elsewhere, e.g. by `fluentgrasp taskmap build`).
    if (it != maps_.end() && it->second.failed &&
        (std::chrono::steady_clock::now() - *it->second.failed > kFailureMemory || StoreHasFitting(signature, hand))) {
      maps_.erase(it);
      it = maps_.end();
    }
    if (it != maps_.end()) {
      future = it->second.future;
      told = it->second.told;
      it->second.last_used = ++use_count_;
    } else if (static_cast<int>(lookups_.size()) >= limits_.max_lookups) {
      entry.busy = std::to_string(lookups_.size()) + " task maps are being loaded or built (at most " +
                   std::to_string(limits_.max_lookups) + " at once); try again later";
      return entry;
    } else {
      // The store's map, or one built and saved, on a thread of its own: whoever waits for it
      // may stop waiting, the lookup goes on.
      auto promise = std::make_shared<std::promise<Found>>();
      future = promise->get_future().share();
      told = std::make_shared<std::atomic<bool>>(false);
      auto done = std::make_shared<std::atomic<bool>>(false);
      lookups_.reserve(lookups_.size() + 1);  // the thread is kept once it exists
      auto lookup = [this, key, signature, hand, build = std::move(build), promise, done, told] {
        try {
          planning::TaskMapLookup lookup;
          const planning::TaskMapBuildOptions options = planning::TaskMapBuildOptionsFor(hand);
          // A build (a miss) waits for its turn among Limits::max_builds; a load does not.
          double turn_ms = 0.0;  // waited for the turn: not build time
          auto build_in_turn = [&] {
            const auto asked = std::chrono::steady_clock::now();
            std::unique_lock<std::mutex> turn(build_mutex_);
            build_turn_.wait(turn, [&] { return stopping_.load() || building_ < limits_.max_builds; });
            FG_THROW_UNLESS(!stopping_.load(), "building the task map of \"", signature, "\" was cancelled");
            ++building_;
            turn.unlock();
            turn_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - asked).count();
            struct Release {
              TaskMapCache* cache;
              ~Release() {
                {
                  std::lock_guard<std::mutex> lock(cache->build_mutex_);
                  --cache->building_;
                }
                cache->build_turn_.notify_one();
              }
            } release{this};
            return build(options, [this] { return stopping_.load(); });
          };
          Found found;
          found.map = std::make_shared<const planning::TaskMap>(
              planning::FindOrBuildTaskMap(store_, signature, hand.name, build_in_turn, &lookup, &options));
          found.hit = lookup.cache_hit;
          found.build_ms = std::max(0.0, lookup.build_time_ms - turn_ms);
          if (lookup.rebuilt && lookup.load.code != planning::TaskMapStoreCode::kNotFound) {
            found.store_note = lookup.load.message;
          }
          if (!lookup.save.ok()) found.store_note += (found.store_note.empty() ? "" : "; ") + lookup.save.message;
          // Done before the map is handed out: a request that got it and asks for the next
          // map must not find this lookup still counted as under way (it was answered busy).
          *done = true;
          promise->set_value(std::move(found));
        } catch (...) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            const auto it = maps_.find(key);
            if (it != maps_.end() && it->second.told == told) {  // this lookup's, not a later one's
              // Stopped by the shutdown: forgotten; else the failure is remembered a while.
              if (stopping_.load()) {
                maps_.erase(it);
              } else {
                it->second.failed = std::chrono::steady_clock::now();
              }
            }
          }
          *done = true;
          promise->set_exception(std::current_exception());
        }
      };
      try {
        lookups_.push_back(Lookup{std::thread(std::move(lookup)), done});
      } catch (const std::system_error& e) {  // no thread could be started
        FG_THROW_UNLESS(false, "cannot look up the task map of \"", signature, "\": ", e.what());
      }
      maps_.emplace(key, Pending{future, told, ++use_count_, std::nullopt});
      EvictLeastRecentlyUsed();
    }
  }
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
  // The first request to receive the map is told how it came; the others found it in memory.
  const bool first = !told->exchange(true);
  entry.hit = first ? found.hit : true;
  entry.build_ms = first ? found.build_ms : 0.0;
  if (first) entry.store_note = found.store_note;
  return entry;
}

std::shared_ptr<const planning::TaskMap> TaskMapCache::Find(const std::string& signature,
                                                            const planning::HandSpec& hand) {
  const std::string key = signature + "\n" + hand.name;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = maps_.find(key);
    if (it != maps_.end() && !it->second.failed) {  // (a failed lookup's: the store may have one)
      if (it->second.future.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return nullptr;
      try {
        auto map = it->second.future.get().map;
        it->second.last_used = ++use_count_;
        return map;
      } catch (...) {
        return nullptr;  // (its lookup failed; the entry is being removed)
      }
    }
  }
  planning::TaskMapLoadResult loaded = store_.Load(signature, hand.name);
  if (!loaded.status.ok() || !planning::TaskMapFits(*loaded.map, planning::TaskMapBuildOptionsFor(hand), nullptr)) {
    return nullptr;
  }
  auto map = std::make_shared<const planning::TaskMap>(std::move(*loaded.map));
  std::promise<Found> promise;
  Found found;
  found.map = map;
  found.hit = true;
  promise.set_value(std::move(found));
  std::lock_guard<std::mutex> lock(mutex_);
  const auto failed = maps_.find(key);
  if (failed != maps_.end() && failed->second.failed) maps_.erase(failed);  // the store's map instead
  if (maps_.count(key) == 0) {  // (a lookup of its own may have started meanwhile: that one stays)
    maps_.emplace(key, Pending{promise.get_future().share(), std::make_shared<std::atomic<bool>>(false), ++use_count_,
                               std::nullopt});
    EvictLeastRecentlyUsed();
  }
  return map;
}

std::vector<std::string> TaskMapCache::Signatures() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [key, pending] : maps_) {
    if (!pending.failed && pending.future.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      out.push_back(key.substr(0, key.find('\n')));
    }
  }
  return out;
}

}  // namespace fg::service
