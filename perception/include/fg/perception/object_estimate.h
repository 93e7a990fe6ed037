#pragma once
/// @file
/// The volume estimate of an object standing on a support plane, from the points seen of it:
/// an upright oriented bounding box, the best-fitting primitive (box, cylinder or sphere,
/// chosen by trimmed RMS residual, the box preferred on near ties) and a convex-hull mesh; and
/// the plane-geometry helpers behind it.
///
/// "Upright" means the estimate assumes the object rests on the plane: the box's and the
/// cylinder's z axis is the plane normal, their bottom is on the plane (the underside is never
/// seen), and the footprint is the minimum-area rectangle of the points projected on the plane.
/// A cylinder lying on its side is therefore estimated as a box.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fg/models/kinematic_model.h"

namespace fg::perception {

/// A plane in world coordinates: the points p with normal_W · p + d = 0. `normal_W` is a
/// unit vector pointing to the side the objects stand on ("up").
struct PlaneEquation {
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();
  double d = 0.0;  ///< [m]
  /// [m] signed distance of p_W from the plane, positive on the normal's side.
  double SignedDistance(const Eigen::Vector3d& p_W) const { return normal_W.dot(p_W) + d; }
};

enum class PrimitiveType { kBox, kCylinder, kSphere };
/// "box", "cylinder" or "sphere".
const char* ToString(PrimitiveType type);

/// A fitted primitive in world coordinates. Frame P: its centre; for a box its edges along
/// P's axes, for a cylinder its axis along P's z.
struct Primitive {
  PrimitiveType type = PrimitiveType::kBox;
  Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
  /// [m] extent along P's x, y, z: box edge lengths; cylinder (2r, 2r, h); sphere (2r, 2r, 2r).
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;  ///< cylinder or sphere radius [m]; 0 for a box
  double length_m = 0.0;  ///< cylinder height [m]; 0 otherwise
  /// [m] RMS distance from the primitive's surface of the object's points, over the fraction
  /// EstimateOptions::residual_inlier_fraction of them nearest to it.
  double rms_residual_m = std::numeric_limits<double>::infinity();
};

/// The primitive as a collision shape of the world body (X_BS = X_WP).
models::Shape ToShape(const Primitive& primitive);

/// An oriented box: pose of its centre B in the world, edges along B's axes.
struct OrientedBox {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< [m] edge lengths along B's x, y, z
};

/// Everything estimated of one object.
struct ObjectEstimate {
  /// Upright bounding box: z along the plane normal from the plane to the top, x along the
  /// longer side of the footprint rectangle (size_m.x() ≥ size_m.y()).
  OrientedBox box;
  /// The best of the fitted primitives: the box, unless a cylinder or sphere has a residual
  /// below EstimateOptions::curved_margin times the box's (then the better of those two).
  Primitive primitive;
  /// The other choice when the choice was close (EstimateOptions::ambiguity_band): the curved
  /// primitive that nearly beat the box, or the box the curved one nearly lost to. Another
  /// view of the object may choose it (its signature is among the candidates, signature.h).
  std::optional<Primitive> alternative;
  /// Trimmed RMS residual [m] of each candidate (as Primitive::rms_residual_m), indexed by
  /// PrimitiveType; +∞ where it was not fitted or the fit was implausible (e.g. a sphere
  /// that does not rest on the plane).
  std::array<double, 3> residual_m = {std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::infinity()};
  /// Convex hull of the points and of their projections on the plane (so it is closed down to
  /// the table), world frame, outward counter-clockwise triangles. Empty if not computed or
  /// if the points are degenerate.
  models::TriangleMesh hull;
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();    ///< the primitive's centre [m]
  Eigen::Vector3d dims_m = Eigen::Vector3d::Zero();      ///< the primitive's size_m [m]
  Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();  ///< mean of the points [m]
  int num_points = 0;                                    ///< points the estimate was made from
  /// Quantized type and dimensions, see signature.h; filled by Perceive.
  std::string signature;
};

struct EstimateOptions {
  /// Fraction of the points ignored at each end of an extent (footprint sides, height), so
  /// a few noisy points do not inflate the box; [0, 0.1].
  double extent_trim_fraction = 0.005;
  /// [m] points higher than (top − this) are the top; the others are the sides that the
  /// cylinder's circle is fitted to; > 0.
  double top_band_m = 0.01;
  bool fit_cylinder = true;
  bool fit_sphere = true;
  /// A sphere counts only if its bottom is within this fraction of its radius from the
  /// plane (it must rest on it); > 0.
  double sphere_contact_tolerance = 0.25;
  /// [m] inlier distance of the RANSAC circle (cylinder) fit, so that a handle or a spout
  /// does not pull the circle off the body; > 0.
  double circle_inlier_m = 0.004;
  int circle_ransac_iterations = 200;  ///< [1, 1000000]
  /// The residual that picks the primitive is the RMS over this fraction of the points
  /// nearest the surface (a handle is not the body's misfit); (0, 1].
  double residual_inlier_fraction = 0.9;
  /// The box is the default: a cylinder or sphere is chosen only if its residual is below
  /// this fraction of the box's (so a box with a gable top or rounded edges stays a box);
  /// (0, 1].
  double curved_margin = 0.85;
  /// A choice is close when the curved primitive's residual is within this fraction of the
  /// curved_margin threshold, on either side (ObjectEstimate::alternative); [0, 1).
  double ambiguity_band = 0.15;
  bool compute_hull = true;
  bool IsValid(std::string* why) const;
};

/// Estimates the volume of an object standing on `plane` from its points (world frame).
/// @throws InputError for invalid options or fewer than 4 finite points.
ObjectEstimate EstimateStandingObject(const std::vector<Eigen::Vector3f>& points_W,
                                      const PlaneEquation& plane,
                                      const EstimateOptions& options = {});

// ---- Geometry helpers (exposed for tests and reuse) -------------------------------------

/// Convex hull of 2-D points, counter-clockwise, without collinear points (Andrew's
/// monotone chain). Fewer than 3 distinct points give those points.
std::vector<Eigen::Vector2d> ConvexHull2D(std::vector<Eigen::Vector2d> points);

/// A rectangle in the plane: centre, unit direction of its first side, side lengths.
struct Rectangle2D {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d axis = Eigen::Vector2d::UnitX();  ///< unit, along size.x()
  Eigen::Vector2d size = Eigen::Vector2d::Zero();
};

/// The minimum-area rectangle enclosing a convex polygon (counter-clockwise, as from
/// ConvexHull2D), by trying each edge direction (rotating calipers).
Rectangle2D MinAreaRectangle(const std::vector<Eigen::Vector2d>& hull);

struct CircleFit {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double rms = std::numeric_limits<double>::infinity();  ///< RMS of |‖p − c‖ − r|
  bool ok = false;
};
/// Least-squares circle: algebraic (Kåsa) start, then Gauss–Newton on the geometric
/// distances. Works on arcs. ok = false for fewer than 3 points or collinear ones.
CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points);

struct SphereFit {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double rms = std::numeric_limits<double>::infinity();
  bool ok = false;
};
/// A circle robust to outliers (e.g. a mug's handle): RANSAC over point triples with radius
/// at most max_radius, the consensus set within inlier_m, then FitCircle on it. Deterministic
/// (fixed seed). ok = false if no triple has at least 3 inliers.
CircleFit FitCircleRansac(const std::vector<Eigen::Vector2d>& points, double inlier_m,
                          double max_radius, int iterations);

/// Least-squares sphere, algebraic start then Gauss–Newton. ok = false for fewer than 4
/// points or coplanar ones.
SphereFit FitSphere(const std::vector<Eigen::Vector3d>& points);

}  // namespace fg::perception
