#pragma once
// fluentgrasp-robot-sim's application object: one DDS participant that publishes the robot's
// state at its control rate and its head camera's clouds, executes the plans it is sent
// (Executor) and answers each with an ExecutionReport. The wire types stay in robot_sim.cc.

#include <atomic>
#include <memory>
#include <string>

#include "executor.h"

namespace fg::robot_sim {

struct RobotSimOptions {
  std::string scenario = "paper-basket";
  std::string placement = "near";  ///< "near", "far", "left"
  int domain_id = 0;               ///< [0, 232]
  std::string profile_file;        ///< Fast DDS XML profiles; "" = none
  std::string participant_profile; ///< "" = "fluentgrasp" with a profile file
  double rate_hz = 100.0;          ///< RobotState while idle, (0, 1000]
  double camera_hz = 1.0;          ///< clouds per second, [0, 30]; 0 = no camera
  /// Execution speed: 1 = real time, k > 1 = k times faster, 0 = as fast as it computes.
  double speed = 1.0;
  int exit_after = 0;    ///< exit after this many executions answered (not busy rejections), ≥ 0; 0 = never
  bool reset = true;     ///< back to the start posture (looking at the object) after each execution
  bool json = false;     ///< one JSON object per report on stdout instead of a line
  double liveliness_lease_s = 1.0;  ///< of the report writer [s], (0, 60]
  ExecutorOptions executor;
  bool IsValid(std::string* why) const;
};

/// What SaveCameraView wrote.
struct CameraView {
  int points = 0;         ///< finite points in the file
  std::vector<std::string> dof_names;  ///< the head coordinates the view was taken at
  std::vector<double> q;               ///< and their values [rad]
};

/// One camera cloud of `scenario` at `placement` from the robot's start posture (the head turned
/// to the object, as the robot-sim starts), written to `path` (PCD, or PLY if it ends in .ply)
/// in the camera frame: the file `fluentgrasp plan --cloud` takes.
/// @throws InputError for an unknown scenario or placement, a robot without a camera, or a file
///         that cannot be written.
CameraView SaveCameraView(const std::string& scenario, const std::string& placement, const std::string& path);

class RobotSim {
 public:
  /// @throws InputError for invalid options, an unknown scenario or placement, or profiles
  ///         that cannot be loaded; std::runtime_error if a DDS entity cannot be created.
  explicit RobotSim(RobotSimOptions options);
  ~RobotSim();
  RobotSim(const RobotSim&) = delete;
  RobotSim& operator=(const RobotSim&) = delete;

  /// Publishes and executes until `stop` is set (checked every control step) or exit_after
  /// reports were sent. @returns 0, or 1 if an execution threw (a bug; reported as a failure).
  int Run(const std::atomic<bool>& stop);

  const std::string& robot() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fg::robot_sim
