#include "fg/planning/grasp_quality.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

#include "fg/models/error.h"
#include "libqhullcpp/Qhull.h"
#include "libqhullcpp/QhullError.h"
#include "libqhullcpp/QhullFacet.h"
#include "libqhullcpp/QhullFacetList.h"
#include "libqhullcpp/QhullHyperplane.h"

namespace fg::planning {
namespace {

using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

constexpr int kMinConeEdges = 3;
constexpr int kMaxConeEdges = 64;
constexpr double kMaxFriction = 10.0;
constexpr double kUnitNormalTolerance = 1e-6;

// A unit tangent t1 ⊥ n, deterministic: the projection of the coordinate axis least aligned
// with n (the first of x, y, z on ties). Then t2 = n × t1 completes a right-handed frame.
Eigen::Vector3d FirstTangent(const Eigen::Vector3d& n) {
  int axis = 0;
  for (int d = 1; d < 3; ++d) {
    if (std::abs(n[d]) < std::abs(n[axis])) axis = d;
  }
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  return (e - e.dot(n) * n).normalized();
}

// Dimension of the span of the columns of A (6 × N): singular values above tol · σ_max.
int SpanDimension(const Matrix6X& A, double relative_tolerance) {
  if (A.cols() == 0) return 0;
  // The 6 × 6 Gram matrix has the squared singular values of A as eigenvalues; a direct SVD of
  // A is as cheap for these sizes and better conditioned.
  const Eigen::JacobiSVD<Matrix6X> svd(A);
  const auto& s = svd.singularValues();
  if (s.size() == 0 || s[0] <= 0.0) return 0;
  int rank = 0;
  for (int i = 0; i < s.size(); ++i) {
    if (s[i] > relative_tolerance * s[0]) ++rank;
  }
  return rank;
}

bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

const char* ToString(GraspQualityStatus status) {
  switch (status) {
    case GraspQualityStatus::kForceClosure:
      return "force_closure";
    case GraspQualityStatus::kOriginOutside:
      return "origin_outside";
    case GraspQualityStatus::kOriginOnBoundary:
      return "origin_on_boundary";
    case GraspQualityStatus::kTooFewContacts:
      return "too_few_contacts";
    case GraspQualityStatus::kRankDeficient:
      return "rank_deficient";
    case GraspQualityStatus::kHullFailed:
      return "hull_failed";
  }
  return "?";
}

bool GraspQualityOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (!(friction_coefficient >= 0.0 && friction_coefficient <= kMaxFriction)) {
    return fail(internal::Concat("friction_coefficient = ", friction_coefficient,
                                 " is outside [0, ", kMaxFriction, "]"));
  }
  if (num_cone_edges < kMinConeEdges || num_cone_edges > kMaxConeEdges) {
    return fail(internal::Concat("num_cone_edges = ", num_cone_edges, " is outside [",
                                 kMinConeEdges, ", ", kMaxConeEdges, "]"));
  }
  if (!(torsional_friction_m >= 0.0) || !std::isfinite(torsional_friction_m)) {
    return fail(internal::Concat("torsional_friction_m = ", torsional_friction_m,
                                 " must be finite and ≥ 0"));
  }
  if (!(torque_length_m >= 0.0) || !std::isfinite(torque_length_m)) {
    return fail(internal::Concat("torque_length_m = ", torque_length_m,
                                 " must be finite and ≥ 0 (0 = automatic)"));
  }
  if (torque_reference_O && !torque_reference_O->allFinite()) {
    return fail("torque_reference_O is not finite");
  }
  if (!(boundary_tolerance >= 0.0) || !std::isfinite(boundary_tolerance)) {
    return fail(
        internal::Concat("boundary_tolerance = ", boundary_tolerance, " must be finite and ≥ 0"));
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    return fail(internal::Concat("rank_tolerance = ", rank_tolerance, " is outside (0, 1)"));
  }
  return true;
}

Matrix6X PrimitiveWrenches(const std::vector<GraspContact>& contacts,
                           const GraspQualityOptions& options, double* torque_length_m) {
  std::string why;
  FG_THROW_UNLESS(options.IsValid(&why), "GraspQualityOptions: ", why);
  for (size_t i = 0; i < contacts.size(); ++i) {
    const GraspContact& c = contacts[i];
    FG_THROW_UNLESS(AllFinite(c.p_OC) && AllFinite(c.n_O), "contact ", i,
                    ": point or normal is not finite");
    FG_THROW_UNLESS(std::abs(c.n_O.norm() - 1.0) <= kUnitNormalTolerance, "contact ", i,
                    ": normal has length ", c.n_O.norm(), ", expected 1 ± ", kUnitNormalTolerance);
    FG_THROW_UNLESS(c.penetration_m >= 0.0 && std::isfinite(c.penetration_m), "contact ", i,
                    ": penetration_m = ", c.penetration_m, " must be finite and ≥ 0");
  }

  Eigen::Vector3d reference_O = Eigen::Vector3d::Zero();
  if (options.torque_reference_O) {
    reference_O = *options.torque_reference_O;
  } else if (!contacts.empty()) {
    for (const GraspContact& c : contacts) reference_O += c.p_OC;
    reference_O /= static_cast<double>(contacts.size());
  }
  double lambda = options.torque_length_m;
  if (lambda == 0.0) {
    for (const GraspContact& c : contacts) {
      lambda = std::max(lambda, (c.p_OC - reference_O).norm());
    }
    // All contacts at the reference point: torques vanish whatever λ is.
    if (lambda < 1e-12) lambda = 1.0;
  }
  if (torque_length_m != nullptr) *torque_length_m = lambda;

  const double mu = options.friction_coefficient;
  const int edges = mu > 0.0 ? options.num_cone_edges : 1;
  const double gamma = options.torsional_friction_m;
  const int torsion_signs = gamma > 0.0 ? 2 : 1;
  Matrix6X W(6, static_cast<Eigen::Index>(contacts.size()) * edges * torsion_signs);
  Eigen::Index column = 0;
  for (const GraspContact& c : contacts) {
    const Eigen::Vector3d n = c.n_O.normalized();
    const Eigen::Vector3d t1 = FirstTangent(n);
    const Eigen::Vector3d t2 = n.cross(t1);
    const Eigen::Vector3d r = c.p_OC - reference_O;
    for (int j = 0; j < edges; ++j) {
      const double theta = 2.0 * M_PI * j / edges;
      const Eigen::Vector3d f =
          mu > 0.0 ? Eigen::Vector3d(n + mu * (std::cos(theta) * t1 + std::sin(theta) * t2)) : n;
      const Eigen::Vector3d tau = r.cross(f);
      for (int s = 0; s < torsion_signs; ++s) {
        // Soft finger: a moment ±γ (f·n) n about the normal; f·n = 1 for every primitive.
        const double torsion = gamma > 0.0 ? (s == 0 ? gamma : -gamma) : 0.0;
        W.col(column).head<3>() = f;
        W.col(column).tail<3>() = (tau + torsion * n) / lambda;
        ++column;
      }
    }
  }
  return W;
}

GraspQuality EvaluateWrenchHull(const Eigen::Ref<const Matrix6X>& W,
                                const GraspQualityOptions& options) {
  std::string why;
  FG_THROW_UNLESS(options.IsValid(&why), "GraspQualityOptions: ", why);
  FG_THROW_UNLESS(W.allFinite(), "EvaluateWrenchHull: a wrench is not finite");

  GraspQuality result;
  result.num_wrenches = static_cast<int>(W.cols());
  if (W.cols() == 0) {
    result.status = GraspQualityStatus::kTooFewContacts;
    result.message = "no wrenches";
    return result;
  }
  // The origin can only be interior if the wrenches span R⁶ linearly, and the hull is only
  // full-dimensional (what qhull needs: ≥ 7 affinely independent points) if they span it
  // affinely.
  result.wrench_rank = SpanDimension(W, options.rank_tolerance);
  if (result.wrench_rank < 6) {
    result.status = GraspQualityStatus::kRankDeficient;
    result.message = internal::Concat("the ", W.cols(), " wrenches span only ", result.wrench_rank,
                                      " of 6 dimensions: no force closure");
    return result;
  }
  const Eigen::Matrix<double, 6, 1> mean = W.rowwise().mean();
  const Matrix6X centered = W.colwise() - mean;
  const int affine_rank = SpanDimension(centered, options.rank_tolerance);
  if (affine_rank < 6) {
    result.status = GraspQualityStatus::kRankDeficient;
    result.message =
        internal::Concat("the ", W.cols(), " wrenches span R⁶ but lie in a ", affine_rank,
                         "-D affine subspace that misses the origin: ", "no force closure");
    return result;
  }

  // qhull wants a contiguous row-major point array: the column-major 6 × N matrix is exactly
  // N points of 6 coordinates each.
  const Matrix6X points = W;
  double q = -std::numeric_limits<double>::infinity();
  // The hull's largest facet offset (the origin's signed distance to the nearest facet, < 0
  // inside); an empty string, or qhull's complaint. With `verify`, a hull with a wrench above
  // one of its facets' planes (by more than rounding) is refused too: qhull reports only the
  // precision problems it detects, and without merging its output is not guaranteed convex.
  const double above_tolerance = 1e-9 * std::max(1.0, points.cwiseAbs().maxCoeff());
  auto hull = [&](const char* qhull_options, bool verify) -> std::string {
    std::ostringstream qhull_output;
    std::ostringstream qhull_errors;
    q = -std::numeric_limits<double>::infinity();
    result.num_facets = 0;
    try {
      orgQhull::Qhull qhull;
      qhull.setOutputStream(&qhull_output);
      qhull.setErrorStream(&qhull_errors);
      qhull.runQhull("grasp wrenches", 6, static_cast<int>(points.cols()), points.data(), qhull_options);
      if (qhull.qhullStatus() != 0) {
        return internal::Concat("qhull status ", qhull.qhullStatus(), ": ", qhull.qhullMessage());
      }
      // Outward unit normals: a point x is at signed distance n·x + offset from the facet's
      // hyperplane, negative inside. For the origin that is the offset.
      for (const orgQhull::QhullFacet& facet : qhull.facetList()) {
        const orgQhull::QhullHyperplane plane = facet.hyperplane();
        if (!plane.isValid()) continue;
        if (verify) {
          const Eigen::Map<const Eigen::Matrix<double, 6, 1>> n(plane.coordinates());
          const double above = (n.transpose() * points).maxCoeff() + plane.offset();
          if (above > above_tolerance) {
            return internal::Concat("a wrench lies ", above, " above a facet of the unmerged hull");
          }
        }
        if (plane.offset() > q) {
          q = plane.offset();
          result.weakest_direction = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(plane.coordinates());
        }
        ++result.num_facets;
      }
    } catch (const std::exception& e) {  // orgQhull::QhullError among them
      return internal::Concat("qhull failed: ", e.what());
    }
    return "";
  };
  // Qs: search all points for the initial simplex (robust for near-degenerate sets); Q0: no
  // facet merging (qhull's default in 6-D merges nearly coplanar and non-convex facets as it
  // goes: ~40 % of the hull's time). Without merging qhull reports only the precision problems
  // it detects (QH6115 on nearly degenerate wrenches: contacts almost coplanar or 1e-10 m
  // apart; the merged hull stopped on some too, QH6271 and QH6347 on grasps of the basket's
  // handle) and its output is not guaranteed convex, so the hull is verified: no wrench above
  // any facet's plane by more than rounding. A hull refused either way is built again of the
  // joggled input (QJ: each coordinate moved by ~1e-11 of its size, more if qhull needs it,
  // with its fixed default seed, so the result is reproducible; qhull's guaranteed route to a
  // hull without precision errors, exact for the joggled wrenches), which decides the same
  // wherever the origin is not within the joggle of the boundary. Measured against the merged hull ("Qs") on 2000 sampled grasps of the
  // basket: the same status for every one, ε within 6e-9, 9.0 vs 14.3 ms per hull (37 %
  // joggled); where the origin is outside, the distance to the most separating facet differs
  // where the merged hull had lumped many facets into few (70 against 1361).
  std::string failed = hull("Qs Q0", /*verify=*/true);
  if (!failed.empty()) {
    const std::string again = hull("Qs QJ", /*verify=*/false);
    if (!again.empty()) {
      result.status = GraspQualityStatus::kHullFailed;
      result.message = failed + "; joggled: " + again;
      return result;
    }
    result.joggled = true;
  }
  if (result.num_facets == 0) {
    result.status = GraspQualityStatus::kHullFailed;
    result.message = "qhull returned no facets";
    return result;
  }

  if (q < -options.boundary_tolerance) {
    result.status = GraspQualityStatus::kForceClosure;
    result.epsilon = -q;
    result.quality = q;
    result.message = internal::Concat("force closure, epsilon = ", result.epsilon, " over ",
                                      result.num_facets, " facets");
  } else if (q <= options.boundary_tolerance) {
    result.status = GraspQualityStatus::kOriginOnBoundary;
    result.message = internal::Concat("the origin is on the hull boundary (within ",
                                      options.boundary_tolerance, "): no force closure");
  } else {
    result.status = GraspQualityStatus::kOriginOutside;
    result.quality = q;
    result.message =
        internal::Concat("the origin is outside the hull by at least ", q, ": no force closure");
  }
  if (result.joggled) result.message += " (the hull of the joggled wrenches: " + failed + ")";
  return result;
}

GraspQuality EvaluateGraspQuality(const std::vector<GraspContact>& contacts,
                                  const GraspQualityOptions& options) {
  double lambda = 0.0;
  const Matrix6X W = PrimitiveWrenches(contacts, options, &lambda);
  if (contacts.size() < 2) {
    GraspQuality result;
    result.status = GraspQualityStatus::kTooFewContacts;
    result.num_wrenches = static_cast<int>(W.cols());
    result.torque_length_m = lambda;
    result.message = internal::Concat(contacts.size(), " contact(s): force closure needs ≥ 2");
    return result;
  }
  GraspQuality result = EvaluateWrenchHull(W, options);
  result.torque_length_m = lambda;
  return result;
}

}  // namespace fg::planning
