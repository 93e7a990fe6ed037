#include "fg/service/in_process.h"

#include <exception>

#include "plan_job.h"
#include "scene_cache.h"
#include "task_map_cache.h"
#include "translation.h"

namespace fg::service {

struct InProcessPlanner::Impl {
  // A map given up on by its request (out of time) is finished and stored before the process
  // ends, as the reply says.
  explicit Impl(std::filesystem::path directory)
      : task_maps(std::move(directory), TaskMapCache::OnExit::kFinishBuilds) {}
  SceneCache scenes;
  TaskMapCache task_maps;
  JobRunner runner{&scenes, &task_maps};
};

InProcessPlanner::InProcessPlanner(std::filesystem::path taskmap_directory)
    : impl_(std::make_unique<Impl>(std::move(taskmap_directory))) {}

InProcessPlanner::~InProcessPlanner() = default;

void InProcessPlanner::Plan(idl::PlanRequest* request, idl::PlanReply* reply, const std::string& service_id,
                            const std::function<void(int, double)>& progress,
                            const std::function<bool()>& cancel) {
  const Clock::time_point received = Clock::now();
  const std::string request_id = request->request_id();
  JobOutcome outcome;
  Translation translation = TranslateRequest(request, RequestLimits{}, RequestDefaults{}, received);
  if (translation.status != JobStatus::kSuccess) {
    outcome = Rejection(translation.status, translation.message);
  } else {
    translation.job.accepted = Clock::now();
    planning::ProgressCallback on_iteration;
    if (translation.job.progress && progress) {
      on_iteration = [&](const planning::IterationRecord& r) { progress(r.iteration, r.total); };
    }
    try {
      outcome = impl_->runner.Run(translation.job, cancel, on_iteration);
    } catch (const std::exception& e) {
      outcome = Rejection(JobStatus::kInternalError, std::string("internal error: ") + e.what());
    }
  }
  TranslateReply(outcome, request_id, service_id, reply);
}

std::string InProcessPlanner::AddRobot(const std::string& description_file) {
  auto robot = std::make_shared<const models::RobotDescription>(models::LoadRobotDescription(description_file));
  const std::string name = robot->name;
  impl_->runner.AddRobot(std::move(robot));
  return name;
}

}  // namespace fg::service
