#pragma once
/// @file
/// fluentgrasp-service as a library: one DDS participant that answers PlanRequests with
/// PlanReplies (correlated by the request's sample identity and its request id), publishes
/// PlanProgress per optimizer iteration and a ServiceStatus heartbeat with AUTOMATIC
/// liveliness. Requests are planned by a pool of worker threads behind a bounded queue; a
/// full queue answers "busy". No DDS or wire type appears in this header.

#include <atomic>
#include <memory>
#include <filesystem>
#include <string>
#include <vector>

namespace fg::service {

struct ServiceOptions {
  int domain_id = 0;  ///< DDS domain id, [0, 232]
  /// Fast DDS XML profiles to load in addition to FASTRTPS_DEFAULT_PROFILES_FILE; "" = none.
  std::string profile_file;
  /// Participant profile to create the participant from; "" = "fluentgrasp" when
  /// profile_file is given (the name every file in deploy/profiles uses), else the default
  /// participant QoS (the default profile of FASTRTPS_DEFAULT_PROFILES_FILE, if any).
  std::string participant_profile;
  int workers = 0;                   ///< planning threads, [0, 256]; 0 = the number of cores
  int queue_capacity = 16;           ///< requests waiting for a worker, [1, 100000]
  double heartbeat_period_s = 0.25;  ///< ServiceStatus period [s], (0, liveliness_lease_s / 2]
  double liveliness_lease_s = 1.0;   ///< AUTOMATIC liveliness lease of the writers [s], (0, 60]
  double max_time_budget_s = 600.0;  ///< the largest time budget a request may ask for [s], > 0
  std::string instance_id;           ///< "" = "<host>-<pid>-<random hex>"
  bool verbose = false;              ///< one line per request on stderr
  /// The task-map store (one file per object signature); "" = $FLUENTGRASP_TASKMAP_DIR or
  /// ~/.cache/fluentgrasp/taskmaps. Maps missing from it are built on first use and saved.
  std::string taskmap_directory;
  /// Scenes to load before serving, "scenario/placement" (e.g. "paper-basket/near"): the robot
  /// and scene models are built and their objects' task maps loaded from the store (or built
  /// and saved), so the first requests find them cached.
  std::vector<std::string> preload;
  /// Robot description files (models/robot_description.h) for requests of the scenario
  /// "perceived"; a file that does not load stops the service's start with its error.
  std::vector<std::string> robot_files;

  /// @returns false and says why if a field is out of range.
  bool IsValid(std::string* why) const;
};

class PlanningService {
 public:
  /// Creates the participant, the topics and endpoints, and starts the workers; from here on
  /// requests are answered.
  /// @throws InputError if the options are invalid or the profile file or participant
  ///         profile cannot be loaded; std::runtime_error if a DDS entity cannot be created.
  /// `stop` (optional, e.g. set by a signal handler) ends the preload early: the maps not
  /// loaded yet are loaded or built on first use instead.
  explicit PlanningService(ServiceOptions options, const std::atomic<bool>* stop = nullptr);
  /// Stops: queued requests are answered "shutting_down", running ones are cancelled (and
  /// answered "cancelled" with their best so far), then the participant is deleted.
  ~PlanningService();
  PlanningService(const PlanningService&) = delete;
  PlanningService& operator=(const PlanningService&) = delete;

  /// Publishes the heartbeat every heartbeat_period_s until `stop` becomes true (polled at
  /// least every 50 ms; a signal handler may set it), then shuts down as the destructor does.
  void Run(const std::atomic<bool>& stop);

  const std::string& instance_id() const;
  int workers() const;
  /// The task-map store it reads and writes.
  const std::filesystem::path& taskmap_directory() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fg::service
