#include "fg/perception/perceive.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "fg/models/error.h"
#include "neighbors.h"
#include "pcl_steps.h"
#include "voxel_grid.h"

namespace fg::perception {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string Fmt(double v, int precision = 4) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

std::string Vec(const Eigen::Vector3d& v) {
  return "(" + Fmt(v.x()) + ", " + Fmt(v.y()) + ", " + Fmt(v.z()) + ")";
}

// Labels of the voxels after outlier removal (as PerceptionResult::labels).
constexpr int kOutlier = PerceptionResult::kLabelDiscarded;
constexpr int kPlane = PerceptionResult::kLabelPlane;
constexpr int kOther = PerceptionResult::kLabelObstacle;  // neither plane nor object

// Whether q is inside (or on) the counter-clockwise convex polygon.
bool InsideConvex(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q) {
  if (polygon.size() < 3) return false;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    const Eigen::Vector2d e = b - a, w = q - a;
    if (e.x() * w.y() - e.y() * w.x() < 0.0) return false;
  }
  return true;
}

// Distance from q to the counter-clockwise convex polygon (0 inside or on it).
double DistanceToConvex(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q) {
  if (InsideConvex(polygon, q)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d e = polygon[(i + 1) % polygon.size()] - a;
    const double s = e.squaredNorm() > 0.0 ? std::clamp((q - a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (a + s * e - q).norm());
  }
  return best;
}

// Grows each cluster by the candidate points connected to it (a chain of steps of at most
// `tolerance`, breadth first from the clusters' points): each candidate joins the cluster it
// is reached from first. `points` holds the clusters' points and then the candidates, from
// index `first_candidate`; the candidates reached are appended to their clusters.
void GrowClusters(const std::vector<Eigen::Vector3f>& points, int first_candidate, double tolerance,
                  std::vector<std::vector<int>>* clusters) {
  const int n = static_cast<int>(points.size());
  if (first_candidate >= n) return;
  auto cell_of = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector3f c = (p / static_cast<float>(tolerance)).array().floor();
    return std::array<int, 3>{static_cast<int>(c.x()), static_cast<int>(c.y()), static_cast<int>(c.z())};
  };
  struct CellHash {
    size_t operator()(const std::array<int, 3>& c) const {
      return (static_cast<size_t>(c[0]) * 73856093u) ^ (static_cast<size_t>(c[1]) * 19349663u) ^
             (static_cast<size_t>(c[2]) * 83492791u);
    }
  };
  std::unordered_map<std::array<int, 3>, std::vector<int>, CellHash> candidates;  // cell → candidate indices
  for (int i = first_candidate; i < n; ++i) candidates[cell_of(points[i])].push_back(i);
  std::vector<int> owner(points.size(), -1);
  std::deque<int> queue;
  for (size_t k = 0; k < clusters->size(); ++k) {
    for (const int i : (*clusters)[k]) {
      owner[i] = static_cast<int>(k);
      queue.push_back(i);
    }
  }
  const float tol2 = static_cast<float>(tolerance * tolerance);
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop_front();
    const std::array<int, 3> c = cell_of(points[i]);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = candidates.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == candidates.end()) continue;
          for (const int j : it->second) {
            if (owner[j] >= 0 || (points[j] - points[i]).squaredNorm() > tol2) continue;
            owner[j] = owner[i];
            (*clusters)[owner[i]].push_back(j);
            queue.push_back(j);
          }
        }
      }
    }
  }
}

// Least distance between a point of cluster a and a point of cluster b, or a value ≥ bound
// when it is surely not below `bound`. Brute force on at most ~400 × 4000 pairs (evenly
// subsampled), after a bounding-box test.
double ClusterDistance(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& a,
                       const std::vector<int>& b, double bound) {
  auto box = [&](const std::vector<int>& c, Eigen::Vector3f* lo, Eigen::Vector3f* hi) {
    *lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
    *hi = -*lo;
    for (int i : c) {
      *lo = lo->cwiseMin(points[i]);
      *hi = hi->cwiseMax(points[i]);
    }
  };
  Eigen::Vector3f lo_a, hi_a, lo_b, hi_b;
  box(a, &lo_a, &hi_a);
  box(b, &lo_b, &hi_b);
  const Eigen::Vector3f gap = (lo_a - hi_b).cwiseMax(lo_b - hi_a).cwiseMax(Eigen::Vector3f::Zero());
  if (gap.norm() >= bound) return gap.norm();
  const size_t stride_a = std::max<size_t>(1, a.size() / 400);
  const size_t stride_b = std::max<size_t>(1, b.size() / 4000);
  float best = std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < a.size(); i += stride_a) {
    for (size_t j = 0; j < b.size(); j += stride_b) {
      best = std::min(best, (points[a[i]] - points[b[j]]).squaredNorm());
    }
  }
  return std::sqrt(best);
}

// Whether q lies in the rectangle.
bool InsideRectangle(const Rectangle2D& r, const Eigen::Vector2d& q) {
  const Eigen::Vector2d d = q - r.center;
  const Eigen::Vector2d perp(-r.axis.y(), r.axis.x());
  return std::abs(d.dot(r.axis)) <= 0.5 * r.size.x() && std::abs(d.dot(perp)) <= 0.5 * r.size.y();
}

}  // namespace

const char* ToString(NeighborSearch search) {
  switch (search) {
    case NeighborSearch::kNanoflann:
      return "nanoflann";
    case NeighborSearch::kPcl:
      return "pcl";
  }
  return "unknown";
}

const char* ToString(PerceptionStatus status) {
  switch (status) {
    case PerceptionStatus::kSuccess:
      return "success";
    case PerceptionStatus::kEmptyCloud:
      return "empty_cloud";
    case PerceptionStatus::kTooManyPoints:
      return "too_many_points";
    case PerceptionStatus::kAllInvalid:
      return "all_invalid";
    case PerceptionStatus::kTooFewPoints:
      return "too_few_points";
    case PerceptionStatus::kAllPointsIdentical:
      return "all_points_identical";
    case PerceptionStatus::kNoPlane:
      return "no_plane";
    case PerceptionStatus::kNothingOnPlane:
      return "nothing_on_plane";
    case PerceptionStatus::kTargetNotFound:
      return "target_not_found";
    case PerceptionStatus::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

bool PerceptionOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (min_points < 1) return fail("min_points must be ≥ 1, got " + std::to_string(min_points));
  if (max_points < min_points) {
    return fail("max_points must be ≥ min_points (" + std::to_string(min_points) + "), got " +
                std::to_string(max_points));
  }
  if (!(identical_tolerance_m >= 0.0) || !std::isfinite(identical_tolerance_m)) {
    return fail("identical_tolerance_m must be finite and ≥ 0, got " + Fmt(identical_tolerance_m));
  }
  if (crop) {
    if (!crop_min_W.allFinite() || !crop_max_W.allFinite() ||
        !(crop_min_W.array() < crop_max_W.array()).all()) {
      return fail("crop box must be finite with crop_min_W < crop_max_W, got " + Vec(crop_min_W) +
                  " .. " + Vec(crop_max_W));
    }
  }
  if (!(voxel_size_m >= 0.0) || !std::isfinite(voxel_size_m)) {
    return fail("voxel_size_m must be 0 (off) or > 0, got " + Fmt(voxel_size_m));
  }
  if (outlier_neighbors < 1) {
    return fail("outlier_neighbors must be ≥ 1, got " + std::to_string(outlier_neighbors));
  }
  if (!positive(outlier_stddev_mul)) {
    return fail("outlier_stddev_mul must be > 0, got " + Fmt(outlier_stddev_mul));
  }
  if (!positive(plane_distance_m)) {
    return fail("plane_distance_m must be > 0, got " + Fmt(plane_distance_m));
  }
  // (PCL's RANSAC counts up to ten times the iterations in an int.)
  if (plane_max_iterations < 1 || plane_max_iterations > 1000000) {
    return fail("plane_max_iterations must be in [1, 1000000], got " + std::to_string(plane_max_iterations));
  }
  if (!(plane_min_inlier_fraction >= 0.0 && plane_min_inlier_fraction <= 1.0)) {
    return fail("plane_min_inlier_fraction must be in [0, 1], got " +
                Fmt(plane_min_inlier_fraction));
  }
  if (plane_min_inliers < 3) {
    return fail("plane_min_inliers must be ≥ 3, got " + std::to_string(plane_min_inliers));
  }
  if (!plane_axis_W.allFinite()) return fail("plane_axis_W must be finite");
  if (!(plane_max_tilt_rad > 0.0 && plane_max_tilt_rad <= M_PI / 2)) {
    return fail("plane_max_tilt_rad must be in (0, π/2], got " + Fmt(plane_max_tilt_rad));
  }
  if (!positive(table_thickness_m)) {
    return fail("table_thickness_m must be > 0, got " + Fmt(table_thickness_m));
  }
  if (!positive(object_min_height_m)) {
    return fail("object_min_height_m must be > 0, got " + Fmt(object_min_height_m));
  }
  if (!(object_max_height_m > object_min_height_m) || !std::isfinite(object_max_height_m)) {
    return fail("object_max_height_m must be finite and > object_min_height_m, got " +
                Fmt(object_max_height_m));
  }
  if (!positive(standing_gap_m)) {
    return fail("standing_gap_m must be > 0, got " + Fmt(standing_gap_m));
  }
  if (!(attach_distance_m >= 0.0) || !std::isfinite(attach_distance_m)) {
    return fail("attach_distance_m must be finite and ≥ 0, got " + Fmt(attach_distance_m));
  }
  if (!(overhang_m >= 0.0 && overhang_m <= 1.0)) {
    return fail("overhang_m must be in [0, 1], got " + Fmt(overhang_m));
  }
  if (!positive(cluster_tolerance_m)) {
    return fail("cluster_tolerance_m must be > 0, got " + Fmt(cluster_tolerance_m));
  }
  // (An object's shape is estimated from at least 4 points.)
  if (cluster_min_voxels < 4) {
    return fail("cluster_min_voxels must be ≥ 4, got " + std::to_string(cluster_min_voxels));
  }
  if (cluster_max_voxels < cluster_min_voxels) {
    return fail("cluster_max_voxels must be ≥ cluster_min_voxels, got " +
                std::to_string(cluster_max_voxels));
  }
  if (target_hint_W && !target_hint_W->allFinite()) {
    return fail("target_hint_W must be finite, got " + Vec(*target_hint_W));
  }
  if (!positive(max_hint_distance_m)) {
    return fail("max_hint_distance_m must be > 0, got " + Fmt(max_hint_distance_m));
  }
  if (!positive(octree_resolution_m)) {
    return fail("octree_resolution_m must be > 0, got " + Fmt(octree_resolution_m));
  }
  // OctoMap's 16-bit keys reach ±32768 cells from the origin; beyond, a point is dropped.
  if (crop && 32768.0 * octree_resolution_m < std::max(crop_min_W.cwiseAbs().maxCoeff(), crop_max_W.cwiseAbs().maxCoeff())) {
    return fail("octree_resolution_m " + Fmt(octree_resolution_m) + " reaches " + Fmt(32768.0 * octree_resolution_m) +
                " m from the origin, less than the crop box's " +
                Fmt(std::max(crop_min_W.cwiseAbs().maxCoeff(), crop_max_W.cwiseAbs().maxCoeff())) + " m");
  }
  if (!estimate.IsValid(why)) return false;
  if (!signature.IsValid(why)) return false;
  return true;
}

const ObjectEstimate& PerceptionResult::target_object() const {
  FG_DEMAND(target >= 0 && target < static_cast<int>(objects.size()));
  return objects[target];
}

PerceptionResult Perceive(const PointCloud& cloud_S, const Eigen::Isometry3d& X_WS,
                          const PerceptionOptions& options, const CancelCallback& cancel) {
  const Clock::time_point t_start = Clock::now();
  std::string why;
  FG_THROW_UNLESS(options.IsValid(&why), "Perceive: invalid options: ", why);
  FG_THROW_UNLESS(cloud_S.IsValid(&why), "Perceive: invalid cloud: ", why);
  FG_THROW_UNLESS(X_WS.matrix().allFinite(), "Perceive: the sensor pose X_WS is not finite");

  PerceptionResult r;
  auto finish = [&](PerceptionStatus status, std::string message) -> PerceptionResult {
    r.status = status;
    r.message = std::move(message);
    r.timings.total_ms = MsSince(t_start);
    return std::move(r);
  };
  auto cancelled = [&]() { return cancel && cancel(); };

  // ---- 1–2. Finite points, to the world, into the crop box -------------------------------
  Clock::time_point t0 = Clock::now();
  const int n = cloud_S.size();
  r.counts.input = n;
  if (n == 0) return finish(PerceptionStatus::kEmptyCloud, "the cloud has no points");
  if (n > options.max_points) {
    return finish(PerceptionStatus::kTooManyPoints,
                  "the cloud has " + std::to_string(n) +
                      " points, more than max_points = " + std::to_string(options.max_points));
  }
  const Eigen::Matrix3f R_WS = X_WS.linear().cast<float>();
  const Eigen::Vector3f p_WS = X_WS.translation().cast<float>();
  const Eigen::Vector3f crop_lo = options.crop_min_W.cast<float>();
  const Eigen::Vector3f crop_hi = options.crop_max_W.cast<float>();
  std::vector<Eigen::Vector3f> points;  // world frame, in the workspace
  points.reserve(n);
  std::vector<int> input_of_point;  // with keep_labels: the input index of each of `points`
  if (options.keep_labels) input_of_point.reserve(n);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f hi = -lo;
  int finite = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f& p_S = cloud_S.points[i];
    if (!p_S.allFinite()) continue;
    ++finite;
    lo = lo.cwiseMin(p_S);
    hi = hi.cwiseMax(p_S);
    const Eigen::Vector3f p_W = R_WS * p_S + p_WS;
    if (!p_W.allFinite()) continue;  // (a sensor pose beyond float range)
    if (options.crop &&
        ((p_W.array() < crop_lo.array()).any() || (p_W.array() > crop_hi.array()).any())) {
      continue;
    }
    points.push_back(p_W);
    if (options.keep_labels) input_of_point.push_back(i);
  }
  r.counts.finite = finite;
  r.counts.in_workspace = static_cast<int>(points.size());
  r.timings.filter_transform_crop_ms = MsSince(t0);
  if (finite == 0) {
    return finish(PerceptionStatus::kAllInvalid,
                  "all " + std::to_string(n) + " points are NaN or infinite");
  }
  if (finite < options.min_points) {
    return finish(PerceptionStatus::kTooFewPoints, "the cloud has " + std::to_string(finite) +
                                                       " valid points, fewer than min_points = " +
                                                       std::to_string(options.min_points));
  }
  if ((hi - lo).maxCoeff() <= options.identical_tolerance_m) {
    return finish(PerceptionStatus::kAllPointsIdentical, "all " + std::to_string(finite) +
                                                             " valid points are the same point " +
                                                             Vec(lo.cast<double>()));
  }
  if (r.counts.in_workspace < options.min_points) {
    return finish(PerceptionStatus::kTooFewPoints,
                  std::to_string(r.counts.in_workspace) + " points lie in the workspace crop box " +
                      Vec(options.crop_min_W) + " .. " + Vec(options.crop_max_W) +
                      ", fewer than min_points = " + std::to_string(options.min_points));
  }
  if (cancelled()) return finish(PerceptionStatus::kCancelled, "cancelled after the crop box");

  // ---- 3. Voxel grid -------------------------------------------------------------------
  t0 = Clock::now();
  internal::VoxelGrid grid;
  if (options.voxel_size_m > 0.0) {
    internal::VoxelDownsample(points, options.voxel_size_m, &grid);
  } else {
    grid.centroids = points;
    grid.counts.assign(points.size(), 1);
    grid.voxel_of_point.resize(points.size());
    for (size_t i = 0; i < points.size(); ++i) grid.voxel_of_point[i] = static_cast<int>(i);
  }
  const int num_voxels = static_cast<int>(grid.centroids.size());
  r.counts.voxels = num_voxels;
  r.timings.voxel_ms = MsSince(t0);
  if (cancelled()) return finish(PerceptionStatus::kCancelled, "cancelled after the voxel grid");

  // ---- 4. Statistical outlier removal --------------------------------------------------
  t0 = Clock::now();
  std::vector<int> kept;  // voxel indices
  if (options.remove_outliers) {
    kept = options.neighbor_search == NeighborSearch::kPcl
               ? internal::StatisticalOutlierInliers(grid.centroids, options.outlier_neighbors,
                                                     options.outlier_stddev_mul)
               : internal::StatisticalOutlierInliersKdTree(
                     grid.centroids, options.outlier_neighbors, options.outlier_stddev_mul);
  } else {
    kept.resize(num_voxels);
    for (int v = 0; v < num_voxels; ++v) kept[v] = v;
  }
  std::vector<int> label(num_voxels, kOutlier);
  std::vector<Eigen::Vector3f> cloud;  // the kept voxels
  cloud.reserve(kept.size());
  for (int v : kept) {
    label[v] = kOther;
    cloud.push_back(grid.centroids[v]);
  }
  r.counts.after_outliers = static_cast<int>(cloud.size());
  r.timings.outliers_ms = MsSince(t0);
  if (cancelled()) return finish(PerceptionStatus::kCancelled, "cancelled after outlier removal");

  // ---- 5. Support plane ----------------------------------------------------------------
  t0 = Clock::now();
  const internal::PlaneRansac ransac =
      internal::SegmentPlane(cloud, options.plane_distance_m, options.plane_max_iterations,
                             options.plane_axis_W, options.plane_max_tilt_rad);
  const int needed =
      std::max(options.plane_min_inliers,
               static_cast<int>(std::ceil(options.plane_min_inlier_fraction * cloud.size())));
  const int found_inliers = ransac.found ? static_cast<int>(ransac.inliers.size()) : 0;
  if (found_inliers < needed) {
    r.timings.plane_ms = MsSince(t0);
    if (ransac.collinear) {
      return finish(PerceptionStatus::kNoPlane, "no plane: the " + std::to_string(cloud.size()) +
                                                    " voxels lie along one line (or at one point)");
    }
    return finish(PerceptionStatus::kNoPlane,
                  "no plane: the best has " + std::to_string(found_inliers) + " of " +
                      std::to_string(cloud.size()) + " voxels within " +
                      Fmt(options.plane_distance_m) + " m, " + std::to_string(needed) + " needed" +
                      (options.plane_axis_W.squaredNorm() > 0
                           ? " (normal within " + Fmt(options.plane_max_tilt_rad) + " rad of " +
                                 Vec(options.plane_axis_W) + ")"
                           : std::string()));
  }
  SupportPlane& support = r.support;
  {
    Eigen::Vector4d c = ransac.coefficients;
    // Orient the normal to the sensor's side: that is the side the visible objects are on.
    if (c.head<3>().dot(X_WS.translation()) + c(3) < 0.0) c = -c;
    support.found = true;
    support.coefficients = c;
    support.plane.normal_W = c.head<3>();
    support.plane.d = c(3);
    support.num_inliers = found_inliers;
    r.counts.plane_inliers = found_inliers;
    for (int i : ransac.inliers) label[kept[i]] = kPlane;
  }
  const Eigen::Vector3d normal = support.plane.normal_W;
  Eigen::Vector3d e1 =
      normal.cross(std::abs(normal.x()) > 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX())
          .normalized();
  Eigen::Vector3d e2 = normal.cross(e1);
  auto to_uv = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector3d q = p.cast<double>();
    return Eigen::Vector2d(e1.dot(q), e2.dot(q));
  };
  auto from_uv = [&](const Eigen::Vector2d& q, double height) -> Eigen::Vector3d {
    return q.x() * e1 + q.y() * e2 + (height - support.plane.d) * normal;
  };
  std::vector<Eigen::Vector2d> plane_hull;
  {
    std::vector<Eigen::Vector2d> uv;
    uv.reserve(ransac.inliers.size());
    for (int i : ransac.inliers) uv.push_back(to_uv(cloud[i]));
    plane_hull = ConvexHull2D(std::move(uv));
    const Rectangle2D rect = MinAreaRectangle(plane_hull);
    Eigen::Vector2d ax = rect.axis, size = rect.size;
    if (size.y() > size.x()) {
      std::swap(size.x(), size.y());
      ax = Eigen::Vector2d(rect.axis.y(), -rect.axis.x());  // keeps (x, y, normal) right-handed
    }
    const Eigen::Vector3d x_W = ax.x() * e1 + ax.y() * e2;
    support.X_WR.linear().col(0) = x_W;
    support.X_WR.linear().col(1) = normal.cross(x_W);
    support.X_WR.linear().col(2) = normal;
    support.X_WR.translation() = from_uv(rect.center, 0.0);
    support.extent_m = size;
    support.height_m = support.X_WR.translation().z();
    support.sensor_height_m = support.plane.SignedDistance(X_WS.translation());
    for (const Eigen::Vector2d& q : plane_hull) support.hull_W.push_back(from_uv(q, 0.0));
    Eigen::Isometry3d X_WT = support.X_WR;
    X_WT.translation() -= 0.5 * options.table_thickness_m * normal;
    support.collision_box =
        models::Shape::Box(Eigen::Vector3d(size.x(), size.y(), options.table_thickness_m), X_WT);
    support.collision_box.name = "support_plane";
  }
  r.timings.plane_ms = MsSince(t0);
  if (cancelled()) return finish(PerceptionStatus::kCancelled, "cancelled after the plane");

  // ---- 6. What stands on the plane, clustered ------------------------------------------
  t0 = Clock::now();
  std::vector<int> above;  // voxel indices
  std::vector<Eigen::Vector3f> above_points;
  std::vector<int> overhang;  // voxels at object heights outside the extent, by ≤ overhang_m
  for (int v : kept) {
    if (label[v] != kOther) continue;
    const double h = support.plane.SignedDistance(grid.centroids[v].cast<double>());
    if (h < -options.plane_distance_m || h > options.object_max_height_m) continue;
    if (!InsideConvex(plane_hull, to_uv(grid.centroids[v]))) {
      if (h > options.object_min_height_m && options.overhang_m > 0.0 &&
          DistanceToConvex(plane_hull, to_uv(grid.centroids[v])) <= options.overhang_m) {
        overhang.push_back(v);
      }
      continue;
    }
    if (h <= options.object_min_height_m) {
      label[v] = kPlane;  // the table's surface layer (e.g. the foot of an object), no obstacle
      continue;
    }
    above.push_back(v);
    above_points.push_back(grid.centroids[v]);
  }
  r.counts.on_plane = static_cast<int>(above.size());
  std::vector<std::vector<int>> clusters =
      options.neighbor_search == NeighborSearch::kPcl
          ? internal::EuclideanClusters(above_points, options.cluster_tolerance_m,
                                        options.cluster_min_voxels, options.cluster_max_voxels)
          : internal::EuclideanClustersKdTree(above_points, options.cluster_tolerance_m,
                                              options.cluster_min_voxels,
                                              options.cluster_max_voxels);
  if (options.merge_nested_clusters && clusters.size() > 1) {
    // Largest first: a cluster whose footprint centre (on the plane) lies in the footprint
    // rectangle of an earlier, larger cluster, and whose heights over the plane reach to within
    // attach_distance_m of that one's, joins it. The centre of an object standing beside
    // another is outside the other's rectangle; a shelf or a lamp well above an object is not
    // part of it (it stays apart, to be an obstacle).
    std::vector<std::vector<Eigen::Vector2d>> hulls;
    std::vector<Rectangle2D> rects;
    std::vector<std::pair<double, double>> heights;  // lowest and highest over the plane
    std::vector<std::vector<int>> merged;
    for (std::vector<int>& c : clusters) {
      std::vector<Eigen::Vector2d> uv;
      uv.reserve(c.size());
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      std::pair<double, double> h{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
      for (int i : c) {
        uv.push_back(to_uv(above_points[i]));
        mean += uv.back();
        const double z = support.plane.SignedDistance(above_points[i].cast<double>());
        h = {std::min(h.first, z), std::max(h.second, z)};
      }
      mean /= static_cast<double>(c.size());
      size_t into = merged.size();
      for (size_t m = 0; m < merged.size(); ++m) {
        const bool near_in_height = h.first <= heights[m].second + options.attach_distance_m &&
                                    heights[m].first <= h.second + options.attach_distance_m;
        if (near_in_height && InsideRectangle(rects[m], mean)) {
          into = m;
          break;
        }
      }
      if (into == merged.size()) {
        merged.push_back(std::move(c));
        hulls.push_back(ConvexHull2D(std::move(uv)));
        rects.push_back(MinAreaRectangle(hulls.back()));
        heights.push_back(h);
      } else {
        merged[into].insert(merged[into].end(), c.begin(), c.end());
        uv.insert(uv.end(), hulls[into].begin(), hulls[into].end());
        hulls[into] = ConvexHull2D(std::move(uv));
        rects[into] = MinAreaRectangle(hulls[into]);
        heights[into] = {std::min(heights[into].first, h.first), std::max(heights[into].second, h.second)};
      }
    }
    clusters = std::move(merged);
    std::stable_sort(clusters.begin(), clusters.end(),
                     [](const auto& a, const auto& b) { return a.size() > b.size(); });
  }
  std::vector<std::vector<int>> floating;  // clusters that neither stand nor attach
  {
    // Clusters that float above the plane join the nearest standing one, or are obstacles.
    const size_t m = clusters.size();
    std::vector<bool> standing(m);
    for (size_t k = 0; k < m; ++k) {
      double lowest = std::numeric_limits<double>::infinity();
      for (int i : clusters[k]) {
        lowest = std::min(lowest, support.plane.SignedDistance(above_points[i].cast<double>()));
      }
      standing[k] = lowest <= options.standing_gap_m;
    }
    std::vector<std::vector<int>> kept_clusters;
    floating.clear();
    std::vector<int> index_of(m, -1);
    for (size_t k = 0; k < m; ++k) {
      if (standing[k]) {
        index_of[k] = static_cast<int>(kept_clusters.size());
        kept_clusters.push_back(clusters[k]);
      }
    }
    for (size_t k = 0; k < m; ++k) {
      if (standing[k]) continue;
      double best = std::numeric_limits<double>::infinity();
      int into = -1;
      for (size_t j = 0; j < m; ++j) {
        if (!standing[j]) continue;
        const double d = ClusterDistance(above_points, clusters[k], clusters[j], best);
        if (d < best) {
          best = d;
          into = index_of[j];
        }
      }
      if (into >= 0 && best <= options.attach_distance_m) {
        std::vector<int>& target = kept_clusters[into];
        target.insert(target.end(), clusters[k].begin(), clusters[k].end());
      } else {
        floating.push_back(clusters[k]);  // an obstacle; a hint may point at it (below)
      }
    }
    clusters = std::move(kept_clusters);
    std::stable_sort(clusters.begin(), clusters.end(),
                     [](const auto& a, const auto& b) { return a.size() > b.size(); });
  }
  // Objects overhanging the extent's edge: the part beyond it, connected to them, joins them.
  if (!clusters.empty() && !overhang.empty()) {
    const int first = static_cast<int>(above.size());
    for (const int v : overhang) {
      above.push_back(v);
      above_points.push_back(grid.centroids[v]);
    }
    GrowClusters(above_points, first, options.cluster_tolerance_m, &clusters);
    std::stable_sort(clusters.begin(), clusters.end(),  // largest first again, with what they grew
                     [](const auto& a, const auto& b) { return a.size() > b.size(); });
  }
  r.timings.clustering_ms = MsSince(t0);
  if (clusters.empty()) {
    return finish(
        PerceptionStatus::kNothingOnPlane,
        "a plane with " + std::to_string(found_inliers) + " voxels, but " +
            (above.empty()
                 ? std::string("no point stands on it")
                 : "no cluster of ≥ " + std::to_string(options.cluster_min_voxels) +
                       " voxels among the " + std::to_string(above.size()) + " points above it"));
  }
  for (size_t k = 0; k < clusters.size(); ++k) {
    for (int i : clusters[k]) label[above[i]] = static_cast<int>(k);
  }
  if (options.keep_labels) {
    r.labels.assign(n, PerceptionResult::kLabelDiscarded);
    for (size_t i = 0; i < points.size(); ++i) {
      r.labels[input_of_point[i]] = label[grid.voxel_of_point[i]];
    }
  }
  if (cancelled()) return finish(PerceptionStatus::kCancelled, "cancelled after clustering");

  // ---- 7. Target -----------------------------------------------------------------------
  t0 = Clock::now();
  PerceptionStatus status = PerceptionStatus::kSuccess;
  std::string message;
  if (options.target_hint_W) {
    const Eigen::Vector3f hint = options.target_hint_W->cast<float>();
    double best = std::numeric_limits<double>::infinity();
    int best_k = -1;
    for (size_t k = 0; k < clusters.size(); ++k) {
      for (int i : clusters[k]) {
        const double d = (above_points[i] - hint).norm();
        if (d < best) {
          best = d;
          best_k = static_cast<int>(k);
        }
      }
    }
    // Nearer the hint than any object: something that does not stand on the plane (an object
    // whose foot the view hides, or a shelf, a lamp): not the object to grasp; say so rather
    // than take the next object.
    double floating_best = std::numeric_limits<double>::infinity();
    double floating_lowest = std::numeric_limits<double>::infinity();
    for (const std::vector<int>& c : floating) {
      double d = std::numeric_limits<double>::infinity(), lowest = std::numeric_limits<double>::infinity();
      for (int i : c) {
        d = std::min(d, static_cast<double>((above_points[i] - hint).norm()));
        lowest = std::min(lowest, support.plane.SignedDistance(above_points[i].cast<double>()));
      }
      if (d < floating_best) {
        floating_best = d;
        floating_lowest = lowest;
      }
    }
    if (floating_best < best && floating_best <= options.max_hint_distance_m) {
      status = PerceptionStatus::kTargetNotFound;
      message = "what is nearest the hint " + Vec(*options.target_hint_W) + " (" + Fmt(floating_best) +
                " m away) does not stand on the plane: its lowest point is " + Fmt(floating_lowest) +
                " m above it (an object whose foot is hidden from the sensor, or something held above the "
                "table); it is kept as an obstacle, not taken for the object to grasp";
    } else if (best <= options.max_hint_distance_m) {
      r.target = best_k;
    } else {
      status = PerceptionStatus::kTargetNotFound;
      message = "no object within " + Fmt(options.max_hint_distance_m) + " m of the hint " +
                Vec(*options.target_hint_W) + "; the nearest is " + Fmt(best) + " m away";
    }
  } else {
    r.target = 0;  // clusters are sorted largest first
  }

  // ---- 8. Estimates --------------------------------------------------------------------
  std::vector<std::vector<Eigen::Vector3f>> object_points(clusters.size());
  if (options.estimate_full_resolution) {
    for (size_t k = 0; k < clusters.size(); ++k) {
      size_t count = 0;
      for (int i : clusters[k]) count += grid.counts[above[i]];
      object_points[k].reserve(count);
    }
    for (size_t i = 0; i < points.size(); ++i) {
      const int l = label[grid.voxel_of_point[i]];
      if (l >= 0) object_points[l].push_back(points[i]);
    }
  } else {
    for (size_t k = 0; k < clusters.size(); ++k) {
      for (int i : clusters[k]) object_points[k].push_back(above_points[i]);
    }
  }
  r.objects.reserve(clusters.size());
  for (size_t k = 0; k < clusters.size(); ++k) {
    r.objects.push_back(EstimateStandingObject(object_points[k], support.plane, options.estimate));
    r.objects.back().signature = ComputeSignature(r.objects.back(), options.signature).key;
  }
  r.timings.estimation_ms = MsSince(t0);
  if (cancelled()) return finish(PerceptionStatus::kCancelled, "cancelled after the estimates");

  // ---- 9. Obstacle OctoMap -------------------------------------------------------------
  t0 = Clock::now();
  if (options.build_octree) {
    auto tree = std::make_shared<octomap::OcTree>(options.octree_resolution_m);
    int inserted = 0;
    for (int v : kept) {
      const int l = label[v];
      if (l == kPlane || (r.target >= 0 && l == r.target)) continue;
      const Eigen::Vector3f& p = grid.centroids[v];
      tree->updateNode(octomap::point3d(p.x(), p.y(), p.z()), true, /*lazy_eval=*/true);
      ++inserted;
    }
    tree->updateInnerOccupancy();
    r.counts.obstacle_voxels = inserted;
    r.obstacles = std::move(tree);
  }
  r.timings.octree_ms = MsSince(t0);

  if (status == PerceptionStatus::kSuccess) {
    const ObjectEstimate& t = r.objects[r.target];
    message = std::to_string(r.objects.size()) + " object(s) on a plane at height " +
              Fmt(support.height_m) + " m; target " + ToString(t.primitive.type) + " at " +
              Vec(t.center_W) + " m, " + t.signature;
  }
  return finish(status, message);
}

}  // namespace fg::perception
