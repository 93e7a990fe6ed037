#include "fg/perception/object_estimate.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "fg/models/error.h"
#include "pcl_steps.h"

namespace fg::perception {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Value at `fraction` ∈ [0, 1] of the sorted values (nearest rank); reorders `values`.
double Quantile(std::vector<double>* values, double fraction) {
  FG_DEMAND(!values->empty());
  const size_t n = values->size();
  size_t k = static_cast<size_t>(std::llround(fraction * static_cast<double>(n - 1)));
  k = std::min(k, n - 1);
  std::nth_element(values->begin(), values->begin() + static_cast<std::ptrdiff_t>(k),
                   values->end());
  return (*values)[k];
}

// RMS of the `fraction` smallest of the distances; reorders them.
double TrimmedRms(std::vector<double>* d, double fraction) {
  FG_DEMAND(!d->empty());
  const size_t n = d->size();
  const size_t m = std::max<size_t>(1, std::min(n, static_cast<size_t>(std::ceil(fraction * n))));
  if (m < n) {
    std::nth_element(d->begin(), d->begin() + static_cast<std::ptrdiff_t>(m - 1), d->end());
  }
  double ss = 0.0;
  for (size_t i = 0; i < m; ++i) ss += (*d)[i] * (*d)[i];
  return std::sqrt(ss / m);
}

// Distance of q from the surface of the box [-e, e] (q in box coordinates).
double BoxSurfaceDistance(const Eigen::Vector3d& q, const Eigen::Vector3d& e) {
  const Eigen::Vector3d a = q.cwiseAbs();
  const Eigen::Vector3d outside = (a - e).cwiseMax(0.0);
  if (outside.squaredNorm() > 0.0) return outside.norm();
  return (e - a).minCoeff();
}

// Distance of a point at radial distance rho and height h (from the base) from the surface of
// the solid cylinder of radius r and height from 0 to H.
double CylinderSurfaceDistance(double rho, double h, double r, double H) {
  const double dr = rho - r;                               // > 0 outside radially
  const double dh = h > H ? h - H : (h < 0.0 ? -h : 0.0);  // > 0 outside axially
  if (dr > 0.0 || dh > 0.0) return std::hypot(std::max(dr, 0.0), dh);
  return std::min({-dr, H - h, h});
}

// Orthonormal basis (e1, e2) of the plane with unit normal n, (e1, e2, n) right-handed.
void PlaneBasis(const Eigen::Vector3d& n, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  Eigen::Vector3d a = Eigen::Vector3d::UnitX();
  if (std::abs(n.x()) > std::abs(n.y()) && std::abs(n.x()) > std::abs(n.z())) {
    a = Eigen::Vector3d::UnitY();
  }
  *e1 = n.cross(a).normalized();
  *e2 = n.cross(*e1);
}

// Least-squares circle (D = 2) or sphere (D = 3) through `points`: the algebraic (Kåsa) fit
// |q|² + a·q + b = 0 as a start, then Gauss–Newton on the geometric residuals ‖q − c‖ − r,
// both by (D+1) × (D+1) normal equations in centred, scaled coordinates (no allocation).
// False for fewer than D + 1 points or a degenerate (collinear, coplanar) set.
template <int D>
bool FitHypersphere(const std::vector<Eigen::Matrix<double, D, 1>>& points,
                    Eigen::Matrix<double, D, 1>* center, double* radius, double* rms) {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Ext = Eigen::Matrix<double, D + 1, 1>;
  using Mat = Eigen::Matrix<double, D + 1, D + 1>;
  const int n = static_cast<int>(points.size());
  if (n < D + 1) return false;
  Vec mean = Vec::Zero();
  for (const Vec& p : points) mean += p;
  mean /= n;
  double spread = 0.0;
  for (const Vec& p : points) spread += (p - mean).squaredNorm();
  spread = std::sqrt(spread / n);
  if (!(spread > 0.0)) return false;
  const double inv = 1.0 / spread;

  Mat AtA = Mat::Zero();
  Ext Atb = Ext::Zero();
  for (const Vec& p : points) {
    const Vec q = (p - mean) * inv;
    Ext row;
    row << q, 1.0;
    AtA.noalias() += row * row.transpose();
    Atb.noalias() -= row * q.squaredNorm();
  }
  const Eigen::FullPivLU<Mat> lu(AtA);
  if (lu.rank() < D + 1) return false;
  const Ext s = lu.solve(Atb);
  Vec c = -0.5 * s.template head<D>();
  const double r2 = c.squaredNorm() - s(D);
  if (!(r2 > 0.0) || !s.allFinite()) return false;
  double r = std::sqrt(r2);

  for (int it = 0; it < 20; ++it) {
    Mat JtJ = Mat::Zero();
    Ext Jtr = Ext::Zero();
    for (const Vec& p : points) {
      const Vec d = (p - mean) * inv - c;
      const double len = std::max(d.norm(), 1e-12);
      Ext j;
      j << -d / len, -1.0;
      JtJ.noalias() += j * j.transpose();
      Jtr.noalias() += j * (len - r);
    }
    const Ext step = JtJ.ldlt().solve(-Jtr);
    if (!step.allFinite()) break;
    c += step.template head<D>();
    r += step(D);
    if (step.norm() < 1e-9) break;  // in units of the spread: converged
  }
  if (!(r > 0.0) || !c.allFinite()) return false;
  double ss = 0.0;
  for (const Vec& p : points) {
    const double e = ((p - mean) * inv - c).norm() - r;
    ss += e * e;
  }
  *center = mean + spread * c;
  *radius = spread * r;
  *rms = spread * std::sqrt(ss / n);
  return true;
}

}  // namespace

const char* ToString(PrimitiveType type) {
  switch (type) {
    case PrimitiveType::kBox:
      return "box";
    case PrimitiveType::kCylinder:
      return "cylinder";
    case PrimitiveType::kSphere:
      return "sphere";
  }
  return "unknown";
}

models::Shape ToShape(const Primitive& primitive) {
  switch (primitive.type) {
    case PrimitiveType::kCylinder:
      return models::Shape::Cylinder(primitive.radius_m, primitive.length_m, primitive.X_WP);
    case PrimitiveType::kSphere:
      return models::Shape::Sphere(primitive.radius_m, primitive.X_WP);
    case PrimitiveType::kBox:
      break;
  }
  return models::Shape::Box(primitive.size_m, primitive.X_WP);
}

bool EstimateOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(extent_trim_fraction >= 0.0 && extent_trim_fraction <= 0.1)) {
    return fail("estimate.extent_trim_fraction must be in [0, 0.1], got " +
                std::to_string(extent_trim_fraction));
  }
  if (!(top_band_m > 0.0) || !std::isfinite(top_band_m)) {
    return fail("estimate.top_band_m must be > 0, got " + std::to_string(top_band_m));
  }
  if (!(sphere_contact_tolerance > 0.0) || !std::isfinite(sphere_contact_tolerance)) {
    return fail("estimate.sphere_contact_tolerance must be > 0, got " +
                std::to_string(sphere_contact_tolerance));
  }
  if (!(circle_inlier_m > 0.0) || !std::isfinite(circle_inlier_m)) {
    return fail("estimate.circle_inlier_m must be > 0, got " + std::to_string(circle_inlier_m));
  }
  if (circle_ransac_iterations < 1 || circle_ransac_iterations > 1000000) {
    return fail("estimate.circle_ransac_iterations must be in [1, 1000000], got " +
                std::to_string(circle_ransac_iterations));
  }
  if (!(curved_margin > 0.0 && curved_margin <= 1.0)) {
    return fail("estimate.curved_margin must be in (0, 1], got " + std::to_string(curved_margin));
  }
  if (!(ambiguity_band >= 0.0 && ambiguity_band < 1.0)) {
    return fail("estimate.ambiguity_band must be in [0, 1), got " + std::to_string(ambiguity_band));
  }
  if (!(residual_inlier_fraction > 0.0 && residual_inlier_fraction <= 1.0)) {
    return fail("estimate.residual_inlier_fraction must be in (0, 1], got " +
                std::to_string(residual_inlier_fraction));
  }
  return true;
}

std::vector<Eigen::Vector2d> ConvexHull2D(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (const Eigen::Vector2d& p : points) {  // lower chain
    while (k >= 2 && Cross2(hull[k - 1] - hull[k - 2], p - hull[k - 2]) <= 0.0) --k;
    hull[k++] = p;
  }
  const size_t lower = k + 1;
  for (size_t i = points.size() - 1; i-- > 0;) {  // upper chain
    const Eigen::Vector2d& p = points[i];
    while (k >= lower && Cross2(hull[k - 1] - hull[k - 2], p - hull[k - 2]) <= 0.0) --k;
    hull[k++] = p;
  }
  hull.resize(k - 1);  // the last point is the first
  return hull;
}

Rectangle2D MinAreaRectangle(const std::vector<Eigen::Vector2d>& hull) {
  Rectangle2D best;
  if (hull.empty()) return best;
  auto fit = [&](const Eigen::Vector2d& axis, Rectangle2D* r) {
    const Eigen::Vector2d perp(-axis.y(), axis.x());
    double lo_a = kInf, hi_a = -kInf, lo_b = kInf, hi_b = -kInf;
    for (const Eigen::Vector2d& p : hull) {
      const double a = p.dot(axis), b = p.dot(perp);
      lo_a = std::min(lo_a, a);
      hi_a = std::max(hi_a, a);
      lo_b = std::min(lo_b, b);
      hi_b = std::max(hi_b, b);
    }
    r->axis = axis;
    r->size = Eigen::Vector2d(hi_a - lo_a, hi_b - lo_b);
    r->center = 0.5 * (lo_a + hi_a) * axis + 0.5 * (lo_b + hi_b) * perp;
    return r->size.x() * r->size.y();
  };
  double best_area = fit(Eigen::Vector2d::UnitX(), &best);
  for (size_t i = 0; i < hull.size() && hull.size() >= 3; ++i) {
    const Eigen::Vector2d edge = hull[(i + 1) % hull.size()] - hull[i];
    if (!(edge.norm() > 0.0)) continue;
    Rectangle2D r;
    const double area = fit(edge.normalized(), &r);
    if (area < best_area) {
      best_area = area;
      best = r;
    }
  }
  return best;
}

CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points) {
  CircleFit fit;
  fit.ok = FitHypersphere<2>(points, &fit.center, &fit.radius, &fit.rms);
  return fit;
}

CircleFit FitCircleRansac(const std::vector<Eigen::Vector2d>& points, double inlier_m,
                          double max_radius, int iterations) {
  const int n = static_cast<int>(points.size());
  if (n < 3) return CircleFit{};
  std::mt19937 rng(12345);  // fixed: the same points give the same estimate
  std::uniform_int_distribution<int> pick(0, n - 1);
  // Count consensus on at most ~2000 evenly spaced points.
  const int stride = std::max(1, n / 2000);
  int best_count = 0;
  Eigen::Vector2d best_c = Eigen::Vector2d::Zero();
  double best_r = 0.0;
  for (int it = 0; it < iterations; ++it) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    // Circumcircle of the triple.
    const Eigen::Vector2d a = points[i], b = points[j] - a, c = points[k] - a;
    const double det = 2.0 * Cross2(b, c);
    if (std::abs(det) < 1e-12) continue;
    const Eigen::Vector2d o((c.y() * b.squaredNorm() - b.y() * c.squaredNorm()) / det,
                            (-c.x() * b.squaredNorm() + b.x() * c.squaredNorm()) / det);
    const double r = o.norm();
    if (!(r <= max_radius)) continue;
    const Eigen::Vector2d center = a + o;
    int count = 0;
    for (int q = 0; q < n; q += stride) {
      count += std::abs((points[q] - center).norm() - r) <= inlier_m ? 1 : 0;
    }
    if (count > best_count) {
      best_count = count;
      best_c = center;
      best_r = r;
    }
  }
  if (best_count < 3) return CircleFit{};
  std::vector<Eigen::Vector2d> inliers;
  for (const Eigen::Vector2d& p : points) {
    if (std::abs((p - best_c).norm() - best_r) <= inlier_m) inliers.push_back(p);
  }
  CircleFit fit = FitCircle(inliers);
  if (!fit.ok || fit.radius > max_radius) {  // keep the consensus circle
    fit.center = best_c;
    fit.radius = best_r;
    fit.ok = true;
  }
  return fit;
}

SphereFit FitSphere(const std::vector<Eigen::Vector3d>& points) {
  SphereFit fit;
  fit.ok = FitHypersphere<3>(points, &fit.center, &fit.radius, &fit.rms);
  return fit;
}

ObjectEstimate EstimateStandingObject(const std::vector<Eigen::Vector3f>& points_W,
                                      const PlaneEquation& plane, const EstimateOptions& options) {
  std::string why;
  FG_THROW_UNLESS(options.IsValid(&why), "EstimateStandingObject: ", why);
  FG_THROW_UNLESS(plane.normal_W.allFinite() && std::abs(plane.normal_W.norm() - 1.0) < 1e-6 &&
                      std::isfinite(plane.d),
                  "EstimateStandingObject: the plane normal must be a finite unit vector");
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(points_W.size());
  for (const Eigen::Vector3f& p : points_W) {
    if (p.allFinite()) pts.push_back(p.cast<double>());
  }
  const int n = static_cast<int>(pts.size());
  FG_THROW_UNLESS(n >= 4, "EstimateStandingObject: needs at least 4 finite points, got ", n);

  const Eigen::Vector3d& nrm = plane.normal_W;
  Eigen::Vector3d e1, e2;
  PlaneBasis(nrm, &e1, &e2);
  // Plane coordinates: (u, v) along e1, e2 and the height h above the plane.
  std::vector<Eigen::Vector2d> uv(n);
  std::vector<double> h(n);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    uv[i] = Eigen::Vector2d(e1.dot(pts[i]), e2.dot(pts[i]));
    h[i] = plane.SignedDistance(pts[i]);
    centroid += pts[i];
  }
  centroid /= n;
  const std::vector<Eigen::Vector2d> footprint = ConvexHull2D(uv);
  const Rectangle2D rect = MinAreaRectangle(footprint);

  // Trimmed extents along the rectangle's axes and of the height.
  const Eigen::Vector2d ax = rect.axis;
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  std::vector<double> sa(n), sb(n), sh = h;
  for (int i = 0; i < n; ++i) {
    sa[i] = uv[i].dot(ax);
    sb[i] = uv[i].dot(ay);
  }
  const double t = options.extent_trim_fraction;
  const double lo_a = Quantile(&sa, t), hi_a = Quantile(&sa, 1.0 - t);
  const double lo_b = Quantile(&sb, t), hi_b = Quantile(&sb, 1.0 - t);
  const double top = std::max(Quantile(&sh, 1.0 - t), 1e-4);
  Eigen::Vector2d size2(std::max(hi_a - lo_a, 1e-4), std::max(hi_b - lo_b, 1e-4));
  const Eigen::Vector2d center2 = 0.5 * (lo_a + hi_a) * ax + 0.5 * (lo_b + hi_b) * ay;
  Eigen::Vector2d x2 = ax, y2 = ay;
  if (size2.y() > size2.x()) {  // x along the longer side, keeping (x, y, n) right-handed
    std::swap(size2.x(), size2.y());
    x2 = ay;
    y2 = -ax;
  }
  auto on_plane = [&](const Eigen::Vector2d& q, double height) -> Eigen::Vector3d {
    return q.x() * e1 + q.y() * e2 + (height - plane.d) * nrm;
  };
  const Eigen::Vector3d x_W = x2.x() * e1 + x2.y() * e2;
  const Eigen::Vector3d y_W = y2.x() * e1 + y2.y() * e2;

  ObjectEstimate est;
  est.num_points = n;
  est.centroid_W = centroid;
  est.box.X_WB.linear().col(0) = x_W;
  est.box.X_WB.linear().col(1) = y_W;
  est.box.X_WB.linear().col(2) = nrm;
  est.box.X_WB.translation() = on_plane(center2, 0.5 * top);
  est.box.size_m = Eigen::Vector3d(size2.x(), size2.y(), top);

  // Box residual.
  {
    const Eigen::Vector3d half = 0.5 * est.box.size_m;
    const Eigen::Isometry3d X_BW = est.box.X_WB.inverse();
    std::vector<double> dist(n);
    for (int i = 0; i < n; ++i) dist[i] = BoxSurfaceDistance(X_BW * pts[i], half);
    est.residual_m[static_cast<int>(PrimitiveType::kBox)] =
        TrimmedRms(&dist, options.residual_inlier_fraction);
  }

  // Upright cylinder: a circle through the sides (points below the top band), or through the
  // footprint's hull if too few side points were seen.
  CircleFit circle;
  if (options.fit_cylinder) {
    std::vector<Eigen::Vector2d> side;
    side.reserve(n);
    for (int i = 0; i < n; ++i) {
      if (h[i] < top - options.top_band_m) side.push_back(uv[i]);
    }
    // A plausible circle fits in the footprint rectangle: its diameter at most the shorter
    // side (a handle may widen the other; 10 % and 5 mm for noise), its centre inside. (A
    // circle through one flat face of a box is far wider than the box.)
    const double max_radius = 0.55 * size2.y() + 0.0025;
    if (side.size() >= 20) {
      circle = FitCircleRansac(side, options.circle_inlier_m, max_radius,
                               options.circle_ransac_iterations);
    }
    if (!circle.ok) circle = FitCircle(footprint);
    const Eigen::Vector2d offset = circle.center - center2;
    if (circle.ok && circle.radius <= max_radius && std::abs(offset.dot(x2)) <= 0.5 * size2.x() &&
        std::abs(offset.dot(y2)) <= 0.5 * size2.y()) {
      std::vector<double> dist(n);
      for (int i = 0; i < n; ++i) {
        dist[i] = CylinderSurfaceDistance((uv[i] - circle.center).norm(), h[i], circle.radius, top);
      }
      est.residual_m[static_cast<int>(PrimitiveType::kCylinder)] =
          TrimmedRms(&dist, options.residual_inlier_fraction);
    } else {
      circle.ok = false;
    }
  }

  SphereFit sphere;
  if (options.fit_sphere) {
    sphere = FitSphere(pts);
    if (sphere.ok) {
      // A plausible sphere rests on the plane and is not larger than the box around its
      // points (a large sphere fits any small, nearly flat patch).
      const double bottom = plane.SignedDistance(sphere.center) - sphere.radius;
      const double diameter_limit = 1.15 * std::min(size2.x(), top) + 0.005;
      if (std::abs(bottom) <= options.sphere_contact_tolerance * sphere.radius &&
          2.0 * sphere.radius <= diameter_limit) {
        std::vector<double> dist(n);
        for (int i = 0; i < n; ++i) {
          dist[i] = std::abs((pts[i] - sphere.center).norm() - sphere.radius);
        }
        est.residual_m[static_cast<int>(PrimitiveType::kSphere)] =
            TrimmedRms(&dist, options.residual_inlier_fraction);
      } else {
        sphere.ok = false;
      }
    }
  }

  // The box unless a curved primitive fits clearly better; then the better of those.
  const double box_res = est.residual_m[static_cast<int>(PrimitiveType::kBox)];
  const double cyl_res = est.residual_m[static_cast<int>(PrimitiveType::kCylinder)];
  const double sph_res = est.residual_m[static_cast<int>(PrimitiveType::kSphere)];
  const PrimitiveType curved = cyl_res <= sph_res ? PrimitiveType::kCylinder : PrimitiveType::kSphere;
  const double curved_res = std::min(cyl_res, sph_res);
  const double threshold = options.curved_margin * box_res;
  const PrimitiveType best = curved_res < threshold ? curved : PrimitiveType::kBox;
  auto primitive = [&](PrimitiveType type) {
    Primitive p;
    p.type = type;
    p.rms_residual_m = est.residual_m[static_cast<int>(type)];
    p.X_WP = est.box.X_WB;
    switch (type) {
      case PrimitiveType::kBox:
        p.size_m = est.box.size_m;
        break;
      case PrimitiveType::kCylinder:
        p.radius_m = circle.radius;
        p.length_m = top;
        p.size_m = Eigen::Vector3d(2 * circle.radius, 2 * circle.radius, top);
        p.X_WP.translation() = on_plane(circle.center, 0.5 * top);
        break;
      case PrimitiveType::kSphere:
        p.radius_m = sphere.radius;
        p.size_m = Eigen::Vector3d::Constant(2 * sphere.radius);
        p.X_WP.translation() = sphere.center;
        break;
    }
    return p;
  };
  est.primitive = primitive(best);
  // A close choice (the curved residual within the band around the threshold) keeps the other.
  if (std::isfinite(curved_res) && std::isfinite(box_res) &&
      std::abs(curved_res - threshold) <= options.ambiguity_band * threshold) {
    est.alternative = primitive(best == PrimitiveType::kBox ? curved : PrimitiveType::kBox);
  }
  const Primitive& prim = est.primitive;
  est.center_W = prim.X_WP.translation();
  est.dims_m = prim.size_m;

  if (options.compute_hull) {
    // The points and the footprint on the plane: the object reaches down to the table.
    std::vector<Eigen::Vector3d> hull_input = pts;
    for (const Eigen::Vector2d& q : footprint) hull_input.push_back(on_plane(q, 0.0));
    internal::ConvexHull3D(hull_input, &est.hull);
  }
  return est;
}

}  // namespace fg::perception
