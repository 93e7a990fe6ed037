#pragma once
/// @file
/// Loads URDF robot and object descriptions (urdfdom) into a ModelBuilder / KinematicModel.
/// Supports revolute, continuous, prismatic, fixed and floating joints, <mimic>, limits,
/// masses and inertias, and collision geometry: sphere, box, cylinder, mesh (STL, OBJ, DAE and
/// whatever else assimp reads). A <collision> whose name starts with "capsule" and holds a
/// cylinder is read as a capsule (sphere-swept segment) of that radius and segment length —
/// URDF has no capsule element, and capsules are the paper's collision primitive.

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "fg/models/kinematic_model.h"

namespace fg::models {

struct UrdfOptions {
  /// Insert six DoF (x, y, z, yaw, pitch, roll) between the parent and the URDF's root link.
  bool floating_base = false;
  /// Body the URDF's root link is attached to (by a fixed joint, or the floating base).
  std::string parent_body = "world";
  /// Pose of the root link (or of the floating base's zero) in the parent body.
  Eigen::Isometry3d X_PR = Eigen::Isometry3d::Identity();
  /// Prepended to every link and joint name, to keep names unique in a multi-URDF scene.
  std::string prefix;
  /// Load only the subtree below this link (e.g. a robot's hand, for grasp sampling);
  /// empty: the whole tree from the URDF's root.
  std::string root_link;
  /// package://NAME/rest resolves to package_dirs[NAME]/rest if NAME is mapped here …
  std::map<std::string, std::string> package_dirs;
  /// … else to DIR/NAME/rest for the first DIR of these (then of $FG_PACKAGE_PATH and
  /// $ROS_PACKAGE_PATH, colon-separated) where that file exists.
  std::vector<std::string> package_search_path;
  /// Read mesh files (false: skip mesh collision shapes, e.g. for kinematics only).
  bool load_meshes = true;
};

/// Adds the URDF at `path` to `builder`.
/// @throws InputError naming the file, the element and the problem: missing file, malformed
/// XML, unknown joint type, a link with two parents (a loop), no root or several roots, no
/// links, a mimic of a missing joint, a missing or unreadable mesh, invalid inertia or limits.
void AddUrdf(const std::string& path, const UrdfOptions& options, ModelBuilder* builder);

/// The same from a URDF document in memory; `source_name` names it in messages and
/// relative mesh paths resolve against `base_dir`.
void AddUrdfString(const std::string& xml, const std::string& source_name,
                   const std::string& base_dir, const UrdfOptions& options,
                   ModelBuilder* builder);

/// Loads one URDF as a model of its own. @throws InputError as AddUrdf.
KinematicModel LoadUrdf(const std::string& path, const UrdfOptions& options = {});

/// Directory of the models shipped with fluentgrasp: $FG_MODELS_DIR if set, else models/ in
/// the source tree it was built from, else (installed, that tree gone) the installed copy,
/// <prefix>/share/fluentgrasp/models.
std::string ModelsDirectory();
/// Path of a shipped URDF by model name: "humanoid", "arm7", "table", "basket", "mug", "box",
/// "cylinder". @throws InputError for an unknown name, listing the known ones.
std::string ModelPath(const std::string& name);
/// The names ModelPath() accepts.
std::vector<std::string> ModelNames();

}  // namespace fg::models
