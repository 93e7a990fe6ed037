#pragma once
// A simulated tabletop scene for the perception tests: the shipped table with the basket, the
// mug, the box and the cylinder on it at known poses, and the ground truth of each object.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "fg/models/kinematic_model.h"
#include "fg/models/urdf_loader.h"
#include "fg/perception/object_estimate.h"

namespace fg::perception::testing {

struct TrueObject {
  std::string name;
  perception::PrimitiveType primitive = perception::PrimitiveType::kBox;
  /// Centre of the primitive the estimate should find (for the mug: its body, without the
  /// handle; for the basket: the box around walls and handle) [m].
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  /// Its size: footprint long side, short side, height (x ≥ y as ObjectEstimate::dims_m) [m].
  Eigen::Vector3d dims_m = Eigen::Vector3d::Zero();
};

struct TabletopScene {
  models::KinematicModel model;
  std::vector<TrueObject> objects;
  double table_height_m = 0.60;  // the top surface of table.urdf

  const TrueObject& object(const std::string& name) const {
    for (const TrueObject& o : objects) {
      if (o.name == name) return o;
    }
    throw std::out_of_range("no object " + name);
  }
};

/// The table at the world origin (top at z = 0.6) and the four objects on it, each rotated
/// about z by `yaw_offset` in addition to its own yaw. With `floor`, a 4 × 4 m floor slab too.
inline TabletopScene MakeTabletopScene(double yaw_offset = 0.0, bool floor = false) {
  TabletopScene scene;
  models::ModelBuilder builder;
  models::AddUrdf(models::ModelPath("table"), {}, &builder);
  if (floor) {
    models::Body slab;
    slab.name = "floor";
    slab.parent = 0;
    slab.collision.push_back(models::Shape::Box(
        Eigen::Vector3d(4.0, 4.0, 0.02), Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, -0.01))));
    builder.AddBody(slab);
  }
  struct Placement {
    std::string name;
    double x, y, yaw;
  };
  const std::vector<Placement> placements = {{"basket", -0.15, -0.15, -0.2},
                                             {"mug", -0.10, 0.20, 0.5},
                                             {"box", 0.15, -0.20, 0.3},
                                             {"cylinder", 0.20, 0.15, 0.0}};
  for (const Placement& p : placements) {
    models::UrdfOptions options;
    options.parent_body = "table_top";
    options.prefix = p.name + "_";
    options.X_PR = Eigen::Translation3d(p.x, p.y, 0.0) *
                   Eigen::AngleAxisd(p.yaw + yaw_offset, Eigen::Vector3d::UnitZ());
    models::AddUrdf(models::ModelPath(p.name), options, &builder);
    const Eigen::Isometry3d X_WO =
        Eigen::Translation3d(0.0, 0.0, scene.table_height_m) * options.X_PR;
    TrueObject o;
    o.name = p.name;
    if (p.name == "basket") {
      // Walls 0.30 × 0.20 × 0.12, handle bars r 0.012 at y = ±0.10 up to z = 0.312.
      o.primitive = perception::PrimitiveType::kBox;
      o.dims_m = Eigen::Vector3d(0.30, 0.224, 0.312);
      o.center_W = X_WO * Eigen::Vector3d(0.0, 0.0, 0.156);
    } else if (p.name == "mug") {
      o.primitive = perception::PrimitiveType::kCylinder;  // its body: r 0.04, h 0.10
      o.dims_m = Eigen::Vector3d(0.08, 0.08, 0.10);
      o.center_W = X_WO * Eigen::Vector3d(0.0, 0.0, 0.05);
    } else if (p.name == "box") {
      o.primitive = perception::PrimitiveType::kBox;
      o.dims_m = Eigen::Vector3d(0.10, 0.06, 0.16);
      o.center_W = X_WO * Eigen::Vector3d(0.0, 0.0, 0.08);
    } else {
      o.primitive = perception::PrimitiveType::kCylinder;
      o.dims_m = Eigen::Vector3d(0.07, 0.07, 0.20);
      o.center_W = X_WO * Eigen::Vector3d(0.0, 0.0, 0.10);
    }
    scene.objects.push_back(o);
  }
  scene.model = std::move(builder).Build();
  return scene;
}

}  // namespace fg::perception::testing
