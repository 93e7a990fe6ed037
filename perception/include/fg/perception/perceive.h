#pragma once
/// @file
/// The perception pipeline: a point cloud in a sensor frame, with the sensor's pose in the
/// world, to the support plane (the table, also as a collision box), the objects standing on
/// it with their volume estimates, the chosen target, and an OctoMap of every other point
/// (the obstacles, usable as an octree body by fg::models::CollisionModel).
///
/// Steps, in order (each configurable in PerceptionOptions):
///  1. NaN/Inf removal and the sensor-to-world transform;
///  2. the workspace crop box (world frame);
///  3. voxel down-sampling (centroid per occupied voxel; every input point remembers its voxel,
///     so estimates can use the full-resolution points);
///  4. statistical outlier removal on the voxels (k-d tree by nanoflann, or PCL's);
///  5. the support plane by RANSAC (PCL), optionally constrained to a direction; its extent is
///     the 2-D convex hull of its inliers, its normal points to the sensor's side;
///  6. what stands on the plane: voxels between object_min_height_m and object_max_height_m
///     above it whose projection is inside the plane's extent, split by Euclidean clustering
///     (nanoflann or PCL); a cluster whose centre lies in a larger one's footprint, or that
///     floats above the plane next to one, is merged into it; an object overhanging the
///     plane's edge keeps the part beyond it (voxels up to overhang_m outside the extent,
///     connected to the object, grow it);
///  7. the target: the cluster nearest the hint point if one is given, else the largest;
///  8. per object an estimate (object_estimate.h) and a signature (signature.h);
///  9. the obstacle OctoMap of all voxels that are neither the target nor the plane (the plane
///     includes the layer up to object_min_height_m above it, within its extent).
/// Single-threaded. PCL never appears in this interface.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fg/models/kinematic_model.h"
#include "fg/perception/object_estimate.h"
#include "fg/perception/point_cloud.h"
#include "fg/perception/signature.h"

namespace octomap {
class OcTree;
}  // namespace octomap

namespace fg::perception {

/// Which library answers the neighbour queries of outlier removal and clustering. Both give
/// the same result; nanoflann is several times faster than PCL's FLANN wrapper, which is kept
/// as the reference (and as the benchmark's baseline).
enum class NeighborSearch { kNanoflann, kPcl };
const char* ToString(NeighborSearch search);

struct PerceptionOptions {
  // -- Input limits
  int min_points = 100;        ///< fewer valid points (in the workspace) → kTooFewPoints; ≥ 1
  int max_points = 5'000'000;  ///< more input points → kTooManyPoints; ≥ min_points
  /// [m] all valid points within this of each other → kAllPointsIdentical; ≥ 0
  double identical_tolerance_m = 1e-6;

  // -- Workspace crop box (world frame), inclusive
  bool crop = true;
  Eigen::Vector3d crop_min_W = Eigen::Vector3d::Constant(-5.0);  ///< [m], < crop_max_W
  Eigen::Vector3d crop_max_W = Eigen::Vector3d::Constant(5.0);   ///< [m]

  // -- Voxel grid
  double voxel_size_m = 0.006;  ///< [m] edge of a voxel; 0 disables down-sampling; else > 0

  // -- Statistical outlier removal (on the voxels)
  bool remove_outliers = true;
  int outlier_neighbors = 8;        ///< k of the mean k-nearest-neighbour distance; ≥ 1
  double outlier_stddev_mul = 3.0;  ///< keep mean distance ≤ μ + this · σ; > 0

  // -- Support plane (RANSAC)
  double plane_distance_m = 0.01;  ///< [m] inlier threshold; > 0
  int plane_max_iterations = 300;  ///< [1, 1000000]
  /// Fewer inliers than this fraction of the voxels (or than plane_min_inliers) → kNoPlane;
  /// [0, 1].
  double plane_min_inlier_fraction = 0.1;
  int plane_min_inliers = 100;  ///< ≥ 3
  /// If non-zero: the plane's normal must lie within plane_max_tilt_rad of this direction
  /// (world frame; e.g. +z when the world's z is up). Zero: any plane, the largest wins.
  Eigen::Vector3d plane_axis_W = Eigen::Vector3d::Zero();
  double plane_max_tilt_rad = 0.35;  ///< (0, π/2]
  /// [m] thickness of the table collision box below the plane; > 0
  double table_thickness_m = 0.04;

  // -- Objects on the plane
  double object_min_height_m = 0.012;  ///< [m] above the plane (clear of its inliers); > 0
  double object_max_height_m = 0.6;    ///< [m]; > object_min_height_m
  double cluster_tolerance_m = 0.02;   ///< [m] Euclidean clustering distance; > 0
  int cluster_min_voxels = 30;         ///< smaller clusters are obstacles, not objects; ≥ 4
  int cluster_max_voxels = 200'000;    ///< larger clusters are obstacles, not objects; ≥ min
  /// Merge a cluster into a larger one when its footprint's centre (on the plane) lies in the
  /// larger one's footprint rectangle: parts of one object that the view splits, e.g. the
  /// inner corner of a basket seen over its rim. (So an object inside a basket becomes part of
  /// the basket.)
  bool merge_nested_clusters = true;
  /// A cluster whose lowest point is more than this above the plane does not stand on it (a
  /// handle or a lid seen apart from its body): it joins the nearest standing cluster within
  /// attach_distance_m, else it is an obstacle, not an object. [m] > 0.
  double standing_gap_m = 0.03;
  double attach_distance_m = 0.05;  ///< [m] ≥ 0
  /// An object standing on the plane may reach this far beyond the plane's extent (a pan's
  /// handle, a book over the table's edge): voxels at object heights outside the extent by up
  /// to this much, within cluster_tolerance_m of an object (or of such a voxel), are part of
  /// it; the rest stay obstacles. 0: objects end at the extent. [m] in [0, 1].
  double overhang_m = 0.15;
  NeighborSearch neighbor_search = NeighborSearch::kNanoflann;

  // -- Target and estimates
  /// If set: the target is the object with a point nearest this (world frame [m]) …
  std::optional<Eigen::Vector3d> target_hint_W;
  /// … within this distance [m], else the status is kTargetNotFound; > 0.
  double max_hint_distance_m = 0.2;
  /// Estimate from every input point of an object's voxels (true) or from the voxel
  /// centroids (false).
  bool estimate_full_resolution = true;
  EstimateOptions estimate;
  SignatureOptions signature;

  /// Fill PerceptionResult::labels (one int per input point).
  bool keep_labels = false;

  // -- Obstacle OctoMap
  bool build_octree = true;
  double octree_resolution_m = 0.01;  ///< [m] leaf size; > 0

  /// Checks every field against the ranges above; says which is wrong and why in `why`.
  bool IsValid(std::string* why) const;
};

enum class PerceptionStatus {
  kSuccess,
  kEmptyCloud,          ///< the cloud has no points
  kTooManyPoints,       ///< more points than max_points
  kAllInvalid,          ///< every point is NaN or infinite
  kTooFewPoints,        ///< fewer valid points (or in the crop box) than min_points
  kAllPointsIdentical,  ///< every valid point is the same (within identical_tolerance_m)
  kNoPlane,             ///< no plane with enough inliers
  kNothingOnPlane,      ///< a plane, but no cluster of points standing on it
  kTargetNotFound,      ///< objects, but none near the hint; objects are reported, no target
  kCancelled,           ///< the cancel callback returned true; results so far are kept
};
/// "success", "empty_cloud", "too_many_points", "all_invalid", "too_few_points",
/// "all_points_identical", "no_plane", "nothing_on_plane", "target_not_found", "cancelled".
const char* ToString(PerceptionStatus status);

/// The support plane (the table).
struct SupportPlane {
  bool found = false;
  PlaneEquation plane;  ///< normal toward the sensor's side
  /// Coefficients (a, b, c, d) of a x + b y + c z + d = 0, world frame, (a, b, c) unit.
  Eigen::Vector4d coefficients = Eigen::Vector4d(0, 0, 1, 0);
  /// Minimum-area rectangle of the inliers on the plane: centre (on the plane) [m], its axes
  /// (x along the longer side, z = normal) and side lengths [m].
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  Eigen::Vector2d extent_m = Eigen::Vector2d::Zero();
  /// [m] world z of the rectangle's centre: the table height when the world's z is up.
  double height_m = 0.0;
  /// [m] distance of the sensor from the plane (its height above the table).
  double sensor_height_m = 0.0;
  /// Convex polygon of the inliers on the plane, counter-clockwise seen from the normal.
  std::vector<Eigen::Vector3d> hull_W;
  int num_inliers = 0;  ///< voxels
  /// Box of the rectangle's footprint, table_thickness_m deep, whose top face is the plane:
  /// a collision shape of the world body (X_BS in world).
  models::Shape collision_box;
};

/// Wall-clock time of each step [ms] (single-threaded).
struct PerceptionTimings {
  double filter_transform_crop_ms = 0.0;  ///< steps 1–2
  double voxel_ms = 0.0;
  double outliers_ms = 0.0;
  double plane_ms = 0.0;       ///< RANSAC and the plane's extent
  double clustering_ms = 0.0;  ///< selection above the plane and clustering
  double estimation_ms = 0.0;  ///< all objects' estimates and signatures
  double octree_ms = 0.0;
  double total_ms = 0.0;
};

/// Point counts through the pipeline.
struct PerceptionCounts {
  int input = 0;
  int finite = 0;
  int in_workspace = 0;
  int voxels = 0;
  int after_outliers = 0;
  int plane_inliers = 0;
  int on_plane = 0;         ///< voxels standing on the plane
  int obstacle_voxels = 0;  ///< voxels put into the OctoMap
};

struct PerceptionResult {
  PerceptionStatus status = PerceptionStatus::kEmptyCloud;
  std::string message;
  SupportPlane support;
  std::vector<ObjectEstimate> objects;  ///< largest first
  int target = -1;                      ///< index into objects, -1 if none
  /// Occupied leaves at every voxel that is neither the target's nor the plane's (world
  /// frame); null if not built (build_octree false, or the pipeline stopped before it).
  std::shared_ptr<const octomap::OcTree> obstacles;
  PerceptionCounts counts;
  PerceptionTimings timings;
  /// If PerceptionOptions::keep_labels: per input point (same order as the cloud) the index
  /// of its object, or kLabelPlane, kLabelObstacle, kLabelDiscarded (invalid, outside the crop
  /// box, or an outlier). Empty otherwise, and when the pipeline stopped before clustering.
  std::vector<int> labels;
  static constexpr int kLabelDiscarded = -1;
  static constexpr int kLabelPlane = -2;
  static constexpr int kLabelObstacle = -3;

  bool ok() const { return status == PerceptionStatus::kSuccess; }
  /// The target's estimate. @pre target ≥ 0 (FG_DEMAND).
  const ObjectEstimate& target_object() const;
};

/// Return true to stop; checked between steps.
using CancelCallback = std::function<bool()>;

/// Runs the pipeline on `cloud_S` (sensor frame S) seen from X_WS (sensor in world).
/// Clouds that cannot be interpreted (empty, all NaN, no plane, ...) are statuses, not
/// exceptions; see PerceptionStatus.
/// @throws InputError for invalid options, an inconsistent cloud layout (see
///         PointCloud::IsValid), a non-finite X_WS, or points spanning more than 2²¹ voxels
///         along an axis (only possible with the crop box off or huge).
PerceptionResult Perceive(const PointCloud& cloud_S, const Eigen::Isometry3d& X_WS,
                          const PerceptionOptions& options = {},
                          const CancelCallback& cancel = nullptr);

}  // namespace fg::perception
