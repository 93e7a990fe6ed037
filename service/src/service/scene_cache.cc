#include "scene_cache.h"

#include <cstdio>
#include <filesystem>
#include <functional>

#include "fg/models/error.h"

namespace fg::service {
namespace {

// Exact and unique: the pose as 17-digit decimals.
std::string PoseKey(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
                X.translation().x(), X.translation().y(), X.translation().z(), q.x(), q.y(), q.z(),
                q.w());
  return buffer;
}

}  // namespace

SceneCache::SceneCache(std::size_t capacity) : capacity_(capacity) { FG_DEMAND(capacity >= 1); }

SceneCache::Entry SceneCache::Get(const std::string& scenario, const std::string& placement,
                                  const std::vector<ObjectPlacement>& objects) {
  const std::string base_key = scenario + "/" + placement;
  if (objects.empty()) {
    return GetByKey(base_key, [&] { return models::MakeScenario(scenario, placement); });
  }
  std::string key = base_key;
  for (const ObjectPlacement& o : objects) key += " " + o.name + "@" + PoseKey(o.X_WO);
  return GetByKey(key, [&] {
    const Entry base =
        GetByKey(base_key, [&] { return models::MakeScenario(scenario, placement); });
    models::Scenario moved = *base.scenario;
    for (const ObjectPlacement& o : objects) {
      const int body = moved.model.FindBody(o.name);
      std::string movable;
      for (int b = 1; b < moved.model.num_bodies(); ++b) {
        const models::Body& candidate = moved.model.body(b);
        if (candidate.parent == 0 && candidate.joint_type == models::JointType::kFixed) {
          movable += (movable.empty() ? "" : ", ") + candidate.name;
        }
      }
      FG_THROW_UNLESS(body > 0, "unknown object \"", o.name, "\" in scenario ", scenario,
                      " (objects: ", movable, ")");
      const models::Body& b = moved.model.body(body);
      FG_THROW_UNLESS(b.parent == 0 && b.joint_type == models::JointType::kFixed, "body \"", o.name,
                      "\" is not an object fixed to the world (objects: ", movable, ")");
      if (body == moved.object) {
        // The reference grasp turns with the object. On a bar through the object's vertical
        // axis (the basket's handle): its axis along the bar, its approach the scenario's (from
        // the robot's side) made perpendicular to it — or from above where the bar points
        // along it. At a point off that axis (the arm7's, before an object's face): the whole
        // grasp turns with the object, the point with it (its point is in O already).
        const Eigen::Matrix3d turn = o.X_WO.linear() * b.X_PJ.linear().transpose();
        models::ReferenceGrasp& g = moved.reference_grasp;
        const Eigen::Vector3d p_W_offset = b.X_PJ.linear() * g.p_O;  // from the object's origin
        const bool on_axis = p_W_offset.head<2>().norm() < 0.01;
        g.axis_W = (turn * g.axis_W).normalized();
        if (!on_axis) {
          g.approach_W = (turn * g.approach_W).normalized();
        } else {
          const Eigen::Vector3d choices[] = {g.approach_W, -Eigen::Vector3d::UnitZ(), turn * g.approach_W};
          for (const Eigen::Vector3d& from : choices) {
            const Eigen::Vector3d across = from - from.dot(g.axis_W) * g.axis_W;
            if (across.norm() > 0.3) {
              g.approach_W = across.normalized();
              break;
            }
          }
        }
      }
      moved.model = moved.model.WithFixedJointPose(o.name, o.X_WO);
    }
    return moved;
  });
}

SceneCache::Entry SceneCache::GetByKey(const std::string& key,
                                       const std::function<models::Scenario()>& build) {
  std::promise<std::shared_ptr<const models::Scenario>> promise;
  Future future;
  bool builder = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = slots_.find(key);
    if (it != slots_.end()) {
      order_.splice(order_.begin(), order_, it->second.position);
      future = it->second.future;
    } else {
      builder = true;
      future = promise.get_future().share();
      order_.push_front(key);
      slots_[key] = Slot{future, order_.begin()};
      // Drop the least recently used scenes that are built; one being built stays.
      auto last = std::prev(order_.end());
      while (slots_.size() > capacity_ && last != order_.begin()) {
        const auto previous = std::prev(last);
        const auto slot = slots_.find(*last);
        if (slot->second.future.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
          slots_.erase(slot);
          order_.erase(last);
        }
        last = previous;
      }
    }
  }
  if (builder) {
    try {
      promise.set_value(std::make_shared<const models::Scenario>(build()));
    } catch (...) {
      // Not cached: the next request for this scene tries again (and gets the same message).
      promise.set_exception(std::current_exception());
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = slots_.find(key);
      if (it != slots_.end()) {
        order_.erase(it->second.position);
        slots_.erase(it);
      }
    }
  }
  return {future.get(), !builder};  // rethrows the builder's exception
}

std::vector<std::string> SceneCache::Keys() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> keys;
  for (const std::string& key : order_) {
    const auto it = slots_.find(key);
    if (it != slots_.end() &&
        it->second.future.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      keys.push_back(key);
    }
  }
  return keys;
}

std::string RobotName(const models::Scenario& scenario) {
  if (scenario.robot_urdfs.empty()) return "";
  return std::filesystem::path(scenario.robot_urdfs.front()).stem().string();
}

}  // namespace fg::service
