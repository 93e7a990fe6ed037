#include "fg/models/collision.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <unordered_map>
#include <utility>

#include "fg/models/error.h"

// Where FCL is used. This library computes exactly, itself: spheres, capsules and boxes among
// each other; spheres and capsules against cylinders and closed convex meshes (apart and in
// contact); boxes and convex meshes among each other; anything convex against an octree (down
// the octree, cell by cell); and the contact of convex pairs with a cylinder (within an
// inscribed prism's error). FCL (0.7.0, GST_INDEP) is left with: the separated distance of a
// cylinder against a box, cylinder or convex mesh; non-convex meshes (its BVH); and an octree
// against a non-convex mesh. What its issue tracker and collision_test.cc showed about it:
//  - libccd's GJK misreports some box–box distances (fcl#508: two unit cubes 3 m apart give
//    3.162). The independent GJK does better but also stops short now and then: two boxes at
//    0.0765 m came out at 0.0928 m, and right with the poses rounded at 1e-16. Both are upper
//    bounds, so FCLUnsigned() takes the smaller of both argument orders.
//  - libccd's EPA fails near touching contact (fcl#493, #495), and Debian builds libfcl with
//    assertions on: on some penetrating box and capsule pairs it aborts the process
//    (ComputeVisiblePatch: isOutsidePolytopeFace). Never called here.
//  - The independent EPA's capsule depths are often far off (a fifth of random penetrating
//    capsule pairs, by up to 0.2 m), its normals come in the first shape's local frame, and
//    sphere–triangle contacts carry a negative depth. Its contacts are only used for
//    non-convex meshes, by their depth's magnitude and the contact triangle's own normal.
//  - With enable_signed_distance, meshes and octrees in contact report distance 0 or a depth
//    from an arbitrary contact (fcl#221, #491), and the fallback can index contact −1
//    (fcl#544). Signed distance is never requested.
//  - Mesh–sphere nearest points come back in the two objects' local frames (the sphere–
//    triangle routine), other mesh–shape pairs in the world; against spheres and capsules the
//    witness points are recomputed here, exactly, on the triangle FCL found.
//  - The order of the nearest points follows FCL's internal order, not the caller's, for
//    octrees and shape–mesh (fcl#504); DistanceResult::o1 and Contact::o1 tell which is which.

namespace fg::models {

namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();
// [m] Below this separation the direction between witness points is not trusted; the normal
// comes from the separating-axis test or a fallback instead.
constexpr double kTouch_m = 1e-10;
// [m] GJK tolerance handed to FCL (its default 1e-6 leaves witness points ~1e-4 m off).
constexpr double kFclTolerance = 1e-9;
// Contacts asked of FCL when estimating a penetration from contacts.
constexpr std::size_t kMaxContacts = 64;

enum class Kind { kSphere, kCapsule, kBox, kCylinder, kMesh, kOctree };

struct Geometry {
  Kind kind = Kind::kSphere;
  int body = -1;
  Isometry3d X_BG = Isometry3d::Identity();      // geometry frame G in body frame B
  double radius = 0.0;                           // sphere, capsule, cylinder [m]
  double half_length = 0.0;                      // capsule segment, cylinder height, halved [m]
  Vector3d half_size = Vector3d::Zero();         // box [m]
  Vector3d center_G = Vector3d::Zero();          // bounding sphere centre, in G [m]
  Vector3d center_B = Vector3d::Zero();          // the same centre in B: X_BG center_G [m]
  double bound_radius = 0.0;                     // bounding sphere radius [m]
  bool empty = false;                            // an octree without occupied cells
  std::shared_ptr<fcl::CollisionGeometryd> fcl;  // shape, BVHModel<OBBRSS> or OcTree
  bool convex = false;                           // a closed convex mesh
  std::shared_ptr<const octomap::OcTree> octree;
  std::shared_ptr<const TriangleMesh> mesh;
  std::vector<Eigen::Vector4d> planes_G;    // convex mesh faces: n·x ≤ w, as (n, w)
  std::vector<Vector3d> face_normals_G;     // convex mesh: distinct face directions
  std::vector<Vector3d> edge_directions_G;  // convex mesh: distinct edge directions
  std::vector<std::pair<int, int>> edges;   // convex mesh: vertex pairs of its edges
  std::string name;
};

bool IsSwept(const Geometry& g) { return g.kind == Kind::kSphere || g.kind == Kind::kCapsule; }

// One geometry pair: p_A − p_B = d n, n from B toward A.
struct Result {
  double d = kInf;
  Vector3d p_A = Vector3d::Zero();
  Vector3d p_B = Vector3d::Zero();
  Vector3d n = Vector3d::UnitZ();
  DistanceMethod method = DistanceMethod::kNone;
};

Result Flipped(const Result& r) {
  Result f = r;
  std::swap(f.p_A, f.p_B);
  f.n = -r.n;
  return f;
}

double Clamp01(double t) { return std::min(1.0, std::max(0.0, t)); }

// A unit vector perpendicular to v (v ≠ 0).
Vector3d AnyPerpendicular(const Vector3d& v) {
  const Vector3d other = std::abs(v.x()) < 0.9 * v.norm() ? Vector3d::UnitX() : Vector3d::UnitY();
  return v.cross(other).normalized();
}

// ---------------------------------------------------------------------------------------------
// Segment–segment closest points.

// Closest points c_p on [p0, p1] and c_q on [q0, q1]. For (near-)parallel segments that
// overlap in their common direction it picks the middle of the overlap, so the answer does not
// jump between the ends.
void ClosestSegmentSegment(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0,
                           const Vector3d& q1, Vector3d* c_p, Vector3d* c_q) {
  const Vector3d d1 = p1 - p0;
  const Vector3d d2 = q1 - q0;
  const Vector3d r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  constexpr double kPoint = 1e-24;  // [m²] a segment shorter than 1e-12 m is a point
  double s = 0.0;
  double t = 0.0;
  if (a <= kPoint && e <= kPoint) {
    // both points
  } else if (a <= kPoint) {
    t = Clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= kPoint) {
      s = Clamp01(-c / a);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;  // = a e sin²(angle)
      if (denom <= 1e-12 * a * e) {
        // Parallel: the parameters of q0 and q1 along p, intersected with [0, 1].
        const double t0 = -c / a;
        const double t1 = (b - c) / a;
        const double lo = std::max(0.0, std::min(t0, t1));
        const double hi = std::min(1.0, std::max(t0, t1));
        s = lo <= hi ? 0.5 * (lo + hi) : (std::max(t0, t1) < 0.0 ? 0.0 : 1.0);
        t = Clamp01((b * s + f) / e);
        s = Clamp01((b * t - c) / a);
      } else {
        s = Clamp01((b * f - c * e) / denom);
        t = (b * s + f) / e;
        if (t < 0.0) {
          t = 0.0;
          s = Clamp01(-c / a);
        } else if (t > 1.0) {
          t = 1.0;
          s = Clamp01((b - c) / a);
        }
      }
    }
  }
  *c_p = p0 + s * d1;
  *c_q = q0 + t * d2;
}

// Two swept spheres (sphere: p0 = p1): cores [p0, p1] radius ra (A) and [q0, q1] radius rb (B).
Result SweptSweptDistance(const Vector3d& p0, const Vector3d& p1, double ra, const Vector3d& q0,
                          const Vector3d& q1, double rb) {
  Vector3d c_p, c_q;
  ClosestSegmentSegment(p0, p1, q0, q1, &c_p, &c_q);
  const Vector3d v = c_p - c_q;
  const double core = v.norm();
  Result r;
  r.method = DistanceMethod::kAnalytic;
  if (core > kTouch_m) {
    r.n = v / core;
  } else {
    // The cores touch or cross: any direction perpendicular to both separates them equally
    // fast; orient it from B's middle toward A's.
    const Vector3d d1 = p1 - p0;
    const Vector3d d2 = q1 - q0;
    Vector3d n = d1.cross(d2);
    if (n.squaredNorm() <= 1e-24 * (1.0 + d1.squaredNorm() * d2.squaredNorm())) {
      if (d1.squaredNorm() > 1e-24) {
        n = AnyPerpendicular(d1);
      } else if (d2.squaredNorm() > 1e-24) {
        n = AnyPerpendicular(d2);
      } else {
        n = Vector3d::UnitZ();
      }
    }
    n.normalize();
    if (n.dot(0.5 * (p0 + p1) - 0.5 * (q0 + q1)) < 0.0) n = -n;
    r.n = n;
  }
  r.d = core - ra - rb;
  r.p_A = c_p - ra * r.n;
  r.p_B = c_q + rb * r.n;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Segment–box, in the frame of an axis-aligned box |x_i| ≤ h_i.

double SquaredDistanceToBox(const Vector3d& p, const Vector3d& h) {
  return (p - p.cwiseMax(-h).cwiseMin(h)).squaredNorm();
}

// The parameter t ∈ [0, 1] of the point of s(t) = p0 + t w nearest to the box. The squared
// distance is a convex piecewise quadratic in t whose pieces end where s(t) crosses a face
// plane; each piece is minimized exactly. Where the minimum is attained on an interval
// (segment parallel to a face or edge), its middle is returned.
double SegmentBoxParameter(const Vector3d& p0, const Vector3d& w, const Vector3d& h) {
  double breaks[8];
  int n = 0;
  breaks[n++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (w[i] == 0.0) continue;
    for (const double bound : {h[i], -h[i]}) {
      const double t = (bound - p0[i]) / w[i];
      if (t > 0.0 && t < 1.0) breaks[n++] = t;
    }
  }
  breaks[n++] = 1.0;
  for (int i = 1; i < n; ++i) {  // insertion sort of at most 8
    for (int j = i; j > 0 && breaks[j] < breaks[j - 1]; --j) std::swap(breaks[j], breaks[j - 1]);
  }
  double best = kInf;
  double lo = 0.0;
  double hi = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    const double t0 = breaks[k];
    const double t1 = breaks[k + 1];
    if (!(t1 > t0)) continue;
    const double tm = 0.5 * (t0 + t1);
    // On this piece each coordinate is above the box, below it or inside, for all t.
    double A = 0.0;
    double B = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double x = p0[i] + w[i] * tm;
      if (x > h[i]) {
        A += w[i] * w[i];
        B += w[i] * (p0[i] - h[i]);
      } else if (x < -h[i]) {
        A += w[i] * w[i];
        B += w[i] * (p0[i] + h[i]);
      }
    }
    // The piece's minimizer; a flat piece (parallel to a face or edge) is a tie over its length.
    double c_lo = tm;
    double c_hi = tm;
    double value = SquaredDistanceToBox(p0 + w * tm, h);
    if (A * (t1 - t0) * (t1 - t0) <= 1e-14 * value + 1e-30) {
      c_lo = t0;
      c_hi = t1;
    } else {
      c_lo = c_hi = std::min(t1, std::max(t0, -B / A));
      value = SquaredDistanceToBox(p0 + w * c_lo, h);
    }
    const double tol = 1e-12 * best + 1e-30;
    if (best == kInf || value < best - tol) {
      best = value;
      lo = c_lo;
      hi = c_hi;
    } else if (value <= best + tol) {
      lo = std::min(lo, c_lo);
      hi = std::max(hi, c_hi);
    }
  }
  return 0.5 * (lo + hi);
}

// Signed distance of the segment [p0, p1] (A) to the box (B), box frame: d, s on the segment,
// b on the box (in penetration: on the box's supporting plane along n), n from box to segment.
struct CoreResult {
  double d = 0.0;
  Vector3d s = Vector3d::Zero();
  Vector3d b = Vector3d::Zero();
  Vector3d n = Vector3d::UnitZ();
};

// [t0, t1] of the segment inside the box (Liang–Barsky); false if it misses.
bool ClipSegmentToBox(const Vector3d& p0, const Vector3d& w, const Vector3d& h, double* t0,
                      double* t1) {
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (w[i] == 0.0) {
      if (p0[i] > h[i] || p0[i] < -h[i]) return false;
      continue;
    }
    double ta = (-h[i] - p0[i]) / w[i];
    double tb = (h[i] - p0[i]) / w[i];
    if (ta > tb) std::swap(ta, tb);
    lo = std::max(lo, ta);
    hi = std::min(hi, tb);
    if (lo > hi) return false;
  }
  *t0 = lo;
  *t1 = hi;
  return true;
}

CoreResult SegmentBoxCore(const Vector3d& p0, const Vector3d& p1, const Vector3d& h) {
  const Vector3d w = p1 - p0;
  // Separating-axis test. The Minkowski difference of box and segment has facet normals among
  // the box axes and w × box axes, so the smallest overlap over these (both signs) is the
  // penetration depth, and a non-positive one proves separation. overlap(u) is how far the
  // segment must move along u to clear the box.
  double best_o = kInf;
  Vector3d best_u = Vector3d::UnitZ();
  int best_axis = -1;  // 0..2 box face, 3..5 cross product with box axis (axis − 3)
  for (int i = 0; i < 3; ++i) {
    const double o_plus = h[i] - std::min(p0[i], p1[i]);
    const double o_minus = h[i] + std::max(p0[i], p1[i]);
    if (o_plus < best_o) {
      best_o = o_plus;
      best_u = Vector3d::Unit(i);
      best_axis = i;
    }
    if (o_minus < best_o) {
      best_o = o_minus;
      best_u = -Vector3d::Unit(i);
      best_axis = i;
    }
  }
  const double w_norm = w.norm();
  for (int k = 0; k < 3; ++k) {
    Vector3d u = w.cross(Vector3d::Unit(k));
    const double u_norm = u.norm();
    if (u_norm <= 1e-9 * w_norm || u_norm == 0.0) continue;
    u /= u_norm;
    const double support = h.dot(u.cwiseAbs());
    const double sigma = u.dot(p0);
    // Edge axes must win by a margin, so face contacts are reported as such.
    if (support - sigma < best_o - 1e-12) {
      best_o = support - sigma;
      best_u = u;
      best_axis = 3 + k;
    }
    if (support + sigma < best_o - 1e-12) {
      best_o = support + sigma;
      best_u = -u;
      best_axis = 3 + k;
    }
  }

  CoreResult r;
  if (best_o > 0.0) {
    // Penetration: move the segment by best_o along best_u.
    r.n = best_u;
    r.d = -best_o;
    if (best_axis < 3) {
      const double slope = r.n.dot(w);
      if (slope > 1e-12) {
        r.s = p0;
      } else if (slope < -1e-12) {
        r.s = p1;
      } else {
        double t0 = 0.5, t1 = 0.5;
        ClipSegmentToBox(p0, w, h, &t0, &t1);
        r.s = p0 + (0.5 * (t0 + t1)) * w;
      }
    } else {
      // The box edge along axis k that supports the box in direction n.
      const int k = best_axis - 3;
      Vector3d e0;
      for (int j = 0; j < 3; ++j) e0[j] = r.n[j] >= 0.0 ? h[j] : -h[j];
      Vector3d e1 = e0;
      e0[k] = -h[k];
      e1[k] = h[k];
      Vector3d c_edge;
      ClosestSegmentSegment(p0, p1, e0, e1, &r.s, &c_edge);
    }
    r.b = r.s + best_o * r.n;
    return r;
  }
  const double t = SegmentBoxParameter(p0, w, h);
  r.s = p0 + t * w;
  r.b = r.s.cwiseMax(-h).cwiseMin(h);
  const Vector3d v = r.s - r.b;
  const double dist = v.norm();
  if (dist > kTouch_m) {
    r.d = dist;
    r.n = v / dist;
  } else {
    r.d = -best_o;  // ≥ 0: touching
    r.n = best_u;
  }
  return r;
}

// A swept sphere (core [p0, p1], radius r, body A) against a box (pose X_WB, half sizes h).
Result SweptBoxDistance(const Vector3d& p0_W, const Vector3d& p1_W, double radius,
                        const Isometry3d& X_WB, const Vector3d& h) {
  const Matrix3d& R = X_WB.linear();
  const Vector3d& c = X_WB.translation();
  const Vector3d p0 = R.transpose() * (p0_W - c);
  const Vector3d p1 = R.transpose() * (p1_W - c);
  const CoreResult core = SegmentBoxCore(p0, p1, h);
  Result r;
  r.method = DistanceMethod::kAnalytic;
  r.n = R * core.n;
  r.d = core.d - radius;
  r.p_A = X_WB * core.s - radius * r.n;
  r.p_B = X_WB * core.b;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Box–box.

// The point of the box (R, c, h) that is extreme in direction v; where that is an edge or a
// face, the point of it nearest to `target`.
Vector3d SupportNear(const Matrix3d& R, const Vector3d& c, const Vector3d& h, const Vector3d& v,
                     const Vector3d& target) {
  const Vector3d w = R.transpose() * v;
  const Vector3d t = R.transpose() * (target - c);
  Vector3d x;
  for (int k = 0; k < 3; ++k) {
    if (w[k] > 1e-9) {
      x[k] = h[k];
    } else if (w[k] < -1e-9) {
      x[k] = -h[k];
    } else {
      x[k] = std::min(h[k], std::max(-h[k], t[k]));
    }
  }
  return c + R * x;
}

// The closest pairs seen so far. Ties are averaged: for two convex sets every closest pair has
// the same difference vector, so the mean pair is a closest pair too, and a symmetric one
// (the middle of a face–face or edge–face contact rather than one of its corners).
struct ClosestPairs {
  double best = kInf;  // squared distance [m²]
  Vector3d sum_A = Vector3d::Zero();
  Vector3d sum_B = Vector3d::Zero();
  int count = 0;

  void Add(double dist2, const Vector3d& p_A, const Vector3d& p_B) {
    const double tol = 1e-12 * best + 1e-30;
    if (best == kInf || dist2 < best - tol) {
      best = dist2;
      sum_A = p_A;
      sum_B = p_B;
      count = 1;
    } else if (dist2 <= best + tol) {
      best = std::min(best, dist2);
      sum_A += p_A;
      sum_B += p_B;
      ++count;
    }
  }
};

// Distances between the edges of box E (half sizes hE) and box K (pose X_WK, half sizes hK),
// with E's pose in K's frame; E is body A if e_is_a. Adds world-frame pairs (A, B) to *closest.
void EdgesAgainstBox(const Matrix3d& R_KE, const Vector3d& p_KE, const Vector3d& hE,
                     const Isometry3d& X_WK, const Vector3d& hK, bool e_is_a,
                     ClosestPairs* closest) {
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3;
    const int j = (k + 2) % 3;
    const Vector3d w = R_KE.col(k) * (2.0 * hE[k]);
    for (const double si : {-1.0, 1.0}) {
      for (const double sj : {-1.0, 1.0}) {
        const Vector3d p0 =
            p_KE + R_KE.col(i) * (si * hE[i]) + R_KE.col(j) * (sj * hE[j]) - R_KE.col(k) * hE[k];
        const double t = SegmentBoxParameter(p0, w, hK);
        const Vector3d s = p0 + t * w;
        const Vector3d b = s.cwiseMax(-hK).cwiseMin(hK);
        const double dist2 = (s - b).squaredNorm();
        if (dist2 > closest->best + 1e-12 * closest->best + 1e-30) continue;
        if (e_is_a) {
          closest->Add(dist2, X_WK * s, X_WK * b);
        } else {
          closest->Add(dist2, X_WK * b, X_WK * s);
        }
      }
    }
  }
}

Result BoxBoxDistance(const Isometry3d& X_WA, const Vector3d& hA, const Isometry3d& X_WB,
                      const Vector3d& hB) {
  const Matrix3d& RA = X_WA.linear();
  const Matrix3d& RB = X_WB.linear();
  const Vector3d& cA = X_WA.translation();
  const Vector3d& cB = X_WB.translation();
  const Vector3d t = cA - cB;
  // Separating-axis test over the 15 axes: overlap(u) = H_A(u) + H_B(u) − |u·t|, A moving
  // along sign(u·t) u.
  double best_o = kInf;
  Vector3d best_n = Vector3d::UnitZ();
  int best_kind = -1;  // 0 face of A, 1 face of B, 2 edge × edge
  int best_i = 0;
  int best_j = 0;
  auto test = [&](const Vector3d& u, int kind, int i, int j, double margin) {
    const double support =
        hA.dot((RA.transpose() * u).cwiseAbs()) + hB.dot((RB.transpose() * u).cwiseAbs());
    const double proj = u.dot(t);
    const double o = support - std::abs(proj);
    if (o < best_o - margin) {
      best_o = o;
      best_n = proj >= 0.0 ? u : Vector3d(-u);
      best_kind = kind;
      best_i = i;
      best_j = j;
    }
  };
  for (int i = 0; i < 3; ++i) test(RA.col(i), 0, i, 0, 0.0);
  for (int j = 0; j < 3; ++j) test(RB.col(j), 1, 0, j, 0.0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      Vector3d u = RA.col(i).cross(RB.col(j));
      const double norm = u.norm();
      if (norm <= 1e-9) continue;
      test(u / norm, 2, i, j, 1e-12);
    }
  }

  Result r;
  r.method = DistanceMethod::kAnalytic;
  if (best_o > 0.0) {
    r.n = best_n;
    r.d = -best_o;
    if (best_kind == 1) {
      r.p_A = SupportNear(RA, cA, hA, -r.n, cB);
      r.p_B = r.p_A + best_o * r.n;
    } else if (best_kind == 0) {
      r.p_B = SupportNear(RB, cB, hB, r.n, cA);
      r.p_A = r.p_B - best_o * r.n;
    } else {
      // Edge of A along its axis i that is deepest toward B, and edge of B along j deepest
      // toward A.
      const Vector3d wA = RA.transpose() * (-r.n);
      const Vector3d wB = RB.transpose() * r.n;
      Vector3d a0, b0;
      for (int k = 0; k < 3; ++k) {
        a0[k] = wA[k] >= 0.0 ? hA[k] : -hA[k];
        b0[k] = wB[k] >= 0.0 ? hB[k] : -hB[k];
      }
      Vector3d a1 = a0, b1 = b0;
      a0[best_i] = -hA[best_i];
      a1[best_i] = hA[best_i];
      b0[best_j] = -hB[best_j];
      b1[best_j] = hB[best_j];
      Vector3d c_a, c_b;
      ClosestSegmentSegment(X_WA * a0, X_WA * a1, X_WB * b0, X_WB * b1, &c_a, &c_b);
      r.p_A = c_a;
      r.p_B = c_a + best_o * r.n;
    }
    return r;
  }
  // Separated: the closest pair lies on an edge of one box (a face–face closest pair has edge
  // points too), so the distance is the least edge–box distance over both boxes' edges.
  ClosestPairs closest;
  EdgesAgainstBox(RB.transpose() * RA, RB.transpose() * t, hA, X_WB, hB, true, &closest);
  EdgesAgainstBox(RA.transpose() * RB, RA.transpose() * (-t), hB, X_WA, hA, false, &closest);
  r.p_A = closest.sum_A / closest.count;
  r.p_B = closest.sum_B / closest.count;
  const double dist = (r.p_A - r.p_B).norm();
  if (dist > kTouch_m) {
    r.d = dist;
    r.n = (r.p_A - r.p_B) / dist;
  } else {
    r.d = -best_o;  // ≥ 0: touching
    r.n = best_n;
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Segment–triangle, to recompute FCL's mesh witness points exactly.

Vector3d ClosestPointTriangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                              const Vector3d& c) {
  // Voronoi regions of vertices, edges and face, by barycentric tests.
  const Vector3d ab = b - a;
  const Vector3d ac = c - a;
  const Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0)) return a;  // degenerate triangle
  return a + ab * (vb / denom) + ac * (vc / denom);
}

void ClosestSegmentTriangle(const Vector3d& p0, const Vector3d& p1, const Vector3d& a,
                            const Vector3d& b, const Vector3d& c, Vector3d* s, Vector3d* q) {
  // Does the segment pierce the triangle?
  const Vector3d normal = (b - a).cross(c - a);
  const double e0 = normal.dot(p0 - a);
  const double e1 = normal.dot(p1 - a);
  if (normal.squaredNorm() > 0.0 && e0 * e1 <= 0.0 && e0 != e1) {
    const Vector3d x = p0 + (e0 / (e0 - e1)) * (p1 - p0);
    const Vector3d y = ClosestPointTriangle(x, a, b, c);
    if ((x - y).squaredNorm() <= 1e-24) {
      *s = x;
      *q = y;
      return;
    }
  }
  double best = kInf;
  auto consider = [&](const Vector3d& sp, const Vector3d& qp) {
    const double d2 = (sp - qp).squaredNorm();
    if (d2 < best) {
      best = d2;
      *s = sp;
      *q = qp;
    }
  };
  consider(p0, ClosestPointTriangle(p0, a, b, c));
  consider(p1, ClosestPointTriangle(p1, a, b, c));
  const Vector3d* corners[3] = {&a, &b, &c};
  for (int k = 0; k < 3; ++k) {
    Vector3d sp, qp;
    ClosestSegmentSegment(p0, p1, *corners[k], *corners[(k + 1) % 3], &sp, &qp);
    consider(sp, qp);
  }
}

// ---------------------------------------------------------------------------------------------
// Geometry construction.

bool Finite(const Isometry3d& X) { return X.matrix().allFinite(); }

// True for a closed, consistently oriented, convex triangle mesh; then `planes` holds its face
// planes (outward n, offset w). Large meshes are not checked and count as non-convex.
bool ClosedConvex(const TriangleMesh& mesh, std::vector<Eigen::Vector4d>* planes) {
  const std::size_t nv = mesh.vertices.size();
  const std::size_t nf = mesh.triangles.size();
  if (nf < 4 || nf * nv > 20'000'000) return false;
  // Closed and oriented: each directed edge once, and its reverse once.
  std::unordered_map<std::uint64_t, int> edges;
  edges.reserve(3 * nf);
  auto key = [](int i, int j) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
           static_cast<std::uint32_t>(j);
  };
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (++edges[key(tri[k], tri[(k + 1) % 3])] > 1) return false;
    }
  }
  for (const auto& [edge, count] : edges) {
    const int i = static_cast<int>(edge >> 32);
    const int j = static_cast<int>(edge & 0xffffffffu);
    if (edges.find(key(j, i)) == edges.end()) return false;
  }
  Eigen::AlignedBox3d box;
  for (const Vector3d& v : mesh.vertices) box.extend(v);
  const double tol = 1e-9 * (1.0 + box.diagonal().norm());
  planes->clear();
  planes->reserve(nf);
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    const Vector3d& a = mesh.vertices[tri[0]];
    Vector3d n = (mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a);
    const double area2 = n.norm();
    if (!(area2 > 1e-12 * (1.0 + box.diagonal().squaredNorm()))) return false;
    n /= area2;
    const double w = n.dot(a);
    for (const Vector3d& v : mesh.vertices) {
      if (n.dot(v) > w + tol) return false;
    }
    planes->emplace_back(n.x(), n.y(), n.z(), w);
  }
  return true;
}

Geometry MakeShapeGeometry(const Body& body, int index) {
  const Shape& shape = body.collision[index];
  const std::string what = internal::Concat("body '", body.name, "' shape ", index, " ('",
                                            shape.name, "', ", ToString(shape.type), ")");
  FG_THROW_UNLESS(Finite(shape.X_BS), what, " has a non-finite pose");
  auto positive = [](double x) { return x > 0.0 && std::isfinite(x); };
  Geometry g;
  g.X_BG = shape.X_BS;
  g.name = shape.name;
  switch (shape.type) {
    case ShapeType::kSphere:
      FG_THROW_UNLESS(positive(shape.radius), what, ": radius ", shape.radius,
                      " must be positive and finite");
      g.kind = Kind::kSphere;
      g.radius = shape.radius;
      g.bound_radius = shape.radius;
      g.fcl = std::make_shared<fcl::Sphered>(shape.radius);
      break;
    case ShapeType::kCapsule:
      FG_THROW_UNLESS(positive(shape.radius), what, ": radius ", shape.radius,
                      " must be positive and finite");
      FG_THROW_UNLESS(shape.length >= 0.0 && std::isfinite(shape.length), what, ": length ",
                      shape.length, " must be finite and ≥ 0");
      g.kind = Kind::kCapsule;
      g.radius = shape.radius;
      g.half_length = 0.5 * shape.length;
      g.bound_radius = g.radius + g.half_length;
      g.fcl = std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
      break;
    case ShapeType::kCylinder:
      FG_THROW_UNLESS(positive(shape.radius) && positive(shape.length), what, ": radius ",
                      shape.radius, " and length ", shape.length, " must be positive and finite");
      g.kind = Kind::kCylinder;
      g.radius = shape.radius;
      g.half_length = 0.5 * shape.length;
      g.bound_radius = std::hypot(g.radius, g.half_length);
      g.fcl = std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
      break;
    case ShapeType::kBox:
      FG_THROW_UNLESS(positive(shape.box_size.x()) && positive(shape.box_size.y()) &&
                          positive(shape.box_size.z()),
                      what, ": size (", shape.box_size.transpose(),
                      ") must be positive and finite");
      g.kind = Kind::kBox;
      g.half_size = 0.5 * shape.box_size;
      g.bound_radius = g.half_size.norm();
      g.fcl = std::make_shared<fcl::Boxd>(shape.box_size);
      break;
    case ShapeType::kMesh: {
      FG_THROW_UNLESS(shape.mesh != nullptr, what, " has no mesh");
      const TriangleMesh& mesh = *shape.mesh;
      const std::string source = mesh.source.empty() ? "" : " from '" + mesh.source + "'";
      FG_THROW_UNLESS(!mesh.vertices.empty() && !mesh.triangles.empty(), what, ": the mesh", source,
                      " has ", mesh.vertices.size(), " vertices and ", mesh.triangles.size(),
                      " triangles");
      const int nv = static_cast<int>(mesh.vertices.size());
      Eigen::AlignedBox3d box;
      for (const Vector3d& v : mesh.vertices) {
        FG_THROW_UNLESS(v.allFinite(), what, ": the mesh", source, " has a non-finite vertex");
        box.extend(v);
      }
      std::vector<fcl::Triangle> triangles;
      triangles.reserve(mesh.triangles.size());
      for (const Eigen::Vector3i& t : mesh.triangles) {
        FG_THROW_UNLESS(t.minCoeff() >= 0 && t.maxCoeff() < nv, what, ": the mesh", source,
                        " has a triangle (", t.transpose(), ") with a vertex index outside [0, ",
                        nv, ")");
        triangles.emplace_back(t[0], t[1], t[2]);
      }
      g.kind = Kind::kMesh;
      g.mesh = shape.mesh;
      g.center_G = box.center();
      for (const Vector3d& v : mesh.vertices) {
        g.bound_radius = std::max(g.bound_radius, (v - g.center_G).norm());
      }
      auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      bvh->beginModel(static_cast<int>(triangles.size()), nv);
      bvh->addSubModel(mesh.vertices, triangles);
      bvh->endModel();
      g.fcl = bvh;
      if (ClosedConvex(mesh, &g.planes_G)) {
        g.convex = true;
        // Distinct face and edge directions (up to sign), the separating-axis candidates.
        auto add_direction = [](std::vector<Vector3d>* list, const Vector3d& u) {
          for (const Vector3d& v : *list) {
            if (std::abs(v.dot(u)) > 1.0 - 1e-12) return;
          }
          list->push_back(u);
        };
        for (const Eigen::Vector4d& plane : g.planes_G) {
          add_direction(&g.face_normals_G, plane.head<3>());
        }
        // Edges between coplanar triangles (the diagonals of a triangulated face) are not
        // edges of the polytope; keep the others, once each.
        std::unordered_map<std::uint64_t, int> first_face;
        for (int f = 0; f < static_cast<int>(mesh.triangles.size()); ++f) {
          const Eigen::Vector3i& t = mesh.triangles[f];
          for (int k = 0; k < 3; ++k) {
            const int i = std::min(t[k], t[(k + 1) % 3]);
            const int j = std::max(t[k], t[(k + 1) % 3]);
            const std::uint64_t key = (static_cast<std::uint64_t>(i) << 32) | j;
            const auto [it, first] = first_face.emplace(key, f);
            if (first) continue;
            const Vector3d n0 = g.planes_G[it->second].head<3>();
            const Vector3d n1 = g.planes_G[f].head<3>();
            if (n0.dot(n1) > 1.0 - 1e-12) continue;
            g.edges.emplace_back(i, j);
            add_direction(&g.edge_directions_G, (mesh.vertices[j] - mesh.vertices[i]).normalized());
          }
        }
      } else {
        g.planes_G.clear();
      }
      break;
    }
  }
  return g;
}

// ---------------------------------------------------------------------------------------------
// Support functions of convex geometries: penetration depths where FCL's are unreliable.

bool IsConvex(const Geometry& g) {
  return g.kind == Kind::kSphere || g.kind == Kind::kCapsule || g.kind == Kind::kBox ||
         g.kind == Kind::kCylinder || (g.kind == Kind::kMesh && g.convex);
}

// The point of convex g (pose X_WG) that is extreme in direction v (world); where that is an
// edge or a face, its point nearest `target` (world).
Vector3d Support(const Geometry& g, const Isometry3d& X_WG, const Vector3d& v,
                 const Vector3d& target) {
  const Matrix3d& R = X_WG.linear();
  const Vector3d w = R.transpose() * v;
  const double w_norm = w.norm();
  if (!(w_norm > 0.0)) return X_WG.translation();
  const Vector3d u = w / w_norm;
  const Vector3d t = R.transpose() * (target - X_WG.translation());
  constexpr double kFlat = 1e-9;  // |u_i| below this: a face or edge faces v
  auto pick = [&](double ui, double half, double ti) {
    return ui > kFlat ? half : ui < -kFlat ? -half : std::min(half, std::max(-half, ti));
  };
  Vector3d x = Vector3d::Zero();
  switch (g.kind) {
    case Kind::kSphere:
      x = g.radius * u;
      break;
    case Kind::kCapsule:
      x = Vector3d(0.0, 0.0, pick(u.z(), g.half_length, t.z())) + g.radius * u;
      break;
    case Kind::kBox:
      for (int k = 0; k < 3; ++k) x[k] = pick(u[k], g.half_size[k], t[k]);
      break;
    case Kind::kCylinder: {
      const double radial = std::hypot(u.x(), u.y());
      Eigen::Vector2d xy = t.head<2>();
      if (radial > kFlat) {
        xy = (g.radius / radial) * u.head<2>();
      } else if (xy.norm() > g.radius) {
        xy *= g.radius / xy.norm();  // a cap faces v: its point nearest the target
      }
      x << xy.x(), xy.y(), pick(u.z(), g.half_length, t.z());
      break;
    }
    case Kind::kMesh: {
      double best = -kInf;
      for (const Vector3d& vertex : g.mesh->vertices) {
        const double h = vertex.dot(w);
        if (h > best) {
          best = h;
          x = vertex;
        }
      }
      break;
    }
    case Kind::kOctree:
      break;
  }
  return X_WG * x;
}

// The shape a penetration search sees on one side: the exact geometry for boxes and convex
// meshes, the core (centre or segment, radius apart) of a sphere or capsule, and for
// cylinders either the exact shape or, for the finite candidate set of the separating-axis
// search, an inscribed prism of kPrismSides sides.
struct View {
  const Geometry* g = nullptr;
  Isometry3d X = Isometry3d::Identity();
};
constexpr int kPrismSides = 64;
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

// The support point of the view in direction n (world); `prism` selects the inscribed prism of
// a cylinder. Ties go to the point nearest `target`.
Vector3d ViewSupport(const View& v, const Vector3d& n, bool prism, const Vector3d& target) {
  const Geometry& g = *v.g;
  if (IsSwept(g)) {
    const Vector3d axis = v.X.linear().col(2);
    const double a = n.dot(axis);
    double z = a > 1e-9 ? g.half_length : -g.half_length;
    if (std::abs(a) <= 1e-9) {
      z = std::min(g.half_length, std::max(-g.half_length, axis.dot(target - v.X.translation())));
    }
    return v.X.translation() + z * axis;
  }
  if (g.kind == Kind::kCylinder && prism) {
    const Vector3d w = v.X.linear().transpose() * n;
    const double step = kTwoPi / kPrismSides;
    const double k = std::round(std::atan2(w.y(), w.x()) / step);
    const double z = w.z() > 1e-9 ? g.half_length : w.z() < -1e-9 ? -g.half_length : 0.0;
    return v.X * Vector3d(g.radius * std::cos(k * step), g.radius * std::sin(k * step), z);
  }
  return Support(g, v.X, n, target);
}

// How far A must move along the unit n (from B toward A) to clear B. Its minimum over n is the
// penetration depth; a negative value means n separates them.
double ViewOverlap(const View& a, const View& b, const Vector3d& n, bool prism) {
  return n.dot(ViewSupport(b, n, prism, b.X.translation())) -
         n.dot(ViewSupport(a, -n, prism, a.X.translation()));
}

// Calls f(unit direction, world) for the face normals of the view's polytope (one of each
// antiparallel pair), and for its edge directions.
template <typename F>
void ForEachFace(const View& v, F f) {
  const Geometry& g = *v.g;
  const Matrix3d R = v.X.linear();
  if (g.kind == Kind::kBox) {
    for (int k = 0; k < 3; ++k) f(Vector3d(R.col(k)));
  } else if (g.kind == Kind::kMesh) {
    for (const Vector3d& normal : g.face_normals_G) f(Vector3d(R * normal));
  } else if (g.kind == Kind::kCylinder) {
    const double step = kTwoPi / kPrismSides;
    for (int k = 0; k < kPrismSides / 2; ++k) {
      const double angle = (k + 0.5) * step;
      f(Vector3d(R * Vector3d(std::cos(angle), std::sin(angle), 0.0)));
    }
    f(Vector3d(R.col(2)));
  }
}

template <typename F>
void ForEachEdge(const View& v, F f) {
  const Geometry& g = *v.g;
  const Matrix3d R = v.X.linear();
  if (g.kind == Kind::kBox) {
    for (int k = 0; k < 3; ++k) f(Vector3d(R.col(k)));
  } else if (g.kind == Kind::kMesh) {
    for (const Vector3d& edge : g.edge_directions_G) f(Vector3d(R * edge));
  } else if (g.kind == Kind::kCylinder) {
    const double step = kTwoPi / kPrismSides;
    for (int k = 0; k < kPrismSides / 2; ++k) {
      const double angle = (k + 0.5) * step;
      f(Vector3d(R * Vector3d(-std::sin(angle), std::cos(angle), 0.0)));
    }
    f(Vector3d(R.col(2)));
  } else if (g.kind == Kind::kCapsule && g.half_length > 0.0) {
    f(Vector3d(R.col(2)));
  }
}

long NumEdges(const View& v) {
  switch (v.g->kind) {
    case Kind::kBox:
      return 3;
    case Kind::kMesh:
      return static_cast<long>(v.g->edge_directions_G.size());
    case Kind::kCylinder:
      return kPrismSides / 2 + 1;
    case Kind::kCapsule:
      return v.g->half_length > 0.0 ? 1 : 0;
    default:
      return 0;
  }
}

// Pattern search for a smaller overlap of the exact shapes on the unit sphere, from *n.
void RefineDirection(const View& a, const View& b, Vector3d* n, double* overlap) {
  double step = 0.02;  // [rad]
  for (int evaluations = 0; step > 1e-10 && evaluations < 1500;) {
    const Vector3d t1 = AnyPerpendicular(*n);
    const Vector3d t2 = n->cross(t1);
    bool improved = false;
    for (int k = 0; k < 8 && !improved; ++k) {
      const double angle = (k + 0.5 * (evaluations % 2)) * (kTwoPi / 8.0);
      const Vector3d m = (*n + step * (std::cos(angle) * t1 + std::sin(angle) * t2)).normalized();
      const double o = ViewOverlap(a, b, m, false);
      ++evaluations;
      if (o < *overlap) {
        *overlap = o;
        *n = m;
        improved = true;
      }
    }
    step = improved ? std::min(0.1, 2.0 * step) : 0.5 * step;
  }
}

// Least overlap of two views (exact shapes) and its direction, from B toward A. The
// separating-axis candidates (face normals, edge × edge) make it exact for polytopes; with a
// cylinder they come from its inscribed prism, and a local search refines the best.
double LeastOverlap(const View& a, const View& b, Vector3d* best_n) {
  const bool cylinder = a.g->kind == Kind::kCylinder || b.g->kind == Kind::kCylinder;
  double best = kInf;
  auto test = [&](const Vector3d& u) {
    for (const Vector3d& n : {u, Vector3d(-u)}) {
      const double o = ViewOverlap(a, b, n, cylinder);
      if (o < best) {
        best = o;
        *best_n = n;
      }
    }
  };
  ForEachFace(a, test);
  ForEachFace(b, test);
  const bool crosses = NumEdges(a) * NumEdges(b) <= 40000;
  if (crosses) {
    ForEachEdge(a, [&](const Vector3d& e) {
      ForEachEdge(b, [&](const Vector3d& f) {
        const Vector3d c = e.cross(f);
        const double norm = c.norm();
        if (norm > 1e-9) test(c / norm);
      });
    });
  }
  if (!std::isfinite(best)) {
    const Vector3d toward_A = a.X.translation() - b.X.translation();
    *best_n = toward_A.norm() > 0.0 ? Vector3d(toward_A.normalized()) : Vector3d::UnitZ();
  }
  best = ViewOverlap(a, b, *best_n, false);  // the exact shapes
  if (cylinder || !crosses) RefineDirection(a, b, best_n, &best);
  return best;
}

// The support feature of a view in direction n (world, unit): a vertex (p0 = p1), an edge
// [p0, p1], or a face, given by its point nearest `target` (p0 = p1, face = true).
struct Feature {
  Vector3d p0 = Vector3d::Zero();
  Vector3d p1 = Vector3d::Zero();
  bool face = false;
  bool edge() const { return !face && (p1 - p0).squaredNorm() > 0.0; }
};

Feature SupportFeature(const View& v, const Vector3d& n, const Vector3d& target) {
  constexpr double kFlat = 1e-9;
  const Geometry& g = *v.g;
  const Matrix3d R = v.X.linear();
  const Vector3d w = R.transpose() * n;
  Feature f;
  auto free_axes_box = [&](const Vector3d& h) {
    // Coordinates fixed by the sign of w, free ones span the feature.
    Vector3d x;
    int free_count = 0, free_axis = -1;
    const Vector3d t = R.transpose() * (target - v.X.translation());
    for (int k = 0; k < 3; ++k) {
      if (w[k] > kFlat) {
        x[k] = h[k];
      } else if (w[k] < -kFlat) {
        x[k] = -h[k];
      } else {
        x[k] = std::min(h[k], std::max(-h[k], t[k]));
        ++free_count;
        free_axis = k;
      }
    }
    f.p0 = f.p1 = v.X * x;
    if (free_count == 1) {
      Vector3d x0 = x, x1 = x;
      x0[free_axis] = -h[free_axis];
      x1[free_axis] = h[free_axis];
      f.p0 = v.X * x0;
      f.p1 = v.X * x1;
    } else if (free_count > 1) {
      f.face = true;
    }
  };
  if (IsSwept(g)) {
    // The core: an end, or the whole segment where it is square to n.
    const Vector3d axis = R.col(2) * g.half_length;
    if (std::abs(w.z()) <= kFlat && g.half_length > 0.0) {
      f.p0 = v.X.translation() - axis;
      f.p1 = v.X.translation() + axis;
    } else {
      f.p0 = f.p1 = v.X.translation() + (w.z() > 0.0 ? axis : Vector3d(-axis));
    }
    return f;
  }
  switch (g.kind) {
    case Kind::kBox:
      free_axes_box(g.half_size);
      break;
    case Kind::kCylinder: {
      f.p0 = f.p1 = Support(g, v.X, n, target);
      const double radial = std::hypot(w.x(), w.y());
      if (radial <= kFlat) {
        f.face = true;  // a cap
      } else if (std::abs(w.z()) <= kFlat) {
        const Vector3d rim = (g.radius / radial) * Vector3d(w.x(), w.y(), 0.0);  // a side line
        f.p0 = v.X * Vector3d(rim.x(), rim.y(), -g.half_length);
        f.p1 = v.X * Vector3d(rim.x(), rim.y(), g.half_length);
      }
      break;
    }
    case Kind::kMesh: {
      // The vertices within rounding of the support: one, two (an edge) or more (a face).
      double best = -kInf;
      for (const Vector3d& vertex : g.mesh->vertices) best = std::max(best, vertex.dot(w));
      const double tol = 1e-9 * (1.0 + g.bound_radius);
      int count = 0;
      Vector3d sum = Vector3d::Zero();
      for (const Vector3d& vertex : g.mesh->vertices) {
        if (vertex.dot(w) < best - tol) continue;
        if (count == 0) f.p0 = v.X * vertex;
        if (count == 1) f.p1 = v.X * vertex;
        sum += vertex;
        ++count;
      }
      if (count == 1) f.p1 = f.p0;
      if (count > 2) {
        f.face = true;
        f.p0 = f.p1 = v.X * Vector3d(sum / count);
      }
      break;
    }
    default:
      f.p0 = f.p1 = v.X.translation();
  }
  return f;
}

// Witness points of a penetration of depth o along n (from B toward A): on the support
// features of A (toward −n) and B (toward n), on one line along n, and for an edge–edge
// contact at the edges' closest points, so that ∂d/∂q = nᵀ(J_A p_A − J_B p_B) holds.
void PenetrationWitness(const View& a, const View& b, const Vector3d& n, double o, Vector3d* p_A,
                        Vector3d* p_B) {
  const Feature fa = SupportFeature(a, -n, b.X * b.g->center_G);
  const Feature fb = SupportFeature(b, n, a.X * a.g->center_G);
  if (!fb.face && !fb.edge()) {
    *p_B = fb.p0;
    *p_A = *p_B - o * n;
    return;
  }
  if (!fa.face && !fa.edge()) {
    *p_A = fa.p0;
  } else if (fa.edge() && fb.edge() &&
             (fa.p1 - fa.p0).cross(fb.p1 - fb.p0).norm() >
                 1e-9 * (fa.p1 - fa.p0).norm() * (fb.p1 - fb.p0).norm()) {
    Vector3d c_b;
    ClosestSegmentSegment(fa.p0, fa.p1, fb.p0, fb.p1, p_A, &c_b);
  } else if (fa.edge()) {
    // A's edge against B's face (or a parallel edge): its point nearest B's feature.
    Vector3d c_b;
    ClosestSegmentSegment(fa.p0, fa.p1, fb.p0, fb.p1, p_A, &c_b);
  } else {
    *p_A = fa.p0;
  }
  *p_B = *p_A + o * n;
}

// Golden-section minimum over t ∈ [0, 1] of a convex function.
template <typename F>
double MinimizeConvex(F f) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = 0.0, hi = 1.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 90; ++i) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  return 0.5 * (lo + hi);
}

// Nearest point q of a cylinder (its frame) to p; returns the distance (0 inside).
double PointCylinder(const Vector3d& p, double radius, double half_length, Vector3d* q) {
  const double rho = std::hypot(p.x(), p.y());
  *q = p;
  if (rho > radius) q->head<2>() *= radius / rho;
  q->z() = std::min(half_length, std::max(-half_length, p.z()));
  return (p - *q).norm();
}

// Distance from the segment [p0, p1] (world) to convex geometry X (cylinder or convex mesh),
// 0 where they meet; s on the segment, q on X.
double SegmentConvexDistance(const Vector3d& p0, const Vector3d& p1, const Geometry& X,
                             const Isometry3d& X_WX, Vector3d* s, Vector3d* q) {
  const Isometry3d X_XW = X_WX.inverse();
  if (X.kind == Kind::kCylinder) {
    const Vector3d a = X_XW * p0;
    const Vector3d w = X_XW * p1 - a;
    Vector3d c;
    const double t = MinimizeConvex(
        [&](double t) { return PointCylinder(a + t * w, X.radius, X.half_length, &c); });
    const double dist = PointCylinder(a + t * w, X.radius, X.half_length, &c);
    *s = X_WX * Vector3d(a + t * w);
    *q = X_WX * c;
    return dist;
  }
  // A convex mesh: 0 if an end is inside, else the distance to the nearest triangle.
  for (const Vector3d& end : {p0, p1}) {
    const Vector3d e = X_XW * end;
    bool inside = true;
    for (const Eigen::Vector4d& plane : X.planes_G) {
      inside = inside && plane.head<3>().dot(e) <= plane[3];
    }
    if (inside) {
      *s = *q = end;
      return 0.0;
    }
  }
  double best = kInf;
  const std::vector<Vector3d>& v = X.mesh->vertices;
  for (const Eigen::Vector3i& t : X.mesh->triangles) {
    Vector3d ss = p0, qq = p0;
    ClosestSegmentTriangle(p0, p1, X_WX * v[t[0]], X_WX * v[t[1]], X_WX * v[t[2]], &ss, &qq);
    const double d = (ss - qq).norm();
    if (d < best) {
      best = d;
      *s = ss;
      *q = qq;
    }
  }
  return best;
}

// Signed distance of two convex geometries, at least one a cylinder or a convex mesh, that FCL
// reports in contact (or all but). Exact for polytopes, for spheres and capsules whose core
// stays outside, and for a sphere's centre inside a cylinder; otherwise, with a cylinder,
// within the inscribed prism's error, radius·(1 − cos(π / kPrismSides)) ≈ 1.2e-3 radius, and
// never shallower than the truth.
Result ConvexContact(const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                     const Isometry3d& X_WB) {
  Result r;
  r.method = DistanceMethod::kAnalytic;
  if (IsSwept(A) || IsSwept(B)) {
    const bool a_swept = IsSwept(A);
    const Geometry& S = a_swept ? A : B;
    const Geometry& X = a_swept ? B : A;
    const Isometry3d& X_WS = a_swept ? X_WA : X_WB;
    const Isometry3d& X_WX = a_swept ? X_WB : X_WA;
    const Vector3d half = X_WS.linear().col(2) * S.half_length;
    const Vector3d p0 = X_WS.translation() - half;
    const Vector3d p1 = X_WS.translation() + half;
    Vector3d s = p0, q = p0;
    const double core = SegmentConvexDistance(p0, p1, X, X_WX, &s, &q);
    if (core > kTouch_m) {
      r.n = (s - q) / core;
      r.d = core - S.radius;
      r.p_A = s - S.radius * r.n;
      r.p_B = q;
    } else if (X.kind == Kind::kCylinder && S.half_length == 0.0) {
      // A sphere's centre inside a cylinder: out through the side or a cap, exactly.
      const Vector3d c = X_WX.inverse() * X_WS.translation();
      const double rho = std::hypot(c.x(), c.y());
      const double side = X.radius - rho;
      const double cap = X.half_length - std::abs(c.z());
      Vector3d n_X = Vector3d::UnitZ() * (c.z() >= 0.0 ? 1.0 : -1.0);
      if (side < cap) {
        n_X = rho > 0.0 ? Vector3d(c.x() / rho, c.y() / rho, 0.0) : Vector3d::UnitX();
      }
      const double depth = std::min(side, cap);
      r.n = X_WX.linear() * n_X;
      r.d = -depth - S.radius;
      r.p_A = X_WS.translation() - S.radius * r.n;
      r.p_B = X_WS.translation() + depth * r.n;
    } else {
      // The core itself enters X.
      const View core_view{&S, X_WS};
      const View x_view{&X, X_WX};
      Vector3d n;
      const double o = LeastOverlap(core_view, x_view, &n);
      if (X.kind == Kind::kCylinder) r.method = DistanceMethod::kEstimate;
      Vector3d c, c_X;
      PenetrationWitness(core_view, x_view, n, o, &c, &c_X);
      r.n = n;
      r.d = -o - S.radius;
      r.p_A = c - S.radius * n;
      r.p_B = c_X;
    }
    return a_swept ? r : Flipped(r);
  }
  const View a{&A, X_WA};
  const View b{&B, X_WB};
  Vector3d n;
  const double o = LeastOverlap(a, b, &n);
  if (A.kind == Kind::kCylinder || B.kind == Kind::kCylinder) r.method = DistanceMethod::kEstimate;
  r.n = n;
  r.d = -o;
  PenetrationWitness(a, b, n, o, &r.p_A, &r.p_B);
  return r;
}

// ---------------------------------------------------------------------------------------------
// The FCL paths.

// `below`: only a distance below it is wanted (an octree's cells no nearer are not searched;
// if none is, the result's d is `below`, method kNone).
Result GeometryDistance(const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                        const Isometry3d& X_WB, double below = kInf);

// A reference point of `other` (world) that lies inside it.
Vector3d InteriorPoint(const Geometry& other, const Isometry3d& X_WO) {
  if (other.kind == Kind::kMesh) return X_WO * other.mesh->vertices.front();
  return X_WO * other.center_G;
}

// True if convex mesh M contains a point of `other` (a case the surface distance misses).
bool ContainsPointOf(const Geometry& M, const Isometry3d& X_WM, const Geometry& other,
                     const Isometry3d& X_WO) {
  if (!M.convex || other.kind == Kind::kOctree) return false;
  const Vector3d p_M = X_WM.inverse() * InteriorPoint(other, X_WO);
  for (const Eigen::Vector4d& plane : M.planes_G) {
    if (plane.head<3>().dot(p_M) > plane[3]) return false;
  }
  return true;
}

// Outward unit normal of triangle `tri` of mesh M, world.
Vector3d TriangleNormal(const Geometry& M, const Isometry3d& X_WM, std::intptr_t tri) {
  const Eigen::Vector3i& t = M.mesh->triangles[tri];
  const std::vector<Vector3d>& v = M.mesh->vertices;
  const Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
  const double norm = n.norm();
  return norm > 0.0 ? Vector3d(X_WM.linear() * (n / norm)) : Vector3d::UnitZ();
}

// Distance of swept sphere S (body A) to triangle `tri` of mesh M (body B), exact; where the
// core touches the triangle the normal is the triangle's. False for an invalid index.
bool SweptTriangle(const Geometry& S, const Isometry3d& X_WS, const Geometry& M,
                   const Isometry3d& X_WM, std::intptr_t tri, Result* r) {
  if (tri < 0 || tri >= static_cast<std::intptr_t>(M.mesh->triangles.size())) return false;
  const Eigen::Vector3i& t = M.mesh->triangles[tri];
  const Vector3d a = X_WM * M.mesh->vertices[t[0]];
  const Vector3d b = X_WM * M.mesh->vertices[t[1]];
  const Vector3d c = X_WM * M.mesh->vertices[t[2]];
  const Vector3d p0 = X_WS * Vector3d(0.0, 0.0, -S.half_length);
  const Vector3d p1 = X_WS * Vector3d(0.0, 0.0, S.half_length);
  Vector3d s, q;
  ClosestSegmentTriangle(p0, p1, a, b, c, &s, &q);
  const double core = (s - q).norm();
  if (core > kTouch_m) {
    r->n = (s - q) / core;
  } else {
    r->n = TriangleNormal(M, X_WM, tri);
    if (r->n.dot(X_WS.translation() - q) < 0.0) r->n = -r->n;
  }
  r->d = core - S.radius;
  r->p_A = s - S.radius * r->n;
  r->p_B = s - core * r->n;
  r->method = DistanceMethod::kFcl;
  return true;
}

// A normal for when nothing better is known: from B's bounding centre toward A's.
Vector3d FallbackNormal(const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                        const Isometry3d& X_WB) {
  const Vector3d v = X_WA * A.center_G - X_WB * B.center_G;
  const double norm = v.norm();
  return norm > kTouch_m ? Vector3d(v / norm) : Vector3d::UnitZ();
}

// Convex geometry X (body A) against the occupied cells of octree O (body B), by branch and
// bound down the octree: a node's box bounds the distance to every cell in it, children are
// visited nearest first, and nodes no nearer than the best so far are skipped. Each cell is a
// box for this library's routines. Apart, that is the exact distance to the union of cells; in
// contact the deepest cell decides, an estimate of the penetration of the union (exact while
// one cell is entered). Cells no nearer than `below` are not searched (the caller wants only a
// distance below it): the same result where one is, else d = below, method kNone. Does not
// allocate.
class OctreeSearch {
 public:
  OctreeSearch(const Geometry& X, const Isometry3d& X_WX, const Geometry& O, const Isometry3d& X_WO,
               double below = kInf)
      : X_(X),
        X_WX_(X_WX),
        O_(O),
        X_WO_(X_WO),
        tree_(*O.octree),
        exact_bound_(IsSwept(X) || X.kind == Kind::kBox),
        centre_O_(X_WO.inverse() * (X_WX * X.center_G)) {
    cell_.kind = Kind::kBox;
    cell_.fcl = std::shared_ptr<fcl::CollisionGeometryd>(std::shared_ptr<void>(), &fcl_box_);
    best_.d = below;
  }

  Result Run() {
    const octomap::OcTreeNode* root = tree_.getRoot();
    if (root != nullptr) Visit(root, Vector3d::Zero(), 0.5 * tree_.getNodeSize(0));
    if (best_.d < 0.0) best_.method = DistanceMethod::kEstimate;
    return best_;
  }

 private:
  // The node's box (centre c in O, half size h) as a cell geometry, and a lower bound on the
  // distance from X to anything in it.
  double Bound(const Vector3d& c, double h) {
    if (exact_bound_) return Distance(c, h).d;
    const double outside =
        ((centre_O_ - c).cwiseAbs() - Vector3d::Constant(h)).cwiseMax(0.0).norm();
    return outside - X_.bound_radius;
  }

  Result Distance(const Vector3d& c, double h) {
    cell_.half_size.setConstant(h);
    cell_.bound_radius = h * std::sqrt(3.0);
    fcl_box_.side.setConstant(2.0 * h);
    return GeometryDistance(X_, X_WX_, cell_, X_WO_ * Eigen::Translation3d(c));
  }

  void Visit(const octomap::OcTreeNode* node, const Vector3d& c, double h) {
    if (!tree_.isNodeOccupied(node)) return;  // inner nodes hold their children's maximum
    if (!tree_.nodeHasChildren(node)) {
      const Result r = Distance(c, h);
      if (r.d < best_.d) best_ = r;
      return;
    }
    // Children nearest first.
    const octomap::OcTreeNode* child[8];
    Vector3d centre[8];
    double bound[8];
    int order[8];
    int count = 0;
    for (unsigned i = 0; i < 8; ++i) {
      if (!tree_.nodeChildExists(node, i)) continue;
      child[count] = tree_.getNodeChild(node, i);
      if (!tree_.isNodeOccupied(child[count])) continue;
      centre[count] = c + 0.5 * h * Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
      bound[count] = Bound(centre[count], 0.5 * h);
      order[count] = count;
      ++count;
    }
    for (int k = 1; k < count; ++k) {  // insertion sort of at most 8
      for (int j = k; j > 0 && bound[order[j]] < bound[order[j - 1]]; --j) {
        std::swap(order[j], order[j - 1]);
      }
    }
    for (int k = 0; k < count; ++k) {
      const int i = order[k];
      if (bound[i] >= best_.d) break;
      Visit(child[i], centre[i], 0.5 * h);
    }
  }

  const Geometry& X_;
  const Isometry3d& X_WX_;
  const Geometry& O_;
  const Isometry3d& X_WO_;
  const octomap::OcTree& tree_;
  const bool exact_bound_;   // the node-box distance is cheap and exact: use it as the bound
  const Vector3d centre_O_;  // X's bounding-sphere centre in O
  fcl::Boxd fcl_box_{1.0, 1.0, 1.0};
  Geometry cell_;
  Result best_;
};

// FCL's unsigned distance: the smaller of both argument orders. Each is an upper bound (its
// points lie on the shapes), but the independent GJK occasionally stops short: two boxes were
// seen 0.0928 m apart by FCL, 0.0765 m in truth, and right again with the poses rounded at
// 1e-16; the reversed query fails independently.
struct FclApart {
  double d = kInf;
  Vector3d q_A = Vector3d::Zero();
  Vector3d q_B = Vector3d::Zero();
  std::intptr_t part_A = -1;  // triangle index, for meshes
  std::intptr_t part_B = -1;
};

FclApart FclUnsigned(const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                     const Isometry3d& X_WB) {
  FclApart best;
  const fcl::DistanceRequestd request(true, false, 0.0, 0.0, kFclTolerance, fcl::GST_INDEP);
  for (const bool a_first : {true, false}) {
    fcl::DistanceResultd result;
    if (a_first) {
      fcl::distance(A.fcl.get(), X_WA, B.fcl.get(), X_WB, request, result);
    } else {
      fcl::distance(B.fcl.get(), X_WB, A.fcl.get(), X_WA, request, result);
    }
    if (!(result.min_distance < best.d)) continue;
    const bool first_is_a = result.o1 == A.fcl.get();  // FCL may reorder (fcl#504)
    best.d = result.min_distance;
    best.q_A = result.nearest_points[first_is_a ? 0 : 1];
    best.q_B = result.nearest_points[first_is_a ? 1 : 0];
    best.part_A = first_is_a ? result.b1 : result.b2;
    best.part_B = first_is_a ? result.b2 : result.b1;
  }
  return best;
}

Result ApartResult(const FclApart& f, const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                   const Isometry3d& X_WB) {
  Result r;
  r.method = DistanceMethod::kFcl;
  r.d = f.d;
  r.p_A = f.q_A;
  r.p_B = f.q_B;
  const Vector3d v = f.q_A - f.q_B;
  const double norm = v.norm();
  r.n = norm > 0.5 * r.d ? Vector3d(v / norm) : FallbackNormal(A, X_WA, B, X_WB);
  return r;
}

// Segment [p0, p1] (world) against a box or convex mesh: its distance, with s on the segment
// and q on the polytope (0 where they meet).
double SegmentPolytopeDistance(const Vector3d& p0, const Vector3d& p1, const Geometry& P,
                               const Isometry3d& X_WP, Vector3d* s, Vector3d* q) {
  if (P.kind == Kind::kMesh) return SegmentConvexDistance(p0, p1, P, X_WP, s, q);
  const Isometry3d X_PW = X_WP.inverse();
  const Vector3d a = X_PW * p0;
  const Vector3d w = X_PW * p1 - a;
  const Vector3d s_P = a + SegmentBoxParameter(a, w, P.half_size) * w;
  const Vector3d q_P = s_P.cwiseMax(-P.half_size).cwiseMin(P.half_size);
  *s = X_WP * s_P;
  *q = X_WP * q_P;
  return (s_P - q_P).norm();
}

// Calls f(end0, end1) (world) for every edge of a box or convex mesh.
template <typename F>
void ForEachEdgeSegment(const Geometry& P, const Isometry3d& X_WP, F f) {
  if (P.kind == Kind::kMesh) {
    for (const auto& [i, j] : P.edges) f(X_WP * P.mesh->vertices[i], X_WP * P.mesh->vertices[j]);
    return;
  }
  const Vector3d& h = P.half_size;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3;
    const int j = (k + 2) % 3;
    for (const double si : {-1.0, 1.0}) {
      for (const double sj : {-1.0, 1.0}) {
        Vector3d e0;
        e0[i] = si * h[i];
        e0[j] = sj * h[j];
        e0[k] = -h[k];
        Vector3d e1 = e0;
        e1[k] = h[k];
        f(X_WP * e0, X_WP * e1);
      }
    }
  }
}

// Two convex polytopes (boxes, convex meshes) apart: the least distance of the edges of each
// to the other (a closest pair always has a point on an edge). False if they meet.
bool PolytopesApart(const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                    const Isometry3d& X_WB, Result* r) {
  ClosestPairs closest;
  ForEachEdgeSegment(A, X_WA, [&](const Vector3d& e0, const Vector3d& e1) {
    Vector3d s = e0, q = e0;
    const double d = SegmentPolytopeDistance(e0, e1, B, X_WB, &s, &q);
    closest.Add(d * d, s, q);
  });
  ForEachEdgeSegment(B, X_WB, [&](const Vector3d& e0, const Vector3d& e1) {
    Vector3d s = e0, q = e0;
    const double d = SegmentPolytopeDistance(e0, e1, A, X_WA, &s, &q);
    closest.Add(d * d, q, s);
  });
  if (!(closest.best > kTouch_m * kTouch_m)) return false;
  r->method = DistanceMethod::kAnalytic;
  r->p_A = closest.sum_A / closest.count;
  r->p_B = closest.sum_B / closest.count;
  r->d = (r->p_A - r->p_B).norm();
  r->n = (r->p_A - r->p_B) / r->d;
  return true;
}

// The point of convex geometry g (box, cylinder or convex mesh) nearest p (world).
Vector3d ClosestPoint(const Geometry& g, const Isometry3d& X_WG, const Vector3d& p) {
  const Vector3d p_G = X_WG.inverse() * p;
  if (g.kind == Kind::kBox)
    return X_WG * Vector3d(p_G.cwiseMax(-g.half_size).cwiseMin(g.half_size));
  if (g.kind == Kind::kCylinder) {
    Vector3d q;
    PointCylinder(p_G, g.radius, g.half_length, &q);
    return X_WG * q;
  }
  bool inside = true;
  for (const Eigen::Vector4d& plane : g.planes_G) {
    inside = inside && plane.head<3>().dot(p_G) <= plane[3];
  }
  if (inside) return p;
  double best = kInf;
  Vector3d q_best = p_G;
  for (const Eigen::Vector3i& t : g.mesh->triangles) {
    const Vector3d q = ClosestPointTriangle(p_G, g.mesh->vertices[t[0]], g.mesh->vertices[t[1]],
                                            g.mesh->vertices[t[2]]);
    if ((q - p_G).squaredNorm() < best) {
      best = (q - p_G).squaredNorm();
      q_best = q;
    }
  }
  return X_WG * q_best;
}

// Polishes a pair of points of two convex geometries apart toward their closest pair by
// alternating projections (each step can only shorten the distance): FCL's GJK witness points
// are good to about 1e-6 m only, and its distance occasionally long.
void AlternatingProjections(const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                            const Isometry3d& X_WB, Vector3d* p_A, Vector3d* p_B) {
  double d = (*p_A - *p_B).norm();
  for (int i = 0; i < 100; ++i) {
    const Vector3d a = ClosestPoint(A, X_WA, *p_B);
    const Vector3d b = ClosestPoint(B, X_WB, a);
    const double next = (a - b).norm();
    if (!(next < d)) break;
    const bool done = d - next < 1e-15;
    *p_A = a;
    *p_B = b;
    d = next;
    if (done) break;
  }
}

Result FclDistance(const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                   const Isometry3d& X_WB, double below) {
  // Convex pairs (one a cylinder or a convex mesh): in this library where it can be exact.
  if (IsConvex(A) && IsConvex(B)) {
    if (IsSwept(A) || IsSwept(B)) return ConvexContact(A, X_WA, B, X_WB);
    if (A.kind != Kind::kCylinder && B.kind != Kind::kCylinder) {
      Result r;
      return PolytopesApart(A, X_WA, B, X_WB, &r) ? r : ConvexContact(A, X_WA, B, X_WB);
    }
    FclApart f = FclUnsigned(A, X_WA, B, X_WB);
    if (!(f.d > kTouch_m)) return ConvexContact(A, X_WA, B, X_WB);
    AlternatingProjections(A, X_WA, B, X_WB, &f.q_A, &f.q_B);
    f.d = (f.q_A - f.q_B).norm();
    return f.d > kTouch_m ? ApartResult(f, A, X_WA, B, X_WB) : ConvexContact(A, X_WA, B, X_WB);
  }
  // An octree against a convex geometry: down the tree, cell by cell.
  if (B.kind == Kind::kOctree && IsConvex(A)) return OctreeSearch(A, X_WA, B, X_WB, below).Run();
  if (A.kind == Kind::kOctree && IsConvex(B)) return Flipped(OctreeSearch(B, X_WB, A, X_WA, below).Run());

  // Non-convex meshes (and octrees against them): FCL's BVH distance, witness points recomputed
  // on FCL's triangle against spheres and capsules.
  const FclApart f = FclUnsigned(A, X_WA, B, X_WB);
  const Vector3d& q_A = f.q_A;
  const std::intptr_t part_A = f.part_A;
  const std::intptr_t part_B = f.part_B;
  const bool inside = ContainsPointOf(A, X_WA, B, X_WB) || ContainsPointOf(B, X_WB, A, X_WA);
  if (f.d > kTouch_m && !inside) {
    Result r;
    if (A.kind == Kind::kMesh && IsSwept(B) && SweptTriangle(B, X_WB, A, X_WA, part_A, &r)) {
      return Flipped(r);
    }
    if (B.kind == Kind::kMesh && IsSwept(A) && SweptTriangle(A, X_WA, B, X_WB, part_B, &r)) {
      return r;
    }
    return ApartResult(f, A, X_WA, B, X_WB);
  }

  // A non-convex mesh (or an octree against one): FCL's contacts.
  fcl::CollisionRequestd collision_request(kMaxContacts, true, 1, false, true, fcl::GST_INDEP,
                                           kFclTolerance);
  fcl::CollisionResultd collision_result;
  fcl::collide(A.fcl.get(), X_WA, B.fcl.get(), X_WB, collision_request, collision_result);
  const std::size_t num_contacts = collision_result.numContacts();
  Result best;
  if (IsSwept(A) || IsSwept(B)) {
    // A swept sphere against the mesh as a surface: exact on every triangle in contact.
    const bool mesh_is_b = B.kind == Kind::kMesh;
    const Geometry& S = mesh_is_b ? A : B;
    const Geometry& M = mesh_is_b ? B : A;
    const Isometry3d& X_WS = mesh_is_b ? X_WA : X_WB;
    const Isometry3d& X_WM = mesh_is_b ? X_WB : X_WA;
    Result r;
    if (SweptTriangle(S, X_WS, M, X_WM, mesh_is_b ? part_B : part_A, &r)) best = r;
    for (std::size_t i = 0; i < num_contacts; ++i) {
      const fcl::Contactd& contact = collision_result.getContact(i);
      const std::intptr_t tri = contact.o1 == M.fcl.get() ? contact.b1 : contact.b2;
      if (SweptTriangle(S, X_WS, M, X_WM, tri, &r) && r.d < best.d) best = r;
    }
    if (std::isfinite(best.d)) {
      best.method = DistanceMethod::kEstimate;
      return mesh_is_b ? best : Flipped(best);
    }
  }
  best.method = DistanceMethod::kEstimate;
  if (num_contacts == 0) {
    // FCL's queries disagree (a touching contact): report touching.
    best.d = 0.0;
    best.p_A = q_A;
    best.p_B = q_A;
    best.n = FallbackNormal(A, X_WA, B, X_WB);
    return best;
  }
  // The deepest contact (sphere–triangle depths come negative; the magnitude is right), with
  // the normal of its triangle.
  std::size_t deepest = 0;
  for (std::size_t i = 1; i < num_contacts; ++i) {
    if (std::abs(collision_result.getContact(i).penetration_depth) >
        std::abs(collision_result.getContact(deepest).penetration_depth)) {
      deepest = i;
    }
  }
  const fcl::Contactd& contact = collision_result.getContact(deepest);
  const std::intptr_t tri_A = contact.o1 == A.fcl.get() ? contact.b1 : contact.b2;
  const std::intptr_t tri_B = contact.o1 == A.fcl.get() ? contact.b2 : contact.b1;
  auto valid = [](const Geometry& g, std::intptr_t tri) {
    return g.kind == Kind::kMesh && tri >= 0 &&
           tri < static_cast<std::intptr_t>(g.mesh->triangles.size());
  };
  if (valid(B, tri_B)) {
    best.n = TriangleNormal(B, X_WB, tri_B);
  } else if (valid(A, tri_A)) {
    best.n = -TriangleNormal(A, X_WA, tri_A);
  } else {
    best.n = FallbackNormal(A, X_WA, B, X_WB);
  }
  best.d = -std::abs(contact.penetration_depth);
  best.p_A = contact.pos + (0.5 * best.d) * best.n;
  best.p_B = contact.pos - (0.5 * best.d) * best.n;
  return best;
}

Result GeometryDistance(const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                        const Isometry3d& X_WB, double below) {
  if (IsSwept(A) && IsSwept(B)) {
    const Vector3d a_half = X_WA.linear().col(2) * A.half_length;
    const Vector3d b_half = X_WB.linear().col(2) * B.half_length;
    const Vector3d& ca = X_WA.translation();
    const Vector3d& cb = X_WB.translation();
    return SweptSweptDistance(ca - a_half, ca + a_half, A.radius, cb - b_half, cb + b_half,
                              B.radius);
  }
  if (IsSwept(A) && B.kind == Kind::kBox) {
    const Vector3d a_half = X_WA.linear().col(2) * A.half_length;
    const Vector3d& ca = X_WA.translation();
    return SweptBoxDistance(ca - a_half, ca + a_half, A.radius, X_WB, B.half_size);
  }
  if (A.kind == Kind::kBox && IsSwept(B)) {
    const Vector3d b_half = X_WB.linear().col(2) * B.half_length;
    const Vector3d& cb = X_WB.translation();
    return Flipped(SweptBoxDistance(cb - b_half, cb + b_half, B.radius, X_WA, A.half_size));
  }
  if (A.kind == Kind::kBox && B.kind == Kind::kBox) {
    return BoxBoxDistance(X_WA, A.half_size, X_WB, B.half_size);
  }
  return FclDistance(A, X_WA, B, X_WB, below);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

const char* ToString(DistanceMethod method) {
  switch (method) {
    case DistanceMethod::kNone:
      return "none";
    case DistanceMethod::kAnalytic:
      return "analytic";
    case DistanceMethod::kFcl:
      return "fcl";
    case DistanceMethod::kEstimate:
      return "estimate";
  }
  return "?";
}

double ProximityPenalty(double distance_m, double threshold_m, double* dc_dd,
                        double penetration_gain) {
  FG_DEMAND(threshold_m >= 0.0 && penetration_gain >= 0.0);
  double c = 0.0;
  double dc = 0.0;
  if (distance_m < threshold_m) {
    const double gap = threshold_m - distance_m;
    c = gap * gap;
    dc = -2.0 * gap;
    if (distance_m < 0.0) {
      c += penetration_gain * distance_m * distance_m;
      dc += 2.0 * penetration_gain * distance_m;
    }
  }
  if (dc_dd != nullptr) *dc_dd = dc;
  return c;
}

std::vector<CollisionPair> MakePairs(const KinematicModel& model,
                                     const std::vector<std::string>& group_a,
                                     const std::vector<std::string>& group_b, double threshold_m) {
  FG_THROW_UNLESS(threshold_m >= 0.0 && std::isfinite(threshold_m), "collision threshold ",
                  threshold_m, " m must be finite and ≥ 0");
  std::vector<int> a_index, b_index;
  for (const std::string& name : group_a) a_index.push_back(model.BodyIndex(name));
  for (const std::string& name : group_b) b_index.push_back(model.BodyIndex(name));
  std::set<std::pair<int, int>> seen;
  std::vector<CollisionPair> pairs;
  for (const int a : a_index) {
    for (const int b : b_index) {
      if (a == b || !seen.insert({std::min(a, b), std::max(a, b)}).second) continue;
      pairs.push_back({a, b, threshold_m, model.body(a).name + "/" + model.body(b).name});
    }
  }
  return pairs;
}

// How far a point p (world) is from geometry G at X_WG, where that is cheap (a box, a sphere's or
// a capsule's core, a cylinder): the distance from p to the closest point of G, 0 inside; −1 for the other
// kinds (no cheap answer).
double CheapPointDistance(const Geometry& G, const Isometry3d& X_WG, const Vector3d& p_W) {
  switch (G.kind) {
    case Kind::kBox: {
      const Vector3d p_G = X_WG.inverse() * p_W;
      return (p_G.cwiseAbs() - G.half_size).cwiseMax(0.0).norm();
    }
    case Kind::kSphere:
      return std::max(0.0, (p_W - X_WG.translation()).norm() - G.radius);
    case Kind::kCapsule: {
      const Vector3d p_G = X_WG.inverse() * p_W;
      const double z = std::clamp(p_G.z(), -G.half_length, G.half_length);
      return std::max(0.0, (p_G - Vector3d(0.0, 0.0, z)).norm() - G.radius);
    }
    case Kind::kCylinder: {
      const Vector3d p_G = X_WG.inverse() * p_W;
      return std::hypot(std::max(0.0, p_G.head<2>().norm() - G.radius),
                        std::max(0.0, std::abs(p_G.z()) - G.half_length));
    }
    default:
      return -1.0;
  }
}

// The gap between two boxes along their six face normals, the largest: a lower bound on their
// distance where positive (a separating axis of the pair, so the projections are that far apart).
double BoxFaceGap(const Geometry& A, const Isometry3d& X_WA, const Geometry& B, const Isometry3d& X_WB) {
  const Eigen::Matrix3d R = X_WA.linear().transpose() * X_WB.linear();  // B's axes in A
  const Vector3d t = X_WA.linear().transpose() * (X_WB.translation() - X_WA.translation());
  const Eigen::Matrix3d R_abs = R.cwiseAbs();
  double gap = -kInf;
  for (int i = 0; i < 3; ++i) {  // A's faces
    gap = std::max(gap, std::abs(t[i]) - A.half_size[i] - R_abs.row(i).dot(B.half_size));
  }
  const Vector3d t_B = R.transpose() * t;
  for (int j = 0; j < 3; ++j) {  // B's faces
    gap = std::max(gap, std::abs(t_B[j]) - B.half_size[j] - R_abs.col(j).dot(A.half_size));
  }
  return gap;
}

// A lower bound on the signed distance of A and B: their bounding spheres' distance, tightened
// by the distance of one's bounding sphere from the other's shape where that is cheap (a long
// box, the table top, has a bounding sphere far larger than itself) and, for two boxes, by their
// gap along the face normals. The tightened bounds are used
// only where it is positive, where the sphere, so the geometry in it, is apart from the shape.
double DistanceLowerBound(const Geometry& A, const Isometry3d& X_WA, const Geometry& B,
                          const Isometry3d& X_WB) {
  const Vector3d c_A = X_WA * A.center_G;
  const Vector3d c_B = X_WB * B.center_G;
  double lower = (c_A - c_B).norm() - A.bound_radius - B.bound_radius;
  if (lower > 0.0) return lower;
  const double to_B = CheapPointDistance(B, X_WB, c_A) - A.bound_radius;
  if (to_B > 0.0) lower = std::max(lower, to_B);
  const double to_A = CheapPointDistance(A, X_WA, c_B) - B.bound_radius;
  if (to_A > 0.0) lower = std::max(lower, to_A);
  if (A.kind == Kind::kBox && B.kind == Kind::kBox) {
    const double gap = BoxFaceGap(A, X_WA, B, X_WB);
    if (gap > 0.0) lower = std::max(lower, gap);
  }
  return lower;
}

// The geometries of a pair's second body whose world poses Compute keeps while it loops over
// the first body's (more are formed again for each).
constexpr std::size_t kMaxLazyPoses = 16;

// A sphere in a body's frame holding every (non-empty) geometry of the body's.
struct BodyBound {
  Vector3d center_B = Vector3d::Zero();
  double radius = -1.0;  // < 0: the body has no geometry to bound
};

struct CollisionModel::Impl {
  int num_dofs = 0;
  std::vector<std::string> body_names;
  std::vector<Geometry> geometries;
  std::vector<std::vector<int>> body_geometries;  // per body, indices into geometries
  std::vector<BodyBound> body_bounds;              // per body
  std::vector<CollisionPair> pairs;

  // After a body's geometries changed: their centres in the body's frame and its bound.
  void UpdateBodyBound(int body) {
    BodyBound bound;
    Vector3d sum = Vector3d::Zero();
    int count = 0;
    for (const int g : body_geometries[body]) {
      Geometry& G = geometries[g];
      G.center_B = G.X_BG * G.center_G;
      if (G.empty) continue;
      sum += G.center_B;
      ++count;
    }
    if (count > 0) {
      bound.center_B = sum / count;
      bound.radius = 0.0;
      for (const int g : body_geometries[body]) {
        const Geometry& G = geometries[g];
        if (!G.empty) bound.radius = std::max(bound.radius, (G.center_B - bound.center_B).norm() + G.bound_radius);
      }
    }
    body_bounds[body] = bound;
  }

  void CheckState(const KinematicState& kin) const {
    const KinematicModel& model = kin.model();
    FG_THROW_UNLESS(
        model.num_bodies() == static_cast<int>(body_names.size()) && model.num_dofs() == num_dofs,
        "the kinematic state is of a model with ", model.num_bodies(), " bodies and ",
        model.num_dofs(), " DoFs; the collision model has ", body_names.size(), " and ", num_dofs);
  }

  // With a finite cutoff, geometry pairs that cannot come closer than it are skipped; if none
  // does, the result has distance +∞ (method kNone): "not closer than the cutoff".
  PairDistance Compute(const KinematicState& kin, int pair_index, double cutoff = kInf) const {
    const CollisionPair& pair = pairs[pair_index];
    const std::vector<int>& list_a = body_geometries[pair.body_a];
    const std::vector<int>& list_b = body_geometries[pair.body_b];
    const Isometry3d& X_WBa = kin.X_WB(pair.body_a);
    const Isometry3d& X_WBb = kin.X_WB(pair.body_b);
    const bool prune = list_a.size() * list_b.size() > 1 || cutoff < kInf;
    PairDistance best;
    best.pair = pair_index;
    best.distance_m = cutoff;
    const BodyBound& bound_a = body_bounds[pair.body_a];
    const BodyBound& bound_b = body_bounds[pair.body_b];
    if (bound_a.radius < 0.0 || bound_b.radius < 0.0) {
      best.distance_m = kInf;  // an octree without occupied cells
      best.method = DistanceMethod::kNone;
      return best;
    }
    // The bodies' bounding spheres apart by the cutoff: no geometry pair comes closer.
    if (cutoff < kInf && (X_WBa * bound_a.center_B - X_WBb * bound_b.center_B).norm() - bound_a.radius -
                                 bound_b.radius >= cutoff) {
      best.distance_m = kInf;
      best.method = DistanceMethod::kNone;
      return best;
    }
    // Geometry poses in the world are formed only for the geometry pairs whose bounding spheres
    // (centres moved by the body pose alone) may beat the best so far.
    Isometry3d X_WB_b[kMaxLazyPoses];
    bool have_b[kMaxLazyPoses] = {};
    for (std::size_t ia = 0; ia < list_a.size(); ++ia) {
      const Geometry& A = geometries[list_a[ia]];
      if (A.empty) continue;
      const Vector3d c_A = X_WBa * A.center_B;
      bool have_a = false;
      Isometry3d X_WA;
      for (std::size_t ib = 0; ib < list_b.size(); ++ib) {
        const Geometry& B = geometries[list_b[ib]];
        if (B.empty) continue;
        if (prune && (c_A - X_WBb * B.center_B).norm() - A.bound_radius - B.bound_radius >= best.distance_m) {
          continue;
        }
        if (!have_a) {
          X_WA = X_WBa * A.X_BG;
          have_a = true;
        }
        Isometry3d X_WB_local;
        const bool cache = ib < kMaxLazyPoses;
        if (cache && !have_b[ib]) {
          X_WB_b[ib] = X_WBb * B.X_BG;
          have_b[ib] = true;
        } else if (!cache) {
          X_WB_local = X_WBb * B.X_BG;
        }
        const Isometry3d& X_WB = cache ? X_WB_b[ib] : X_WB_local;
        if (prune) {
          // Skip what cannot beat the best so far.
          if (DistanceLowerBound(A, X_WA, B, X_WB) >= best.distance_m) continue;
        }
        const Result r = GeometryDistance(A, X_WA, B, X_WB, best.distance_m);
        if (r.d < best.distance_m) {
          best.distance_m = r.d;
          best.p_A_W = r.p_A;
          best.p_B_W = r.p_B;
          best.n_W = r.n;
          best.shape_a = static_cast<int>(ia);
          best.shape_b = static_cast<int>(ib);
          best.method = r.method;
        }
      }
    }
    if (best.shape_a < 0) {
      best.distance_m = kInf;
      best.method = DistanceMethod::kNone;
    }
    return best;
  }
};

CollisionModel::CollisionModel(const KinematicModel& model, std::vector<CollisionPair> pairs)
    : impl_(std::make_unique<Impl>()) {
  Impl& impl = *impl_;
  impl.num_dofs = model.num_dofs();
  impl.body_geometries.resize(model.num_bodies());
  for (int b = 0; b < model.num_bodies(); ++b) {
    const Body& body = model.body(b);
    impl.body_names.push_back(body.name);
    for (int s = 0; s < static_cast<int>(body.collision.size()); ++s) {
      Geometry g = MakeShapeGeometry(body, s);
      g.body = b;
      impl.body_geometries[b].push_back(static_cast<int>(impl.geometries.size()));
      impl.geometries.push_back(std::move(g));
    }
  }
  impl.body_bounds.resize(model.num_bodies());
  for (int b = 0; b < model.num_bodies(); ++b) impl.UpdateBodyBound(b);
  AddPairs(pairs);
}

CollisionModel::~CollisionModel() = default;
CollisionModel::CollisionModel(const CollisionModel& other)
    : impl_(std::make_unique<Impl>(*other.impl_)) {}
CollisionModel& CollisionModel::operator=(const CollisionModel& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
CollisionModel::CollisionModel(CollisionModel&& other) noexcept = default;
CollisionModel& CollisionModel::operator=(CollisionModel&& other) noexcept = default;

int CollisionModel::AddOctree(const OctreeObstacle& obstacle) {
  Impl& impl = *impl_;
  const int num_bodies = static_cast<int>(impl.body_names.size());
  FG_THROW_UNLESS(obstacle.octree != nullptr, "octree '", obstacle.name, "' is null");
  FG_THROW_UNLESS(obstacle.body >= 0 && obstacle.body < num_bodies, "octree '", obstacle.name,
                  "' is attached to body ", obstacle.body, ", outside [0, ", num_bodies, ")");
  FG_THROW_UNLESS(Finite(obstacle.X_BO), "octree '", obstacle.name, "' has a non-finite pose");
  const octomap::OcTree& tree = *obstacle.octree;
  Geometry g;
  g.kind = Kind::kOctree;
  g.body = obstacle.body;
  g.X_BG = obstacle.X_BO;
  g.name = obstacle.name;
  Eigen::AlignedBox3d box;
  if (tree.getRoot() != nullptr) {
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      const octomap::point3d c = it.getCoordinate();
      const double half = 0.5 * it.getSize();
      box.extend(Vector3d(c.x() - half, c.y() - half, c.z() - half));
      box.extend(Vector3d(c.x() + half, c.y() + half, c.z() + half));
    }
  }
  g.empty = box.isEmpty();
  if (!g.empty) {
    g.center_G = box.center();
    g.bound_radius = 0.5 * box.diagonal().norm();
    g.fcl = std::make_shared<fcl::OcTreed>(obstacle.octree);
    g.octree = obstacle.octree;
  }
  std::vector<int>& list = impl.body_geometries[obstacle.body];
  list.push_back(static_cast<int>(impl.geometries.size()));
  impl.geometries.push_back(std::move(g));
  impl.UpdateBodyBound(obstacle.body);
  return static_cast<int>(list.size()) - 1;
}

int CollisionModel::AddOctree(std::shared_ptr<const octomap::OcTree> octree, int body,
                              const Eigen::Isometry3d& X_BO, std::string name) {
  OctreeObstacle obstacle;
  obstacle.octree = std::move(octree);
  obstacle.body = body;
  obstacle.X_BO = X_BO;
  obstacle.name = std::move(name);
  return AddOctree(obstacle);
}

void CollisionModel::AddPairs(const std::vector<CollisionPair>& pairs) {
  Impl& impl = *impl_;
  const int num_bodies = static_cast<int>(impl.body_names.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const CollisionPair& p = pairs[i];
    const std::string what = internal::Concat("collision pair ", impl.pairs.size() + i, " '",
                                              p.name, "' (bodies ", p.body_a, ", ", p.body_b, ")");
    FG_THROW_UNLESS(
        p.body_a >= 0 && p.body_a < num_bodies && p.body_b >= 0 && p.body_b < num_bodies, what,
        ": a body index is outside [0, ", num_bodies, ")");
    FG_THROW_UNLESS(p.body_a != p.body_b, what, ": a body cannot collide with itself");
    for (const int b : {p.body_a, p.body_b}) {
      FG_THROW_UNLESS(!impl.body_geometries[b].empty(), what, ": body '", impl.body_names[b],
                      "' has no collision geometry");
    }
    FG_THROW_UNLESS(p.threshold_m >= 0.0 && std::isfinite(p.threshold_m), what, ": threshold ",
                    p.threshold_m, " m must be finite and ≥ 0");
  }
  impl.pairs.insert(impl.pairs.end(), pairs.begin(), pairs.end());
}

int CollisionModel::num_pairs() const { return static_cast<int>(impl_->pairs.size()); }
const CollisionPair& CollisionModel::pair(int index) const { return impl_->pairs.at(index); }
const std::vector<CollisionPair>& CollisionModel::pairs() const { return impl_->pairs; }
int CollisionModel::num_bodies() const { return static_cast<int>(impl_->body_names.size()); }
int CollisionModel::num_dofs() const { return impl_->num_dofs; }
int CollisionModel::num_geometries(int body) const {
  return static_cast<int>(impl_->body_geometries.at(body).size());
}

std::string CollisionModel::GeometryName(int body, int index) const {
  const Geometry& g = impl_->geometries[impl_->body_geometries.at(body).at(index)];
  return g.name.empty() ? impl_->body_names[body] + ":" + std::to_string(index) : g.name;
}

PairDistance CollisionModel::ComputeDistance(const KinematicState& kin, int pair) const {
  impl_->CheckState(kin);
  FG_THROW_UNLESS(pair >= 0 && pair < num_pairs(), "collision pair ", pair, " is outside [0, ",
                  num_pairs(), ")");
  return impl_->Compute(kin, pair);
}

PairDistance CollisionModel::ComputeDistance(const KinematicState& kin, int pair,
                                             double cutoff_m) const {
  impl_->CheckState(kin);
  FG_THROW_UNLESS(pair >= 0 && pair < num_pairs(), "collision pair ", pair, " is outside [0, ",
                  num_pairs(), ")");
  FG_THROW_UNLESS(!(cutoff_m < 0.0) && !std::isnan(cutoff_m), "distance cutoff ", cutoff_m,
                  " must be ≥ 0");
  return impl_->Compute(kin, pair, cutoff_m);
}

void CollisionModel::ComputeDistances(const KinematicState& kin,
                                      std::vector<PairDistance>* out) const {
  FG_DEMAND(out != nullptr);
  impl_->CheckState(kin);
  out->resize(impl_->pairs.size());
  for (int i = 0; i < num_pairs(); ++i) (*out)[i] = impl_->Compute(kin, i);
}

CollisionState::CollisionState(const CollisionModel& model)
    : model_(&model),
      J_A_(Eigen::MatrixXd::Zero(3, model.num_dofs())),
      J_B_(Eigen::MatrixXd::Zero(3, model.num_dofs())) {}

void CollisionState::DistanceGradient(const KinematicState& kin, const PairDistance& pd,
                                      Eigen::Ref<Eigen::RowVectorXd> grad) {
  model_->impl_->CheckState(kin);
  FG_THROW_UNLESS(pd.pair >= 0 && pd.pair < model_->num_pairs(), "collision pair ", pd.pair,
                  " is outside [0, ", model_->num_pairs(), ")");
  FG_THROW_UNLESS(grad.size() == model_->num_dofs(), "distance gradient has ", grad.size(),
                  " entries, the model has ", model_->num_dofs(), " DoFs");
  grad.setZero();
  if (!std::isfinite(pd.distance_m)) return;
  const CollisionPair& pair = model_->pair(pd.pair);
  // ∂d/∂q = n_Wᵀ (J_A(p_A) − J_B(p_B))
  if (!kin.model().body(pair.body_a).support.empty()) {
    kin.PointJacobian(pair.body_a, pd.p_A_W, J_A_);
    grad.noalias() += pd.n_W.transpose() * J_A_;
  }
  if (!kin.model().body(pair.body_b).support.empty()) {
    kin.PointJacobian(pair.body_b, pd.p_B_W, J_B_);
    grad.noalias() -= pd.n_W.transpose() * J_B_;
  }
}

}  // namespace fg::models
