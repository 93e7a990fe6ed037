#pragma once
// The service's wire adapter: fg::idl::PlanRequest → PlanJob (every structural check of a
// request that arrives from the wire), JobOutcome → fg::idl::PlanReply. The only service
// code besides planning_service.cc that sees generated types.

#include <string>

#include "fg/idl/fluentgrasp.h"
#include "plan_job.h"

namespace fg::service {

/// Limits on what a request may carry.
struct RequestLimits {
  int max_string_length = 256;
  int max_objects = 64;
  int max_components = 1000;
  std::uint64_t max_cloud_points = 4'000'000;  ///< 307,200 (640 × 480) fits many times
  /// A cloud's bytes (row_step × height): 4 M points of 64 bytes; a 640 × 480 cloud of 32-byte
  /// points is 9.8 MB.
  std::uint64_t max_cloud_bytes = 256ull << 20;
  double max_time_budget_s = 600.0;
  int max_iterations = 100'000;
  int max_attractors = 100;
  double max_duration_s = 60.0;
  double max_coordinate_m = 1000.0;  ///< |x|, |y|, |z| of object positions and hint points
};

/// Service defaults for the PlanOptions fields left 0 or "".
struct RequestDefaults {
  std::string scenario = "paper-basket";
  std::string placement = "near";
  double time_budget_s = 10.0;
  int max_iterations = 150;
};

struct Translation {
  JobStatus status = JobStatus::kSuccess;  ///< kMalformedRequest or kInvalidOptions on failure
  std::string message;                     ///< names the field, the value and the limit
  PlanJob job;
};

/// Checks a request's structure and converts it. The cloud's bytes are moved out of
/// `request` (a 640 × 480 cloud is megabytes); the rest of it is left as it was. Never throws.
Translation TranslateRequest(idl::PlanRequest* request, const RequestLimits& limits,
                             const RequestDefaults& defaults, Clock::time_point received);

/// The reply for an outcome (request id and service id filled in).
void TranslateReply(const JobOutcome& outcome, const std::string& request_id,
                    const std::string& service_id, idl::PlanReply* reply);

idl::StatusCode ToWire(JobStatus status);

}  // namespace fg::service
