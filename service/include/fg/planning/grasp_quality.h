#pragma once
/// @file
/// Force-closure grasp quality (paper §II-A): the grasp wrench space of a set of contacts with
/// linearized Coulomb friction cones, and its Ferrari–Canny ε, the radius of the largest ball
/// around the wrench-space origin inside the convex hull of the primitive wrenches.
///
/// Wrench model. Each contact i at p_i (object frame O) with inward unit normal n_i transmits
/// a force inside its friction cone {f : |f − (f·n_i) n_i| ≤ μ f·n_i}, linearized by m edges
///   f_ij = n_i + μ (cos θ_j t1_i + sin θ_j t2_i),   θ_j = 2πj/m,
/// so every primitive force has unit normal component (the "sum of normal forces ≤ 1"
/// Ferrari–Canny metric). Its wrench about the reference point c, with the torque divided by
/// the characteristic length λ so that both halves are in newtons, is
///   w_ij = [f_ij; (p_i − c) × f_ij / λ]  ∈ R⁶.
/// With μ = 0 a contact has the single primitive w_i = [n_i; (p_i − c) × n_i / λ]. A soft
/// finger (torsional_friction_m = γ > 0) adds a moment about the normal, |τ_n| ≤ γ f·n; its
/// primitives are each of the above with ±γ n_i / λ added to the torque.
///
/// Quality convention (the paper's Fig. 4: "negative for stable grasps"):
///   q = max over hull facets of the signed distance of the origin to the facet's hyperplane.
/// For a force-closure grasp (origin strictly inside the hull) this is q = −ε < 0. For a grasp
/// without closure whose hull is full-dimensional it is q ≥ 0, a lower bound on the distance by
/// which the origin lies outside (exact when the nearest hull point is inside a facet). When no
/// 6-D hull exists (too few contacts, wrenches spanning fewer than 6 dimensions, qhull failing)
/// q = 0 and the status says why. q is continuous across the closure boundary.
///
/// Note: two point contacts with friction (hard fingers) can never be force closure in 3-D:
/// neither can resist a moment about the line through both contacts, so their wrenches span at
/// most 5 dimensions. Two antipodal soft fingers (γ > 0) are force closure for μ > 0.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace fg::planning {

/// One contact between the hand and the object, in the object frame O.
struct GraspContact {
  Eigen::Vector3d p_OC = Eigen::Vector3d::Zero();  ///< contact point in O [m]
  Eigen::Vector3d n_O = Eigen::Vector3d::UnitZ();  ///< inward unit normal (into the object) in O
  double penetration_m = 0.0;                      ///< penetration depth [m], ≥ 0; informational

  bool operator==(const GraspContact& other) const {
    return p_OC == other.p_OC && n_O == other.n_O && penetration_m == other.penetration_m;
  }
  bool operator!=(const GraspContact& other) const { return !(*this == other); }
};

struct GraspQualityOptions {
  /// Coulomb friction coefficient μ, [0, 10]; 0 = frictionless contacts.
  double friction_coefficient = 0.5;
  /// Number m of edges of each linearized friction cone, [3, 64]; unused when μ = 0.
  int num_cone_edges = 8;
  /// Soft-finger torsional friction γ [m], [0, ∞): |moment about the normal| ≤ γ · normal
  /// force. 0 = hard finger (point contact with friction).
  double torsional_friction_m = 0.0;
  /// Characteristic length λ [m] dividing torques, ≥ 0. 0 = automatic: the largest distance
  /// of a contact from the reference point. Give the object's radius here to make qualities
  /// of different grasps of one object comparable.
  double torque_length_m = 0.0;
  /// Reference point c of the torques in O [m]; nullopt = the centroid of the contacts.
  std::optional<Eigen::Vector3d> torque_reference_O;
  /// The origin closer than this to the hull boundary (wrench units, ≥ 0) counts as on the
  /// boundary: no force closure.
  double boundary_tolerance = 1e-9;
  /// Relative singular-value threshold of the wrench-span check, (0, 1).
  double rank_tolerance = 1e-9;

  bool IsValid(std::string* why) const;
};

enum class GraspQualityStatus {
  kForceClosure,      ///< origin strictly inside the hull: q = −ε < 0
  kOriginOutside,     ///< full-dimensional hull, origin outside: q > 0
  kOriginOnBoundary,  ///< origin within boundary_tolerance of the boundary: q = 0
  kTooFewContacts,    ///< fewer than 2 contacts (or no wrenches): q = 0
  kRankDeficient,     ///< the wrenches do not span R⁶ (linearly or affinely): q = 0
  kHullFailed,        ///< qhull reported an error (message has it): q = 0
};
const char* ToString(GraspQualityStatus status);

/// Result of EvaluateGraspQuality; `message` says why it ended as it did.
struct GraspQuality {
  GraspQualityStatus status = GraspQualityStatus::kTooFewContacts;
  double epsilon = 0.0;  ///< Ferrari–Canny ε [wrench units], > 0 iff force closure, else 0
  double quality = 0.0;  ///< the paper's signed measure (see the file comment), −ε if closure
  int num_wrenches = 0;  ///< primitive wrenches built
  int wrench_rank = 0;   ///< dimension of their linear span, [0, 6]
  int num_facets = 0;    ///< facets of the hull (0 if none was built)
  double torque_length_m = 0.0;  ///< λ used
  /// Outward unit normal of the facet whose plane has the largest signed distance q of the
  /// origin (zero if no hull): for a force-closure grasp the wrench direction it resists least,
  /// with support value ε; otherwise the facet that separates the origin most.
  Eigen::Matrix<double, 6, 1> weakest_direction = Eigen::Matrix<double, 6, 1>::Zero();
  /// qhull refused the wrenches as given (a precision error) and the hull is of the joggled
  /// ones (EvaluateWrenchHull).
  bool joggled = false;
  std::string message;

  bool force_closure() const { return status == GraspQualityStatus::kForceClosure; }
};

/// The primitive wrenches (6 × N, columns [f; τ/λ]) of the file comment, in the order contact,
/// then cone edge, then torsion sign.
/// @param torque_length_m if non-null, receives the λ used.
/// @throws InputError if options are invalid, a contact is not finite, a normal is not of unit
/// length (±1e-6) or a penetration is negative.
Eigen::Matrix<double, 6, Eigen::Dynamic> PrimitiveWrenches(
    const std::vector<GraspContact>& contacts, const GraspQualityOptions& options,
    double* torque_length_m = nullptr);

/// Force closure and Ferrari–Canny ε of the contacts. Degenerate inputs (no contact, wrench sets
/// that do not span R⁶, qhull failures) are reported by status, never thrown.
/// Thread-safe (each call owns its qhull instance).
/// @throws InputError as PrimitiveWrenches.
GraspQuality EvaluateGraspQuality(const std::vector<GraspContact>& contacts,
                                  const GraspQualityOptions& options);

/// Force closure and ε of given wrenches (6 × N): the hull part of EvaluateGraspQuality.
/// @throws InputError if options are invalid or a wrench is not finite.
GraspQuality EvaluateWrenchHull(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& W,
                                const GraspQualityOptions& options);

}  // namespace fg::planning
