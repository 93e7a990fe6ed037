#pragma once
/// @file
/// Building a task map (paper §II): grasps sampled on the object (grasp_sampler.h), scored by
/// force closure, turned into a TaskMap value and clustered into distinct regions; and finding
/// a map in a store by object signature or building and saving it on a miss.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fg/models/kinematic_model.h"
#include "fg/planning/clustering.h"
#include "fg/planning/grasp_sampler.h"
#include "fg/planning/task_map.h"

namespace fg::planning {

/// What a map's grasps are clustered on (recorded in the map as the counter "cluster_feature").
enum class GraspClusterFeature {
  /// TaskMap::ContactFeatures: where the contacts are and the line their normals leave free.
  kContacts = 1,
  /// The hand pose: the grasp centre grasp_point_H and the hand axis grasp_axis_H as a line.
  kHandPose = 2,
};

/// Clustering of grasps by where and along which line they hold the object (paper §II-B),
/// on the contact feature: Ward linkage, cut in the hierarchy's widest gap (no number of
/// clusters given; scale-free, so the same for any map size), clusters below 10 grasps are
/// outliers. Weights 1 on the contact centroid [m] and 0.15² on the line's projector: a right
/// angle between two lines (projector distance √2) counts as 0.21 m, about one bar of the
/// basket's handle. Measured on the basket (1000 grasps, seed 1): the sampled hand
/// orientations are random, so neither the grasp centre (the U-shaped handle has no gap in
/// position; the corners, touched by half of the grasps, are its densest part) nor a hand
/// axis tells its bars apart; the contacts' line does, and Ward keeps the corners with a bar.
ClusteringOptions DefaultTaskMapClustering();

struct TaskMapBuildOptions {
  GraspSamplerOptions sampler;
  ClusteringOptions clustering = DefaultTaskMapClustering();
  /// kContacts: clustering.weights has 9 entries (or none); kHandPose: 6 (or none).
  GraspClusterFeature cluster_feature = GraspClusterFeature::kContacts;
  /// The grasp centre in the palm frame, where a closed hand holds a bar: the hand's
  /// (HandSpec::grasp_point_H; TaskMapBuildOptionsFor sets it), by default the humanoid's.
  Eigen::Vector3d grasp_point_H = Eigen::Vector3d(0.0, 0.0, 0.035);
  /// The grasp axis in the palm frame: the line a held bar lies along (+y, the axis the
  /// fingers curl around).
  Eigen::Vector3d grasp_axis_H = Eigen::Vector3d::UnitY();
  /// The roll checks kept with the map (TaskMapRollCheck, read by the grasp planner instead of
  /// checking them at its first request): each cluster's best roll_checks_per_cluster
  /// force-closure grasps, closed again by the sampler's model turned by ±roll_check_rad about
  /// grasp_axis_H through grasp_point_H, with soft pads (torsion over
  /// roll_check_torsional_friction_m). The defaults are the grasp planner's. 0 rad: none.
  double roll_check_rad = 0.35;
  int roll_checks_per_cluster = 24;
  double roll_check_torsional_friction_m = 0.005;
  /// HandDigest of the hand the map is for (TaskMapBuildOptionsFor sets it): TaskMapFits
  /// refuses a stored map of another hand of the same name. 0: not checked.
  std::uint64_t hand_digest = 0;
};

/// A fingerprint of the settings that shape a map's samples beyond those TaskMapParameters
/// holds: the sampler's contact tolerance, penetration, retraction and finger steps, attempts
/// and finger coupling, the grasp centre and axis, the roll checks (the bodies sampled are the
/// object's recipe's, which its signature names). < 2⁶³.
std::uint64_t SamplerRecipeDigest(const TaskMapBuildOptions& options);

/// A known object's map recipe: its URDF, the bodies the hand starts in, and its signature
/// ("model:<name>"; perceived objects use perception's signatures instead).
struct ObjectTaskMapSpec {
  std::string name;
  std::string urdf;
  std::string signature;
  std::vector<std::string> sample_bodies;  ///< empty: every body
};

/// The recipe of a model object: "basket" (its handle bars), "mug", "box", "cylinder".
/// @throws InputError naming the known objects for another name.
ObjectTaskMapSpec ModelObjectTaskMapSpec(const std::string& name);
std::vector<std::string> ModelObjectNames();

/// The sampled grasps as a clustered map: every valid sample with its palm pose, quality and
/// contacts; the attempts and rejections by reason as counters.
/// @throws InputError as TaskMap::Create / ClusterTaskMap (e.g. no valid grasp).
TaskMap MakeTaskMap(const HandSpec& hand, const std::string& signature,
                    const GraspSamplingResult& sampling, const TaskMapBuildOptions& options);

/// Samples and clusters the map of a model object. `progress(valid, wanted)` as SampleGrasps.
/// @throws InputError for invalid options, a bad object, or no valid grasp at all.
TaskMap BuildTaskMap(const HandSpec& hand, const ObjectTaskMapSpec& object,
                     const TaskMapBuildOptions& options,
                     const std::function<void(int, int)>& progress = nullptr,
                     const std::function<bool()>& cancel = nullptr);

/// The same for an object given by its collision shapes in its own frame (a perceived volume).
TaskMap BuildTaskMap(const HandSpec& hand, const std::vector<models::Shape>& object_shapes,
                     const std::string& signature, const TaskMapBuildOptions& options,
                     const std::function<void(int, int)>& progress = nullptr,
                     const std::function<bool()>& cancel = nullptr);

/// Where task maps are kept by default: $FLUENTGRASP_TASKMAP_DIR, else
/// $XDG_CACHE_HOME/fluentgrasp/taskmaps, else $HOME/.cache/fluentgrasp/taskmaps, else
/// ./fluentgrasp-taskmaps.
std::filesystem::path DefaultTaskMapDirectory();

/// How a lookup ended.
struct TaskMapLookup {
  bool cache_hit = false;      ///< the store had a trustworthy map
  bool rebuilt = false;        ///< a map was built (miss, or a file that could not be trusted)
  TaskMapStoreStatus load;     ///< the store's answer to the load
  TaskMapStoreStatus save;     ///< the save of a rebuilt map (kOk if none was needed)
  double build_time_ms = 0.0;
};

/// The default build options for `hand`: its grasp centre for the roll checks and the
/// hand-pose feature.
TaskMapBuildOptions TaskMapBuildOptionsFor(const HandSpec& hand);

/// Whether a stored map was built as `options` would build it (seed, sample count, quality and
/// clustering options, the clustering feature, the sampler's hand model); `why` says what differs.
bool TaskMapFits(const TaskMap& map, const TaskMapBuildOptions& options, std::string* why = nullptr);

/// The store's map of `signature` if it has a trustworthy one of `hand` (and, with `expected`,
/// one built as those options would build it); otherwise `build()`, saved to the store (a save
/// failure is reported in lookup->save, the map still returned).
/// @throws what `build` throws; InputError if it returns the map of another signature or hand.
TaskMap FindOrBuildTaskMap(const TaskMapStore& store, const std::string& signature,
                           const std::string& hand_name, const std::function<TaskMap()>& build,
                           TaskMapLookup* lookup, const TaskMapBuildOptions* expected = nullptr);

}  // namespace fg::planning
