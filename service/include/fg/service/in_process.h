#pragma once
/// @file
/// fluentgrasp-service's request pipeline in the caller's process, without DDS: the same
/// checks of the request, scenes, perception of its cloud, task maps, planner and reply as the
/// service gives (for `fluentgrasp plan --local`, whose JSON is then the service's). Takes and
/// gives the wire types (fg::idl).

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "fg/idl/fluentgrasp.h"

namespace fg::service {

class InProcessPlanner {
 public:
  /// `taskmap_directory`: the task-map store; empty = planning::DefaultTaskMapDirectory().
  explicit InProcessPlanner(std::filesystem::path taskmap_directory = {});
  ~InProcessPlanner();
  InProcessPlanner(const InProcessPlanner&) = delete;
  InProcessPlanner& operator=(const InProcessPlanner&) = delete;

  /// The reply to `request` (its cloud's bytes are moved out), as fluentgrasp-service would
  /// send it, its service id `service_id`. `progress(iteration, total cost)` per optimizer
  /// iteration when the request asks for progress; `cancel()`, polled as the service polls a
  /// client's cancel, true stops it (the best motion so far, status cancelled). Never throws
  /// for bad input: the reply carries the error status and names the problem.
  void Plan(idl::PlanRequest* request, idl::PlanReply* reply, const std::string& service_id = "local",
            const std::function<void(int, double)>& progress = nullptr,
            const std::function<bool()>& cancel = nullptr);

  /// Loads a robot description file for requests of the scenario "perceived" (before Plan).
  /// @returns the robot's name. @throws InputError naming what is wrong with the file.
  std::string AddRobot(const std::string& description_file);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fg::service
