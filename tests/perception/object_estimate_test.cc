// Volume estimates of objects standing on a plane, and the geometry helpers behind them, on
// synthetic point sets with known answers.

#include "fg/perception/object_estimate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fg/models/error.h"

namespace fg::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(ConvexHull2DTest, DropsInteriorAndCollinearPoints) {
  std::vector<Eigen::Vector2d> pts = {{0, 0},     {1, 0},     {1, 1},   {0, 1},
                                      {0.5, 0},                                   // edge midpoint
                                      {0.5, 0.5}, {0.2, 0.7}, {1, 0.5}, {1, 1}};  // duplicate
  const std::vector<Eigen::Vector2d> hull = ConvexHull2D(pts);
  ASSERT_EQ(hull.size(), 4u);
  double area2 = 0.0;  // shoelace: positive for counter-clockwise
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(area2, 2.0, 1e-12);
  EXPECT_EQ(ConvexHull2D({{1, 2}}).size(), 1u);
}

TEST(MinAreaRectangleTest, FindsARotatedRectangle) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const double angle = 0.4;
  const Eigen::Rotation2Dd R(angle);
  const Eigen::Vector2d center(0.3, -0.2), size(0.12, 0.05);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 500; ++i) {
    pts.push_back(center + R * Eigen::Vector2d(u(rng) * size.x(), u(rng) * size.y()));
  }
  for (double sx : {-0.5, 0.5}) {  // the corners, so the answer is exact
    for (double sy : {-0.5, 0.5})
      pts.push_back(center + R * Eigen::Vector2d(sx * size.x(), sy * size.y()));
  }
  const Rectangle2D r = MinAreaRectangle(ConvexHull2D(pts));
  Eigen::Vector2d got = r.size;
  Eigen::Vector2d axis = r.axis;
  if (got.y() > got.x()) {
    std::swap(got.x(), got.y());
    axis = Eigen::Vector2d(-axis.y(), axis.x());
  }
  EXPECT_NEAR(got.x(), size.x(), 1e-9);
  EXPECT_NEAR(got.y(), size.y(), 1e-9);
  EXPECT_NEAR(std::abs(axis.dot(R * Eigen::Vector2d::UnitX())), 1.0, 1e-9);
  EXPECT_LT((r.center - center).norm(), 1e-9);
}

std::vector<Eigen::Vector2d> Arc(const Eigen::Vector2d& c, double r, double from, double to, int n,
                                 double noise, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, noise);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double a = from + (to - from) * i / (n - 1);
    pts.push_back(c + (r + g(*rng)) * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return pts;
}

TEST(FitCircleTest, FitsANoisyArc) {
  std::mt19937 rng(2);
  const Eigen::Vector2d c(0.1, 0.4);
  const CircleFit fit = FitCircle(Arc(c, 0.035, 0.2, 0.2 + 2.0 * kPi / 3.0, 300, 0.0005, &rng));
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.radius, 0.035, 0.001);
  EXPECT_LT((fit.center - c).norm(), 0.001);
  EXPECT_NEAR(fit.rms, 0.0005, 0.0002);
  EXPECT_FALSE(FitCircle({{0, 0}, {1, 1}, {2, 2}}).ok);  // collinear
}

TEST(FitCircleTest, RansacIgnoresAHandle) {
  std::mt19937 rng(3);
  const Eigen::Vector2d c(-0.2, 0.1);
  std::vector<Eigen::Vector2d> pts = Arc(c, 0.04, -kPi / 2, kPi / 2, 400, 0.0005, &rng);
  // A handle: 120 points in a 1 × 3 cm patch 3–4 cm outside the body on +x.
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 120; ++i)
    pts.push_back(c + Eigen::Vector2d(0.07 + 0.01 * u(rng), 0.03 * (u(rng) - 0.5)));
  const CircleFit plain = FitCircle(pts);
  const CircleFit robust = FitCircleRansac(pts, 0.003, 0.1, 200);
  ASSERT_TRUE(robust.ok);
  EXPECT_NEAR(robust.radius, 0.04, 0.001);
  EXPECT_LT((robust.center - c).norm(), 0.001);
  // Least squares alone is pulled off by the handle (why the estimate uses RANSAC).
  ASSERT_TRUE(plain.ok);
  EXPECT_GT(std::abs(plain.radius - 0.04) + (plain.center - c).norm(), 0.005);
}

TEST(FitSphereTest, FitsACap) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0.0, 0.0005);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d c(0.3, -0.1, 0.8);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 2000; ++i) {
    const double az = 2 * kPi * u(rng), el = 0.5 * kPi * u(rng);  // upper hemisphere
    pts.push_back(c + (0.05 + g(rng)) * Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                        std::cos(el) * std::sin(az), std::sin(el)));
  }
  const SphereFit fit = FitSphere(pts);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.radius, 0.05, 0.0005);
  EXPECT_LT((fit.center - c).norm(), 0.0005);
}

// ---- Objects on a tilted plane ------------------------------------------------------------

// A plane through p0 with normal n, and the frame F standing on it (z = n).
struct Ground {
  Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  Eigen::Vector3d p0 = Eigen::Vector3d(0.2, 0.1, 0.7);
  PlaneEquation Plane() const { return PlaneEquation{n, -n.dot(p0)}; }
  // Pose of an object frame on the plane at (x, y) in the plane, yawed by `yaw`.
  Eigen::Isometry3d Frame(double x, double y, double yaw) const {
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = (q * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())).toRotationMatrix();
    X.translation() = p0 + X.linear() * Eigen::Vector3d(x, y, 0.0);
    return X;
  }
};

std::vector<Eigen::Vector3f> Transform(const Eigen::Isometry3d& X,
                                       const std::vector<Eigen::Vector3d>& pts) {
  std::vector<Eigen::Vector3f> out;
  for (const Eigen::Vector3d& p : pts) out.push_back((X * p).cast<float>());
  return out;
}

// What a camera on the +x, +y side sees of a box a × b × c standing at the origin: the top and
// the +x and +y faces, with noise.
std::vector<Eigen::Vector3d> BoxView(const Eigen::Vector3d& size, double noise, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, noise);
  std::vector<Eigen::Vector3d> pts;
  const double step = 0.002;
  const Eigen::Vector3d h = 0.5 * size;
  for (double x = -h.x(); x <= h.x(); x += step) {
    for (double y = -h.y(); y <= h.y(); y += step) pts.emplace_back(x, y, size.z() + g(*rng));
    for (double z = 0.015; z <= size.z(); z += step) pts.emplace_back(x, h.y() + g(*rng), z);
  }
  for (double y = -h.y(); y <= h.y(); y += step) {
    for (double z = 0.015; z <= size.z(); z += step) pts.emplace_back(h.x() + g(*rng), y, z);
  }
  return pts;
}

std::vector<Eigen::Vector3d> CylinderView(double r, double height, double noise,
                                          std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, noise);
  std::vector<Eigen::Vector3d> pts;
  for (double a = -0.1; a <= kPi + 0.1; a += 0.002 / r) {  // the half facing +y
    for (double z = 0.015; z <= height; z += 0.002) {
      pts.emplace_back((r + g(*rng)) * std::cos(a), (r + g(*rng)) * std::sin(a), z);
    }
  }
  for (double x = -r; x <= r; x += 0.002) {
    for (double y = -r; y <= r; y += 0.002) {
      if (x * x + y * y <= r * r) pts.emplace_back(x, y, height + g(*rng));
    }
  }
  return pts;
}

std::vector<Eigen::Vector3d> SphereView(double r, double noise, std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, noise);
  std::vector<Eigen::Vector3d> pts;
  for (double el = -0.6; el <= kPi / 2; el += 0.002 / r) {
    for (double az = 0.0; az <= kPi; az += 0.002 / (r * std::max(0.05, std::cos(el)))) {
      pts.push_back(Eigen::Vector3d(0, 0, r) +
                    (r + g(*rng)) * Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                    std::cos(el) * std::sin(az), std::sin(el)));
    }
  }
  return pts;
}

TEST(EstimateStandingObjectTest, BoxOnATiltedPlane) {
  std::mt19937 rng(5);
  const Ground ground;
  const Eigen::Isometry3d X_WO = ground.Frame(0.05, -0.03, 0.7);
  const Eigen::Vector3d size(0.06, 0.10, 0.16);
  const ObjectEstimate e =
      EstimateStandingObject(Transform(X_WO, BoxView(size, 0.001, &rng)), ground.Plane());
  EXPECT_EQ(e.primitive.type, PrimitiveType::kBox)
      << e.residual_m[0] << " " << e.residual_m[1] << " " << e.residual_m[2];
  EXPECT_NEAR(e.dims_m.x(), 0.10, 0.004);  // x is the longer footprint side
  EXPECT_NEAR(e.dims_m.y(), 0.06, 0.004);
  EXPECT_NEAR(e.dims_m.z(), 0.16, 0.004);
  EXPECT_LT((e.center_W - X_WO * Eigen::Vector3d(0, 0, 0.08)).norm(), 0.003);
  EXPECT_NEAR(std::abs(e.box.X_WB.linear().col(2).dot(ground.n)), 1.0, 1e-9);  // upright
  // The box's x axis is along the object's longer (y) edge.
  EXPECT_NEAR(std::abs(e.box.X_WB.linear().col(0).dot(X_WO.linear().col(1))), 1.0, 1e-3);
  // σ = 1 mm noise; the extremes that bound the box sit ~2σ out, so the RMS is ~2 mm.
  EXPECT_LT(e.primitive.rms_residual_m, 0.003);
  // The shape for the collision model.
  const models::Shape s = ToShape(e.primitive);
  EXPECT_EQ(s.type, models::ShapeType::kBox);
  EXPECT_TRUE(s.box_size.isApprox(e.primitive.size_m));
}

TEST(EstimateStandingObjectTest, CylinderOnATiltedPlane) {
  std::mt19937 rng(6);
  const Ground ground;
  const Eigen::Isometry3d X_WO = ground.Frame(-0.1, 0.04, 0.0);
  const ObjectEstimate e = EstimateStandingObject(
      Transform(X_WO, CylinderView(0.035, 0.20, 0.001, &rng)), ground.Plane());
  EXPECT_EQ(e.primitive.type, PrimitiveType::kCylinder)
      << e.residual_m[0] << " " << e.residual_m[1] << " " << e.residual_m[2];
  EXPECT_NEAR(e.primitive.radius_m, 0.035, 0.0015);
  EXPECT_NEAR(e.primitive.length_m, 0.20, 0.004);
  EXPECT_LT((e.center_W - X_WO * Eigen::Vector3d(0, 0, 0.10)).norm(), 0.003);
  EXPECT_NEAR(std::abs(e.primitive.X_WP.linear().col(2).dot(ground.n)), 1.0, 1e-9);
  const models::Shape s = ToShape(e.primitive);
  EXPECT_EQ(s.type, models::ShapeType::kCylinder);
  EXPECT_DOUBLE_EQ(s.radius, e.primitive.radius_m);
}

// A close choice keeps the other primitive (ObjectEstimate::alternative): the same cylinder's
// points with the threshold (curved_margin) moved just above and just below its residual
// ratio: chosen a cylinder with the box as alternative, then a box with the cylinder; far
// from it, no alternative. The choice itself is what it was without the band.
TEST(EstimateStandingObjectTest, ACloseChoiceKeepsTheOtherPrimitive) {
  std::mt19937 rng(6);
  const Ground ground;
  const Eigen::Isometry3d X_WO = ground.Frame(-0.1, 0.04, 0.0);
  const std::vector<Eigen::Vector3f> points = Transform(X_WO, CylinderView(0.035, 0.20, 0.001, &rng));
  const ObjectEstimate plain = EstimateStandingObject(points, ground.Plane());
  ASSERT_EQ(plain.primitive.type, PrimitiveType::kCylinder);
  EXPECT_FALSE(plain.alternative);  // a clear cylinder
  const double ratio = plain.residual_m[static_cast<int>(PrimitiveType::kCylinder)] /
                       plain.residual_m[static_cast<int>(PrimitiveType::kBox)];
  EstimateOptions o;
  o.curved_margin = std::min(1.0, ratio * 1.05);  // just chosen
  const ObjectEstimate cylinder = EstimateStandingObject(points, ground.Plane(), o);
  ASSERT_EQ(cylinder.primitive.type, PrimitiveType::kCylinder);
  ASSERT_TRUE(cylinder.alternative);
  EXPECT_EQ(cylinder.alternative->type, PrimitiveType::kBox);
  EXPECT_TRUE(cylinder.alternative->size_m.isApprox(cylinder.box.size_m));
  EXPECT_TRUE(cylinder.alternative->X_WP.isApprox(cylinder.box.X_WB));
  o.curved_margin = ratio / 1.05;  // just not
  const ObjectEstimate box = EstimateStandingObject(points, ground.Plane(), o);
  ASSERT_EQ(box.primitive.type, PrimitiveType::kBox);
  ASSERT_TRUE(box.alternative);
  EXPECT_EQ(box.alternative->type, PrimitiveType::kCylinder);
  EXPECT_NEAR(box.alternative->radius_m, 0.035, 0.0015);
  EXPECT_TRUE(box.alternative->X_WP.isApprox(cylinder.primitive.X_WP));
  o.ambiguity_band = 0.0;
  EXPECT_FALSE(EstimateStandingObject(points, ground.Plane(), o).alternative);
  o.curved_margin = ratio / 1.5;  // far from it
  o.ambiguity_band = 0.15;
  EXPECT_FALSE(EstimateStandingObject(points, ground.Plane(), o).alternative);
}

TEST(EstimateStandingObjectTest, SphereOnATiltedPlane) {
  std::mt19937 rng(7);
  const Ground ground;
  const Eigen::Isometry3d X_WO = ground.Frame(0.0, 0.1, 0.0);
  const ObjectEstimate e =
      EstimateStandingObject(Transform(X_WO, SphereView(0.045, 0.001, &rng)), ground.Plane());
  EXPECT_EQ(e.primitive.type, PrimitiveType::kSphere)
      << e.residual_m[0] << " " << e.residual_m[1] << " " << e.residual_m[2];
  EXPECT_NEAR(e.primitive.radius_m, 0.045, 0.001);
  EXPECT_LT((e.center_W - X_WO * Eigen::Vector3d(0, 0, 0.045)).norm(), 0.002);
}

TEST(EstimateStandingObjectTest, HullEnclosesThePointsDownToThePlane) {
  std::mt19937 rng(8);
  const Ground ground;
  const std::vector<Eigen::Vector3f> pts =
      Transform(ground.Frame(0, 0, 0.3), BoxView(Eigen::Vector3d(0.08, 0.05, 0.12), 0.0005, &rng));
  const ObjectEstimate e = EstimateStandingObject(pts, ground.Plane());
  const models::TriangleMesh& m = e.hull;
  ASSERT_GE(m.triangles.size(), 4u);
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3d& a = m.vertices[t[0]];
    const Eigen::Vector3d n = (m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a).normalized();
    for (size_t i = 0; i < pts.size(); i += 17) {
      EXPECT_LE(n.dot(pts[i].cast<double>() - a), 1e-6);
    }
  }
  // It reaches the plane: its lowest vertex is on it.
  double lowest = 1.0;
  for (const Eigen::Vector3d& v : m.vertices)
    lowest = std::min(lowest, ground.Plane().SignedDistance(v));
  EXPECT_NEAR(lowest, 0.0, 1e-6);
}

TEST(EstimateStandingObjectTest, BadInput) {
  const Ground ground;
  EXPECT_THROW(EstimateStandingObject(
                   {Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones(), Eigen::Vector3f::UnitX()},
                   ground.Plane()),
               InputError);
  EstimateOptions bad;
  bad.extent_trim_fraction = 0.5;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("extent_trim_fraction"), std::string::npos);
  std::vector<Eigen::Vector3f> pts(10, Eigen::Vector3f::Zero());
  for (int i = 0; i < 10; ++i)
    pts[i] = Eigen::Vector3f(0.01f * i, 0.02f * (i % 3), 0.7f + 0.01f * (i % 4));
  EXPECT_THROW(EstimateStandingObject(pts, ground.Plane(), bad), InputError);
  PlaneEquation not_unit{Eigen::Vector3d(0, 0, 2), 0};
  EXPECT_THROW(EstimateStandingObject(pts, not_unit), InputError);
}

}  // namespace
}  // namespace fg::perception
