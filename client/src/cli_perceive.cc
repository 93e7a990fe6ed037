// `fluentgrasp perceive`: a point cloud file (PCD or PLY) to the support plane and the objects
// standing on it, each with its volume estimate and signature, the target marked (readable
// summary or one JSON object). Exit code 0 only if a target was found.

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "fg/models/error.h"
#include "fg/perception/perceive.h"
#include "fg/perception/signature.h"
#include "json_out.h"

namespace fg::cli {
namespace {

nlohmann::json Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string Fixed(double v, int decimals = 3) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string Triple(const Eigen::Vector3d& v, const char* sep = ", ") {
  return Fixed(v.x()) + sep + Fixed(v.y()) + sep + Fixed(v.z());
}

}  // namespace

void AddPerceiveCommand(CLI::App* app, PerceiveCommand* o) {
  CLI::App* cmd = app->add_subcommand(
      "perceive", "Find the support plane and the objects on it in a point cloud file");
  cmd->add_option("--cloud", o->cloud, "PCD or PLY file, points in the sensor frame")->required();
  cmd->add_option("--hint", o->hint, "X,Y,Z [m] in the world: the target is the object nearest it")
      ->delimiter(',')
      ->expected(3);
  cmd->add_option("--sensor-pose", o->sensor_pose,
                  "x,y,z [m],roll,pitch,yaw [rad] of the sensor in the world, whose z is up: the support plane is "
                  "then one facing +z (within 20 degrees); default: the sensor frame, any plane")
      ->delimiter(',')
      ->expected(6);
  cmd->add_flag("--json", o->json, "Print one JSON object instead of a summary");
}

int RunPerceive(const PerceiveCommand& o) {
  nlohmann::json out;
  out["cloud"] = o.cloud;
  perception::PointCloud cloud;
  perception::PerceptionResult result;
  try {
    FG_THROW_UNLESS(o.hint.empty() || o.hint.size() == 3, "--hint needs X,Y,Z, got ", o.hint.size(),
                    " values");
    FG_THROW_UNLESS(o.sensor_pose.empty() || o.sensor_pose.size() == 6,
                    "--sensor-pose needs x,y,z,roll,pitch,yaw, got ", o.sensor_pose.size(),
                    " values");
    Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
    if (!o.sensor_pose.empty()) {
      X_WS = perception::PoseFromXyzRpy(
          Eigen::Vector3d(o.sensor_pose[0], o.sensor_pose[1], o.sensor_pose[2]),
          Eigen::Vector3d(o.sensor_pose[3], o.sensor_pose[4], o.sensor_pose[5]));
    }
    perception::PerceptionOptions options;
    if (!o.sensor_pose.empty()) options.plane_axis_W = Eigen::Vector3d::UnitZ();  // a wall is no table
    if (!o.hint.empty()) options.target_hint_W = Eigen::Vector3d(o.hint[0], o.hint[1], o.hint[2]);
    cloud = perception::LoadPointCloud(o.cloud);
    result = perception::Perceive(cloud, X_WS, options);
  } catch (const InputError& e) {
    out["status"] = "invalid_input";
    out["message"] = e.what();
    if (o.json) {
      std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    } else {
      std::cerr << "fluentgrasp: " << e.what() << "\n";
    }
    return 1;
  }

  const perception::SupportPlane& plane = result.support;
  out["status"] = perception::ToString(result.status);
  out["message"] = result.message;
  out["width"] = cloud.width;
  out["height"] = cloud.height;
  out["valid_points"] = result.counts.finite;
  out["table_height_m"] = nullptr;  // null: no support plane found
  if (plane.found) {
    out["table_height_m"] = plane.height_m;
    out["plane_normal"] = Json(plane.plane.normal_W);
    out["plane_coefficients"] = {plane.coefficients(0), plane.coefficients(1),
                                 plane.coefficients(2), plane.coefficients(3)};
    out["plane_extent_m"] = {plane.extent_m.x(), plane.extent_m.y()};
    out["sensor_height_m"] = plane.sensor_height_m;
  }
  nlohmann::json objects = nlohmann::json::array();
  for (size_t i = 0; i < result.objects.size(); ++i) {
    const perception::ObjectEstimate& e = result.objects[i];
    objects.push_back({{"center_m", Json(e.center_W)},
                       {"dims_m", Json(e.dims_m)},
                       {"primitive", perception::ToString(e.primitive.type)},
                       {"residual_m", e.primitive.rms_residual_m},
                       {"box_dims_m", Json(e.box.size_m)},
                       {"points", e.num_points},
                       {"signature", e.signature},
                       {"target", static_cast<int>(i) == result.target}});
    if (e.alternative) {  // a close choice: another view may take the other primitive
      objects.back()["alternative"] = {{"primitive", perception::ToString(e.alternative->type)},
                                       {"center_m", Json(e.alternative->X_WP.translation())},
                                       {"dims_m", Json(e.alternative->size_m)},
                                       {"residual_m", e.alternative->rms_residual_m},
                                       {"signature", perception::ComputeSignature(e.alternative->type, e.alternative->size_m).key}};
    }
  }
  out["objects"] = objects;
  if (result.target >= 0) out["target"] = result.target;
  out["obstacle_voxels"] = result.counts.obstacle_voxels;
  out["time_ms"] = result.timings.total_ms;
  if (o.json) {
    std::cout << out.dump(-1, ' ', false, fg::cli::kReplaceInvalidUtf8) << "\n";
    return result.ok() ? 0 : 1;
  }

  std::cout << "cloud " << o.cloud << ": " << cloud.width << " × " << cloud.height
            << (cloud.organized() ? " organized" : "") << ", " << result.counts.finite
            << " valid points\n";
  if (plane.found) {
    std::cout << "  support plane: height " << Fixed(plane.height_m) << " m, normal ("
              << Triple(plane.plane.normal_W) << "), extent " << Fixed(plane.extent_m.x(), 2)
              << " × " << Fixed(plane.extent_m.y(), 2) << " m, sensor "
              << Fixed(plane.sensor_height_m, 2) << " m above it\n";
  }
  if (!result.objects.empty()) {
    std::cout << "  " << result.objects.size() << " object(s) on it:\n";
    for (size_t i = 0; i < result.objects.size(); ++i) {
      const perception::ObjectEstimate& e = result.objects[i];
      std::cout << (static_cast<int>(i) == result.target ? "  * " : "    ")
                << perception::ToString(e.primitive.type) << " at (" << Triple(e.center_W)
                << ") m, " << Triple(e.dims_m, " × ") << " m, " << e.num_points << " points, "
                << e.signature << (static_cast<int>(i) == result.target ? "  (target)" : "")
                << (e.alternative ? std::string("; nearly a ") + perception::ToString(e.alternative->type) : "")
                << "\n";
    }
    std::cout << "  obstacles: " << result.counts.obstacle_voxels << " voxels in the OctoMap; "
              << Fixed(result.timings.total_ms, 0) << " ms\n";
  }
  if (!result.ok()) {
    std::cerr << "fluentgrasp: " << perception::ToString(result.status) << ": " << result.message
              << "\n";
    return 1;
  }
  return 0;
}

}  // namespace fg::cli
