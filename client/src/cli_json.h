#pragma once
// JSON parts that more than one `fluentgrasp` command prints.

#include <nlohmann/json.hpp>

#include "fg/client/planning_client.h"

namespace fg::cli {

/// The service's perception of a request's cloud (`perception` of plan and execute --json).
inline nlohmann::json PerceptionJson(const client::PerceptionReport& p) {
  return {{"status", p.status},
          {"message", p.message},
          {"table_height_m", p.table_height_m},
          {"num_objects", p.num_objects},
          {"target_found", p.target_found},
          {"target_primitive", p.target_primitive},
          {"target_center_m", {p.target_center_W.x(), p.target_center_W.y(), p.target_center_W.z()}},
          {"target_dims_m", {p.target_dims_m.x(), p.target_dims_m.y(), p.target_dims_m.z()}},
          {"target_signature", p.target_signature},
          {"target_alternative_signature", p.target_alternative_signature},
          {"target_offset_m", p.target_offset_m},
          {"obstacle_voxels", p.obstacle_voxels},
          {"unmodelled_voxels", p.unmodelled_voxels},
          {"time_ms", p.time_ms}};
}

}  // namespace fg::cli
