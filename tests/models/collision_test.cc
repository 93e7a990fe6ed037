#include "fg/models/collision.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fg/models/error.h"
#include "fg/models/kinematic_model.h"
#include "fg/models/kinematics.h"

// Counts operator new while g_count_allocations is set (the allocation guard below).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // malloc/free behind new/delete
#endif
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace fg::models {
namespace {

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

Isometry3d Pose(const Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}
Eigen::Matrix3d Rx(double a) { return AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d Ry(double a) { return AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d Rz(double a) { return AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }
// Rotations that turn a capsule's or cylinder's z axis into x and into y.
const Eigen::Matrix3d kAlongX = Ry(kPi / 2);
const Eigen::Matrix3d kAlongY = Rx(-kPi / 2);
// A cube rotated so that its vertex (1, 1, 1) points down.
const Eigen::Matrix3d kVertexDown =
    Eigen::Quaterniond::FromTwoVectors(Vector3d(1, 1, 1).normalized(), -Vector3d::UnitZ())
        .toRotationMatrix();

// Seed and sample count of the randomized tests, overridable for soak runs.
unsigned Seed() {
  const char* s = std::getenv("FG_TEST_SEED");
  return s ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : 20080808u;
}
int Samples(int default_count) {
  const char* s = std::getenv("FG_TEST_SAMPLES");
  return s ? std::atoi(s) : default_count;
}

Body FixedBody(const std::string& name, const Isometry3d& X_WB, std::vector<Shape> shapes) {
  Body b;
  b.name = name;
  b.parent = 0;
  b.joint_name = name + "_joint";
  b.X_PJ = X_WB;
  b.collision = std::move(shapes);
  return b;
}

// Bodies "a" (1) and "b" (2) fixed in the world.
KinematicModel TwoBodyModel(std::vector<Shape> a, const Isometry3d& X_WA, std::vector<Shape> b,
                            const Isometry3d& X_WB) {
  ModelBuilder builder;
  builder.AddBody(FixedBody("a", X_WA, std::move(a)));
  builder.AddBody(FixedBody("b", X_WB, std::move(b)));
  return std::move(builder).Build();
}

PairDistance Distance(const Shape& a, const Isometry3d& X_WA, const Shape& b,
                      const Isometry3d& X_WB) {
  const KinematicModel model = TwoBodyModel({a}, X_WA, {b}, X_WB);
  const CollisionModel collision(model, {{1, 2, 0.1, "a/b"}});
  const KinematicState state(model);
  return collision.ComputeDistance(state, 0);
}

// What every PairDistance must satisfy.
void ExpectInvariants(const PairDistance& pd, double tol) {
  EXPECT_NEAR(pd.n_W.norm(), 1.0, 1e-12);
  EXPECT_LT((pd.p_A_W - pd.p_B_W - pd.distance_m * pd.n_W).norm(), tol)
      << "p_A " << pd.p_A_W.transpose() << " p_B " << pd.p_B_W.transpose() << " d " << pd.distance_m
      << " n " << pd.n_W.transpose();
}

std::string Str(const Vector3d& v) {
  std::ostringstream out;
  out.precision(12);
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

// The inputs of a pair, to reproduce a failure.
std::string Describe(const Shape& a, const Isometry3d& X_WA, const Shape& b,
                     const Isometry3d& X_WB) {
  std::ostringstream out;
  out.precision(17);
  for (const auto& [s, X] : {std::make_pair(&a, &X_WA), std::make_pair(&b, &X_WB)}) {
    out << ToString(s->type) << " r " << s->radius << " l " << s->length << " size "
        << s->box_size.transpose() << "\nq " << Eigen::Quaterniond(X->linear()).coeffs().transpose()
        << " p " << X->translation().transpose() << "\n";
  }
  return out.str();
}

struct KnownCase {
  std::string name;
  Shape a;
  Isometry3d X_WA;
  Shape b;
  Isometry3d X_WB;
  double d;
  Vector3d p_A = Vector3d::Zero();  // expected witness points, if unique
  Vector3d p_B = Vector3d::Zero();
  bool unique_witness = true;
  DistanceMethod method = DistanceMethod::kAnalytic;
  double tol = 1e-9;
  Vector3d n = Vector3d::Zero();  // expected normal where the witness is not unique (or zero)
};

// Runs the case as given and moved by a generic rigid transform, which must not matter.
void Check(const KnownCase& c) {
  const Isometry3d T = Pose(Vector3d(0.3, -0.2, 0.5),
                            AngleAxisd(0.7, Vector3d(1, 2, 3).normalized()).toRotationMatrix());
  for (const Isometry3d& X : {Isometry3d(Isometry3d::Identity()), T}) {
    SCOPED_TRACE(c.name + (X.isApprox(Isometry3d::Identity()) ? " (as given)" : " (moved)"));
    const PairDistance pd = Distance(c.a, X * c.X_WA, c.b, X * c.X_WB);
    EXPECT_EQ(pd.method, c.method) << ToString(pd.method);
    EXPECT_NEAR(pd.distance_m, c.d, c.tol);
    ExpectInvariants(pd, c.tol);
    if (c.unique_witness) {
      EXPECT_LT((pd.p_A_W - X * c.p_A).norm(), c.tol)
          << "p_A " << Str(pd.p_A_W) << ", expected " << Str(X * c.p_A);
      EXPECT_LT((pd.p_B_W - X * c.p_B).norm(), c.tol)
          << "p_B " << Str(pd.p_B_W) << ", expected " << Str(X * c.p_B);
    }
    Vector3d n = c.n;
    if (n.isZero() && c.unique_witness) n = (c.p_A - c.p_B) / c.d;
    if (!n.isZero()) {
      EXPECT_LT((pd.n_W - X.linear() * n).norm(), 10 * c.tol / std::abs(c.d) + 1e-12)
          << "n " << Str(pd.n_W) << ", expected " << Str(X.linear() * n);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Known answers, analytic paths.

TEST(CollisionKnownAnswer, SphereSphere) {
  Check({"separated",
         Shape::Sphere(0.3),
         Pose({1, 0, 0}),
         Shape::Sphere(0.2),
         Pose({0, 0, 0}),
         0.5,
         {0.7, 0, 0},
         {0.2, 0, 0}});
  Check({"penetrating",
         Shape::Sphere(0.3),
         Pose({0.4, 0, 0}),
         Shape::Sphere(0.2),
         Pose({0, 0, 0}),
         -0.1,
         {0.1, 0, 0},
         {0.2, 0, 0}});
}

TEST(CollisionKnownAnswer, SphereCapsule) {
  Check({"separated",
         Shape::Sphere(0.2),
         Pose({0.3, 0.5, 0}),
         Shape::Capsule(0.1, 1.0),
         Pose({0, 0, 0}, kAlongX),
         0.2,
         {0.3, 0.3, 0},
         {0.3, 0.1, 0}});
  Check({"beyond the end",
         Shape::Capsule(0.1, 1.0),
         Pose({0, 0, 0}, kAlongX),
         Shape::Sphere(0.2),
         Pose({0.9, 0, 0}),
         0.1,
         {0.6, 0, 0},
         {0.7, 0, 0}});
  Check({"penetrating",
         Shape::Sphere(0.2),
         Pose({0.3, 0.25, 0}),
         Shape::Capsule(0.1, 1.0),
         Pose({0, 0, 0}, kAlongX),
         -0.05,
         {0.3, 0.05, 0},
         {0.3, 0.1, 0}});
}

TEST(CollisionKnownAnswer, CapsuleCapsule) {
  const Shape c = Shape::Capsule(0.1, 1.0);
  // Parallel, overlapping along x on [-0.3, 0.5]: the witness is the middle of the overlap.
  Check({"parallel",
         c,
         Pose({0.2, 0.5, 0}, kAlongX),
         c,
         Pose({0, 0, 0}, kAlongX),
         0.3,
         {0.1, 0.4, 0},
         {0.1, 0.1, 0}});
  Check({"parallel penetrating",
         c,
         Pose({0.2, 0.15, 0}, kAlongX),
         c,
         Pose({0, 0, 0}, kAlongX),
         -0.05,
         {0.1, 0.05, 0},
         {0.1, 0.1, 0}});
  Check({"crossing",
         c,
         Pose({0.2, 0, 0.5}, kAlongX),
         c,
         Pose({0, -0.1, 0}, kAlongY),
         0.3,
         {0, 0, 0.4},
         {0, 0, 0.1}});
  Check({"crossing penetrating",
         c,
         Pose({0.2, 0, 0.15}, kAlongX),
         c,
         Pose({0, -0.1, 0}, kAlongY),
         -0.05,
         {0, 0, 0.05},
         {0, 0, 0.1}});
  Check({"end to end",
         c,
         Pose({1.3, 0, 0}, kAlongX),
         c,
         Pose({0, 0, 0}, kAlongX),
         0.1,
         {0.7, 0, 0},
         {0.6, 0, 0}});
  Check({"end to end penetrating",
         c,
         Pose({1.1, 0, 0}, kAlongX),
         c,
         Pose({0, 0, 0}, kAlongX),
         -0.1,
         {0.5, 0, 0},
         {0.6, 0, 0}});
  Check({"end to side",
         c,
         Pose({0.2, 0, 0.75}),
         c,
         Pose({0, 0, 0}, kAlongX),
         0.05,
         {0.2, 0, 0.15},
         {0.2, 0, 0.1}});
}

TEST(CollisionKnownAnswer, CapsuleCoresCrossing) {
  // The cores intersect: d = −(r_a + r_b), along their common perpendicular (±z).
  const Shape c = Shape::Capsule(0.1, 1.0);
  for (const Isometry3d& X :
       {Isometry3d(Isometry3d::Identity()), Pose({0.1, 0.2, 0.3}, Rx(0.4) * Rz(1.0))}) {
    const PairDistance pd =
        Distance(c, X * Pose({0.2, 0, 0}, kAlongX), c, X * Pose({0, -0.1, 0}, kAlongY));
    EXPECT_NEAR(pd.distance_m, -0.2, 1e-12);
    EXPECT_NEAR(std::abs(pd.n_W.dot(X.linear() * Vector3d::UnitZ())), 1.0, 1e-12);
    // The cores cross at the origin (moved by X).
    EXPECT_LT((pd.p_A_W - (X.translation() - 0.1 * pd.n_W)).norm(), 1e-12);
    EXPECT_LT((pd.p_B_W - (X.translation() + 0.1 * pd.n_W)).norm(), 1e-12);
    ExpectInvariants(pd, 1e-12);
  }
}

TEST(CollisionKnownAnswer, SphereBox) {
  const Shape box = Shape::Box({2, 1, 0.5});  // half sizes (1, 0.5, 0.25)
  const Shape s = Shape::Sphere(0.1);
  Check({"face",
         s,
         Pose({0.3, 0.2, 0.6}),
         box,
         Pose({0, 0, 0}),
         0.25,
         {0.3, 0.2, 0.5},
         {0.3, 0.2, 0.25}});
  Check({"edge",
         s,
         Pose({1.3, 0.2, 0.65}),
         box,
         Pose({0, 0, 0}),
         0.4,
         {1.24, 0.2, 0.57},
         {1, 0.2, 0.25}});
  const double corner = std::sqrt(3 * 0.2 * 0.2);
  const Vector3d n = Vector3d(1, 1, 1).normalized();
  Check({"corner",
         s,
         Pose({1.2, 0.7, 0.45}),
         box,
         Pose({0, 0, 0}),
         corner - 0.1,
         Vector3d(1.2, 0.7, 0.45) - 0.1 * n,
         {1, 0.5, 0.25}});
  Check({"penetrating, centre outside",
         s,
         Pose({0.3, 0.2, 0.3}),
         box,
         Pose({0, 0, 0}),
         -0.05,
         {0.3, 0.2, 0.2},
         {0.3, 0.2, 0.25}});
  Check({"penetrating, centre inside",
         s,
         Pose({0.3, 0.2, 0.2}),
         box,
         Pose({0, 0, 0}),
         -0.15,
         {0.3, 0.2, 0.1},
         {0.3, 0.2, 0.25}});
  Check({"box first",
         box,
         Pose({0, 0, 0}),
         s,
         Pose({0.3, 0.2, 0.6}),
         0.25,
         {0.3, 0.2, 0.25},
         {0.3, 0.2, 0.5}});
}

TEST(CollisionKnownAnswer, CapsuleBox) {
  const Shape box = Shape::Box({2, 1, 0.5});  // half sizes (1, 0.5, 0.25)
  const Shape c = Shape::Capsule(0.1, 1.0);
  // Parallel to the top face, over it on x ∈ [0.3, 1]: the witness is the middle.
  Check({"parallel over a face",
         c,
         Pose({0.8, 0.1, 0.55}, kAlongX),
         box,
         Pose({0, 0, 0}),
         0.2,
         {0.65, 0.1, 0.45},
         {0.65, 0.1, 0.25}});
  const Vector3d low_end(-0.5 * std::sin(kPi / 3), 0, 1.0 - 0.5 * std::cos(kPi / 3));
  Check({"tilted",
         c,
         Pose({0, 0, 1.0}, Ry(kPi / 3)),
         box,
         Pose({0, 0, 0}),
         low_end.z() - 0.35,
         low_end - Vector3d(0, 0, 0.1),
         {low_end.x(), 0, 0.25}});
  Check({"beside an edge",
         c,
         Pose({1.3, 0, 0.65}, kAlongY),
         box,
         Pose({0, 0, 0}),
         0.4,
         {1.24, 0, 0.57},
         {1, 0, 0.25}});
  Check({"radius penetrating",
         c,
         Pose({0.2, 0.1, 0.8}),
         box,
         Pose({0, 0, 0}),
         -0.05,
         {0.2, 0.1, 0.2},
         {0.2, 0.1, 0.25}});
  Check({"core penetrating a face",
         c,
         Pose({0.2, 0.1, 0.7}),
         box,
         Pose({0, 0, 0}),
         -0.15,
         {0.2, 0.1, 0.1},
         {0.2, 0.1, 0.25}});
  // Core through a cube's top edge at x = −1, z = 1: the smallest push is along the common
  // perpendicular of core and edge (a cross-product axis of the separating-axis test).
  const Vector3d p0(-2, 0, 0.8), p1(2, 0, 1.2);
  const double t = 4.08 / 16.16;  // closest point of the core to the edge line
  const Vector3d s = p0 + t * (p1 - p0);
  const Vector3d edge(-1, 0, 1);
  const double r = 0.05;
  const Vector3d u = (edge - s).normalized();  // direction the capsule must move
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), p1 - p0).toRotationMatrix();
  Check({"core through an edge", Shape::Capsule(r, (p1 - p0).norm()), Pose(0.5 * (p0 + p1), R),
         Shape::Box({2, 2, 2}), Pose({0, 0, 0}), -(edge - s).norm() - r, s - r * u, edge});
}

TEST(CollisionKnownAnswer, BoxBox) {
  // fcl#508: libccd's GJK gives 3.162 for this.
  KnownCase apart{"unit cubes 3 m apart", Shape::Box({1, 1, 1}), Pose({0, 4, 0}),
                  Shape::Box({1, 1, 1}),  Pose({0, 0, 0}),       3.0};
  apart.unique_witness = false;
  apart.n = Vector3d::UnitY();
  Check(apart);
  const Shape base = Shape::Box({2, 2, 1});  // top face at z = 0.5
  const Shape cube = Shape::Box({0.4, 0.4, 0.4});
  const double h = 0.2;
  Check({"edge down",
         cube,
         Pose({0.1, 0.2, 0.8 + h * std::sqrt(2.0)}, Rx(kPi / 4)),
         base,
         Pose({0, 0, 0}),
         0.3,
         {0.1, 0.2, 0.8},
         {0.1, 0.2, 0.5}});
  Check({"vertex down",
         cube,
         Pose({0.1, 0.2, 0.8 + h * std::sqrt(3.0)}, kVertexDown),
         base,
         Pose({0, 0, 0}),
         0.3,
         {0.1, 0.2, 0.8},
         {0.1, 0.2, 0.5}});
  // Face down, 0.05 deep: the witness is under the cube's centre.
  Check({"face penetrating",
         cube,
         Pose({0.1, 0.2, 0.65}),
         base,
         Pose({0, 0, 0}),
         -0.05,
         {0.1, 0.2, 0.45},
         {0.1, 0.2, 0.5}});
  Check({"vertex penetrating",
         cube,
         Pose({0.1, 0.2, 0.45 + h * std::sqrt(3.0)}, kVertexDown),
         base,
         Pose({0, 0, 0}),
         -0.05,
         {0.1, 0.2, 0.45},
         {0.1, 0.2, 0.5}});
  // Two long bars crossing at right angles, edge into edge.
  const Shape bar = Shape::Box({2, 0.2, 0.2});
  const double e = 0.1 * std::sqrt(2.0);  // half diagonal of the bar's section
  Check({"edge into edge",
         bar,
         Pose({0.3, 0, 2 * e - 0.04}, Rx(kPi / 4)),
         bar,
         Pose({0, 0.2, 0}, Rz(kPi / 2) * Rx(kPi / 4)),
         -0.04,
         {0, 0, e - 0.04},
         {0, 0, e}});
}

// ---------------------------------------------------------------------------------------------
// Known answers, cylinders and meshes.

TEST(CollisionKnownAnswer, Cylinder) {
  const Shape cyl = Shape::Cylinder(0.1, 1.0);
  const double tol = 1e-6;
  // Spheres and capsules against cylinders are exact here (their core's distance) unless the
  // core itself enters; boxes and cylinders apart come from FCL's GJK.
  KnownCase c{"sphere beside", Shape::Sphere(0.2), Pose({0.5, 0, 0.2}), cyl, Pose({0, 0, 0}), 0.2,
              {0.3, 0, 0.2},   {0.1, 0, 0.2}};
  c.tol = tol;
  Check(c);
  c.name = "sphere above the cap";
  c.X_WA = Pose({0.05, 0, 0.9});
  c.p_A = {0.05, 0, 0.7};
  c.p_B = {0.05, 0, 0.5};
  Check(c);
  c.name = "sphere penetrating the side";
  c.X_WA = Pose({0.25, 0, 0.2});
  c.d = -0.05;
  c.p_A = {0.05, 0, 0.2};
  c.p_B = {0.1, 0, 0.2};
  Check(c);
  c.name = "capsule across";
  c.a = Shape::Capsule(0.05, 0.4);
  c.X_WA = Pose({0.4, 0, 0.1}, kAlongY);
  c.d = 0.25;
  c.p_A = {0.35, 0, 0.1};
  c.p_B = {0.1, 0, 0.1};
  Check(c);
  c.name = "capsule into the cap";
  c.X_WA = Pose({0.05, 0, 0.5 + 0.05 - 0.02}, kAlongY);
  c.d = -0.02;
  c.p_A = {0.05, 0, 0.48};
  c.p_B = {0.05, 0, 0.5};
  c.unique_witness = false;
  c.n = Vector3d::UnitZ();
  Check(c);
  c.name = "box beside";
  c.method = DistanceMethod::kFcl;
  c.a = Shape::Box({0.2, 0.2, 0.2});
  c.X_WA = Pose({0.5, 0, 0});
  c.d = 0.3;
  c.n = Vector3d::UnitX();
  Check(c);
  c.name = "box penetrating";
  c.method = DistanceMethod::kEstimate;  // searched from an inscribed prism
  c.X_WA = Pose({0.15, 0, 0});
  c.d = -0.05;
  Check(c);
  c.name = "cylinders, parallel";
  c.method = DistanceMethod::kFcl;
  c.a = cyl;
  c.X_WA = Pose({0.5, 0, 0.3});
  c.d = 0.3;
  Check(c);
}

// A cube [-0.5, 0.5]³ as a closed, outward-oriented triangle mesh.
std::shared_ptr<TriangleMesh> CubeMesh(bool without_bottom = false) {
  auto mesh = std::make_shared<TriangleMesh>();
  for (int i = 0; i < 8; ++i) {
    mesh->vertices.emplace_back(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5);
  }
  mesh->triangles = {{4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4}, {2, 6, 3},
                     {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  if (!without_bottom) {
    mesh->triangles.push_back({0, 2, 1});
    mesh->triangles.push_back({1, 2, 3});
  }
  mesh->source = without_bottom ? "open cube" : "cube";
  return mesh;
}

Shape MeshShape(std::shared_ptr<const TriangleMesh> mesh) {
  Shape s;
  s.type = ShapeType::kMesh;
  s.mesh = std::move(mesh);
  return s;
}

TEST(CollisionKnownAnswer, ConvexMesh) {
  const Shape cube = MeshShape(CubeMesh());  // placed at z = 1: top face at z = 1.5
  const Isometry3d X_WM = Pose({0, 0, 1});
  // Exact in this library: convex meshes are polytopes for it.
  KnownCase c{"sphere above",   Shape::Sphere(0.5), Pose({0.1, 0.05, 2.3}), cube, X_WM, 0.3,
              {0.1, 0.05, 1.8}, {0.1, 0.05, 1.5}};
  Check(c);
  c.name = "sphere off an edge";
  c.a = Shape::Sphere(0.2);
  c.X_WA = Pose({0.8, 0.05, 1.9});
  c.d = 0.3;
  c.p_A = Vector3d(0.5, 0.05, 1.5) + 0.3 * Vector3d(0.6, 0, 0.8);
  c.p_B = {0.5, 0.05, 1.5};
  Check(c);
  c.name = "mesh first";
  c.a = cube;
  c.X_WA = X_WM;
  c.b = Shape::Sphere(0.2);
  c.X_WB = Pose({0.8, 0.05, 1.9});
  std::swap(c.p_A, c.p_B);
  Check(c);
  c.name = "tilted capsule above";
  const Vector3d low_end(0.1 - 0.25 * std::sin(kPi / 3), 0.05, 2.0 - 0.25 * std::cos(kPi / 3));
  c.a = Shape::Capsule(0.1, 0.5);
  c.X_WA = Pose({0.1, 0.05, 2.0}, Ry(kPi / 3));
  c.b = cube;
  c.X_WB = X_WM;
  c.d = low_end.z() - 1.6;
  c.p_A = low_end - Vector3d(0, 0, 0.1);
  c.p_B = {low_end.x(), 0.05, 1.5};
  Check(c);
  c.name = "sphere penetrating";
  c.a = Shape::Sphere(0.5);
  c.X_WA = Pose({0.1, 0.05, 1.8});
  c.d = -0.2;
  c.p_A = {0.1, 0.05, 1.3};
  c.p_B = {0.1, 0.05, 1.5};
  Check(c);
  c.name = "sphere wholly inside";
  c.a = Shape::Sphere(0.1);
  c.X_WA = Pose({0.1, 0.05, 1.3});
  c.d = -0.3;
  c.p_A = {0.1, 0.05, 1.2};
  c.p_B = {0.1, 0.05, 1.5};
  Check(c);
  c.name = "box vertex above";
  c.a = Shape::Box({0.2, 0.2, 0.2});
  c.X_WA = Pose({0.1, 0.05, 1.7 + 0.1 * std::sqrt(3.0)}, kVertexDown);
  c.d = 0.2;
  c.p_A = {0.1, 0.05, 1.7};
  c.p_B = {0.1, 0.05, 1.5};
  Check(c);
  c.name = "box face penetrating";
  c.X_WA = Pose({0.1, 0.05, 1.55});
  c.d = -0.05;
  c.unique_witness = false;
  c.n = Vector3d::UnitZ();
  Check(c);
  c.name = "mesh against mesh, apart";
  c.a = cube;
  c.X_WA = Pose({0.3, 0.2, 2.3});
  c.d = 0.3;
  Check(c);
  c.name = "mesh against mesh, penetrating";
  c.X_WA = Pose({0.3, 0.2, 1.8});
  c.d = -0.2;
  Check(c);
}

TEST(CollisionKnownAnswer, NonConvexMesh) {
  // Open at the bottom, so not closed: FCL's BVH only, penetration from its contacts.
  const Shape open = MeshShape(CubeMesh(true));
  const Isometry3d X_WM = Pose({0, 0, 1});
  // FCL's BVH finds the triangle, the witness points are recomputed on it exactly.
  KnownCase c{"sphere above",   Shape::Sphere(0.5), Pose({0.1, 0.05, 2.3}), open, X_WM, 0.3,
              {0.1, 0.05, 1.8}, {0.1, 0.05, 1.5}};
  c.method = DistanceMethod::kFcl;
  Check(c);
  c.name = "box vertex above";
  c.a = Shape::Box({0.2, 0.2, 0.2});
  c.X_WA = Pose({0.1, 0.05, 1.7 + 0.1 * std::sqrt(3.0)}, kVertexDown);
  c.d = 0.2;
  c.p_A = {0.1, 0.05, 1.7};
  c.p_B = {0.1, 0.05, 1.5};
  c.tol = 1e-6;
  Check(c);
  // Penetration: against a sphere or capsule the mesh is a surface, exact per triangle.
  c.name = "sphere penetrating the top";
  c.a = Shape::Sphere(0.5);
  c.X_WA = Pose({0.1, 0.05, 1.8});
  c.d = -0.2;
  c.p_A = {0.1, 0.05, 1.3};
  c.p_B = {0.1, 0.05, 1.5};
  c.method = DistanceMethod::kEstimate;
  c.tol = 1e-9;
  Check(c);
  // Otherwise FCL's deepest contact, with the triangle's normal.
  c.name = "box penetrating the top";
  c.a = Shape::Box({0.2, 0.2, 0.2});
  c.X_WA = Pose({0.1, 0.05, 1.55});
  c.d = -0.05;
  c.unique_witness = false;
  c.n = Vector3d::UnitZ();
  c.tol = 1e-6;
  Check(c);
}

// A box-shaped convex mesh must agree with the exact box routines (both paths are exact, by
// different means: edges and separating axes over the mesh's own faces and edges).
TEST(CollisionCrossCheck, ConvexMeshAgreesWithBox) {
  std::mt19937 rng(Seed());
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> size(0.05, 0.5);
  auto random_pose = [&](double spread) {
    const Eigen::Quaterniond q(unit(rng), unit(rng), unit(rng), unit(rng));
    return Pose(spread * Vector3d(unit(rng), unit(rng), unit(rng)),
                q.normalized().toRotationMatrix());
  };
  double worst_apart = 0.0, worst_contact = 0.0;
  int contact = 0;
  const int samples = Samples(300);
  for (int i = 0; i < samples; ++i) {
    const Vector3d box_size(2 * size(rng), 2 * size(rng), 2 * size(rng));
    auto mesh = CubeMesh();
    for (Vector3d& v : mesh->vertices) v = v.cwiseProduct(box_size);
    Shape other;
    switch (i % 3) {
      case 0:
        other = Shape::Sphere(size(rng));
        break;
      case 1:
        other = Shape::Capsule(0.5 * size(rng), 2 * size(rng));
        break;
      default:
        other = Shape::Box({2 * size(rng), 2 * size(rng), 2 * size(rng)});
    }
    const Isometry3d X_WA = random_pose(0.7), X_WB = random_pose(0.1);
    const PairDistance exact = Distance(other, X_WA, Shape::Box(box_size), X_WB);
    const PairDistance pd = Distance(other, X_WA, MeshShape(mesh), X_WB);
    ASSERT_EQ(pd.method, DistanceMethod::kAnalytic);
    ExpectInvariants(pd, 1e-9);
    const double error = std::abs(pd.distance_m - exact.distance_m);
    if (exact.distance_m > 0) {
      worst_apart = std::max(worst_apart, error);
      EXPECT_LT(error, 1e-7) << "sample " << i << " " << ToString(other.type)
                             << " apart: " << pd.distance_m << " vs exact " << exact.distance_m
                             << "\n"
                             << Describe(other, X_WA, Shape::Box(box_size), X_WB);
    } else {
      ++contact;
      worst_contact = std::max(worst_contact, error);
      EXPECT_LT(error, 1e-6) << "sample " << i << " " << ToString(other.type) << " in contact, "
                             << pd.distance_m << " vs exact " << exact.distance_m;
      // The search is an upper bound on the depth, never shallower than the truth.
      EXPECT_LE(pd.distance_m, exact.distance_m + 1e-9);
    }
  }
  std::printf("convex mesh vs box: %d of %d in contact, worst error apart %.3g, in contact %.3g\n",
              contact, samples, worst_apart, worst_contact);
  EXPECT_GT(contact, samples / 10);
}

// A closed convex prism of n sides around z, inscribed in a cylinder (radius, length).
std::shared_ptr<TriangleMesh> PrismMesh(double radius, double length, int n) {
  auto mesh = std::make_shared<TriangleMesh>();
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    for (const double z : {-0.5 * length, 0.5 * length}) {
      mesh->vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    mesh->triangles.push_back({2 * i, 2 * j, 2 * j + 1});  // side, outward
    mesh->triangles.push_back({2 * i, 2 * j + 1, 2 * i + 1});
    if (i > 0 && j > 0) {
      mesh->triangles.push_back({0, 2 * j, 2 * i});          // bottom, facing −z
      mesh->triangles.push_back({1, 2 * i + 1, 2 * j + 1});  // top, facing +z
    }
  }
  mesh->source = "prism";
  return mesh;
}

// Cylinders in contact: against spheres exactly (the centre's depth in closed form), against
// capsules, boxes and cylinders within the error of the 64-sided prism the search starts from.
// The oracle is a 180-sided prism mesh (the exact polytope path, tested above), within
// 1.6e-4 radius of the cylinder.
TEST(CollisionCrossCheck, CylinderContactAccuracy) {
  std::mt19937 rng(Seed());
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> size(0.05, 0.4);
  auto random_pose = [&](double spread) {
    const Eigen::Quaterniond q(unit(rng), unit(rng), unit(rng), unit(rng));
    return Pose(spread * Vector3d(unit(rng), unit(rng), unit(rng)),
                q.normalized().toRotationMatrix());
  };
  double worst_sphere = 0.0, worst_other = 0.0;
  int contact = 0;
  const int samples = Samples(160);
  for (int i = 0; i < samples; ++i) {
    const double radius = size(rng), length = 2 * size(rng);
    Shape other;
    switch (i % 4) {
      case 0:
        other = Shape::Sphere(size(rng));
        break;
      case 1:
        other = Shape::Capsule(0.5 * size(rng), 2 * size(rng));
        break;
      case 2:
        other = Shape::Box({2 * size(rng), 2 * size(rng), 2 * size(rng)});
        break;
      default:
        other = Shape::Cylinder(0.5 * size(rng), 2 * size(rng));
    }
    const Isometry3d X_WA = random_pose(0.5), X_WB = random_pose(0.05);
    const PairDistance pd = Distance(other, X_WA, Shape::Cylinder(radius, length), X_WB);
    ExpectInvariants(pd, 1e-9);
    if (pd.distance_m > 0) continue;
    ++contact;
    EXPECT_NE(pd.method, DistanceMethod::kFcl);
    if (other.type == ShapeType::kSphere) {
      const Vector3d c = X_WB.inverse() * X_WA.translation();
      const double rho = std::hypot(c.x(), c.y());
      const double outside =
          std::hypot(std::max(0.0, rho - radius), std::max(0.0, std::abs(c.z()) - 0.5 * length));
      const double inside = std::min(radius - rho, 0.5 * length - std::abs(c.z()));
      const double exact = (outside > 0 ? outside : -inside) - other.radius;
      worst_sphere = std::max(worst_sphere, std::abs(pd.distance_m - exact));
      EXPECT_NEAR(pd.distance_m, exact, 1e-9) << "sample " << i;
      continue;
    }
    Shape oracle_other = other;
    if (other.type == ShapeType::kCylinder) {
      oracle_other = MeshShape(PrismMesh(other.radius, other.length, 180));
    }
    const PairDistance oracle =
        Distance(oracle_other, X_WA, MeshShape(PrismMesh(radius, length, 180)), X_WB);
    const double error = pd.distance_m - oracle.distance_m;
    worst_other = std::max(worst_other, std::abs(error));
    const double prism_error = (1 - std::cos(kPi / 64) + 1.6e-4) * (radius + other.radius);
    EXPECT_LT(std::abs(error), prism_error)
        << "sample " << i << " " << ToString(other.type) << ": " << pd.distance_m << " vs "
        << oracle.distance_m << "\n"
        << Describe(other, X_WA, Shape::Cylinder(radius, length), X_WB);
  }
  std::printf("cylinder contacts: %d of %d; worst error vs sphere %.3g, vs others %.3g\n", contact,
              samples, worst_sphere, worst_other);
  EXPECT_GT(contact, samples / 10);
}

TEST(CollisionKnownAnswer, MinimumOverShapes) {
  // Body a has a far sphere and a near capsule; body b two boxes.
  const KinematicModel model = TwoBodyModel(
      {Shape::Sphere(0.1, Pose({0, 0, 2})), Shape::Capsule(0.1, 0.4, Pose({0, 0, 0.3}))},
      Isometry3d::Identity(),
      {Shape::Box({1, 1, 1}, Pose({5, 0, 0})), Shape::Box({1, 1, 0.2}, Pose({0, 0, -0.5}))},
      Isometry3d::Identity());
  CollisionModel collision(model, {{1, 2, 0.1, "a/b"}});
  const KinematicState state(model);
  const PairDistance pd = collision.ComputeDistance(state, 0);
  EXPECT_EQ(pd.shape_a, 1);
  EXPECT_EQ(pd.shape_b, 1);
  EXPECT_NEAR(pd.distance_m, 0.1 - 0.1 - (-0.4), 1e-12);  // core end z = 0.1, box top z = −0.4
  EXPECT_EQ(collision.num_geometries(1), 2);
  EXPECT_EQ(collision.GeometryName(1, 1), "a:1");
}

// ---------------------------------------------------------------------------------------------
// Cross-check of the analytic routines on random poses, against references written
// independently of them: swept spheres by a brute-force segment distance; with a box, apart by
// brute-force edge distances, in contact by the least support-function overlap over the
// candidate axes of the separating-axis theorem. FCL is no reference: its GJK occasionally
// stops centimetres short (seen on box pairs), its EPA capsule depths are often far off, and
// in Debian's build libccd's EPA aborts on some of these poses.

// The core of a shape: a segment for spheres and capsules (radius apart), else the box.
struct Core {
  bool box = false;
  Vector3d p0, p1;  // segment, world
  Isometry3d X;     // box pose
  Vector3d half;    // box half sizes
  double radius = 0.0;
};

Core CoreOf(const Shape& s, const Isometry3d& X) {
  Core c;
  c.X = X;
  if (s.type == ShapeType::kBox) {
    c.box = true;
    c.half = 0.5 * s.box_size;
  } else {
    const double h = s.type == ShapeType::kCapsule ? 0.5 * s.length : 0.0;
    c.p0 = X * Vector3d(0, 0, -h);
    c.p1 = X * Vector3d(0, 0, h);
    c.radius = s.radius;
  }
  return c;
}

// Extreme value of n·x over the core.
double CoreSupport(const Core& c, const Vector3d& n) {
  if (!c.box) return std::max(n.dot(c.p0), n.dot(c.p1));
  return n.dot(c.X.translation()) + c.half.dot((c.X.linear().transpose() * n).cwiseAbs());
}

// Minimum over t ∈ [0, 1] of a convex function, by ternary search.
template <typename F>
double MinimizeConvex(F f) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    (f(m1) < f(m2) ? hi : lo) = f(m1) < f(m2) ? m2 : m1;
  }
  return f(0.5 * (lo + hi));
}

double PointSegmentDistance(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d d = b - a;
  const double t =
      d.squaredNorm() > 0 ? std::min(1.0, std::max(0.0, (p - a).dot(d) / d.squaredNorm())) : 0.0;
  return (p - a - t * d).norm();
}

double PointBoxDistance(const Vector3d& p_W, const Core& box) {
  const Vector3d p = box.X.inverse() * p_W;
  return (p - p.cwiseMax(-box.half).cwiseMin(box.half)).norm();
}

double Reference(const Shape& a, const Isometry3d& X_WA, const Shape& b, const Isometry3d& X_WB) {
  const Core ca = CoreOf(a, X_WA), cb = CoreOf(b, X_WB);
  const double radii = ca.radius + cb.radius;
  if (!ca.box && !cb.box) {
    return MinimizeConvex([&](double t) {
             return PointSegmentDistance(ca.p0 + t * (ca.p1 - ca.p0), cb.p0, cb.p1);
           }) -
           radii;
  }
  // Do the cores overlap? Least overlap over the candidate axes (box axes, their cross
  // products with the other core's edge directions), both signs.
  std::vector<Vector3d> axes, edges[2];
  for (int k = 0; k < 2; ++k) {
    const Core& c = k == 0 ? ca : cb;
    if (c.box) {
      for (int i = 0; i < 3; ++i) {
        axes.push_back(c.X.linear().col(i));
        edges[k].push_back(c.X.linear().col(i));
      }
    } else if ((c.p1 - c.p0).norm() > 0) {
      edges[k].push_back((c.p1 - c.p0).normalized());
    }
  }
  for (const Vector3d& e : edges[0]) {
    for (const Vector3d& f : edges[1]) {
      if (e.cross(f).norm() > 1e-9) axes.push_back(e.cross(f).normalized());
    }
  }
  double core_overlap = std::numeric_limits<double>::infinity();
  for (const Vector3d& u : axes) {
    for (const Vector3d& n : {u, Vector3d(-u)}) {
      core_overlap = std::min(core_overlap, CoreSupport(cb, n) + CoreSupport(ca, -n));
    }
  }
  if (core_overlap > 0) return -core_overlap - radii;
  // Cores apart. Two boxes: the least distance of the edges of each to the other.
  if (ca.box && cb.box) {
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 2; ++k) {
      const Core& e = k == 0 ? ca : cb;
      const Core& other = k == 0 ? cb : ca;
      for (int corner = 0; corner < 8; ++corner) {
        for (int axis = 0; axis < 3; ++axis) {
          if (corner & (1 << axis)) continue;  // from the low end of each edge
          Vector3d v0, v1;
          for (int i = 0; i < 3; ++i) v0[i] = (corner & (1 << i) ? 1 : -1) * e.half[i];
          v1 = v0;
          v1[axis] = e.half[axis];
          const Vector3d p0 = e.X * v0, p1 = e.X * v1;
          best = std::min(best, MinimizeConvex([&](double t) {
                            return PointBoxDistance(p0 + t * (p1 - p0), other);
                          }));
        }
      }
    }
    return best;
  }
  const Core& seg = ca.box ? cb : ca;
  const Core& box = ca.box ? ca : cb;
  return MinimizeConvex(
             [&](double t) { return PointBoxDistance(seg.p0 + t * (seg.p1 - seg.p0), box); }) -
         radii;
}

TEST(CollisionCrossCheck, AnalyticAgreesWithReference) {
  std::mt19937 rng(Seed());
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> size(0.05, 0.6);
  auto random_shape = [&](int kind) {
    if (kind == 0) return Shape::Sphere(size(rng));
    if (kind == 1) return Shape::Capsule(0.5 * size(rng), 2 * size(rng));
    return Shape::Box({2 * size(rng), 2 * size(rng), 2 * size(rng)});
  };
  auto random_pose = [&](double spread) {
    const Eigen::Quaterniond q(unit(rng), unit(rng), unit(rng), unit(rng));
    return Pose(spread * Vector3d(unit(rng), unit(rng), unit(rng)),
                q.normalized().toRotationMatrix());
  };
  int penetrating = 0;
  const int samples = Samples(600);
  for (int i = 0; i < samples; ++i) {
    const int ka = i % 3, kb = (i / 3) % 3;
    const Shape a = random_shape(ka), b = random_shape(kb);
    const Isometry3d X_WA = random_pose(0.8), X_WB = random_pose(0.1);
    const PairDistance pd = Distance(a, X_WA, b, X_WB);
    ASSERT_EQ(pd.method, DistanceMethod::kAnalytic);
    ExpectInvariants(pd, 1e-9);
    const double reference = Reference(a, X_WA, b, X_WB);
    if (reference < 0) ++penetrating;
    EXPECT_NEAR(pd.distance_m, reference, 1e-7)
        << "sample " << i << ": " << ToString(a.type) << " vs " << ToString(b.type) << "\n"
        << Describe(a, X_WA, b, X_WB);
  }
  EXPECT_GT(penetrating, samples / 10);
  EXPECT_LT(penetrating, samples - samples / 10);
}

// A query with a cutoff skips geometry pairs by lower bounds (bounding spheres, a sphere
// against a box, capsule or cylinder, two boxes' face gaps): it must find what the full query
// finds wherever that is closer than the cutoff, and nothing otherwise. Long thin shapes, so
// the bounding spheres are loose and the tighter bounds decide.
TEST(CollisionCutoff, PrunedQueryAgreesWithFullQuery) {
  std::mt19937 rng(Seed());
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> thin(0.01, 0.06);
  std::uniform_real_distribution<double> long_side(0.2, 1.0);
  std::uniform_real_distribution<double> cut(0.0, 0.3);
  auto random_pose = [&](double spread) {
    const Eigen::Quaterniond q(unit(rng), unit(rng), unit(rng), unit(rng));
    return Pose(spread * Vector3d(unit(rng), unit(rng), unit(rng)), q.normalized().toRotationMatrix());
  };
  auto random_shape = [&](int kind) {
    Shape s = kind == 0   ? Shape::Sphere(thin(rng))
              : kind == 1 ? Shape::Capsule(thin(rng), long_side(rng))
              : kind == 2 ? Shape::Box({long_side(rng), thin(rng), long_side(rng)})
                          : Shape::Cylinder(thin(rng), long_side(rng));
    s.X_BS = random_pose(0.2);
    return s;
  };
  const int samples = Samples(400);
  int closer = 0, farther = 0;
  for (int i = 0; i < samples; ++i) {
    std::vector<Shape> a, b;
    for (int k = 0; k < 3; ++k) a.push_back(random_shape((i + k) % 4));
    for (int k = 0; k < 2; ++k) b.push_back(random_shape((i / 4 + k) % 4));
    const KinematicModel model = TwoBodyModel(a, random_pose(0.5), b, random_pose(0.1));
    const CollisionModel collision(model, {{1, 2, 0.1, "a/b"}});
    const KinematicState state(model);
    const PairDistance full = collision.ComputeDistance(state, 0);
    const double cutoff = cut(rng);
    const PairDistance pruned = collision.ComputeDistance(state, 0, cutoff);
    if (full.distance_m < cutoff) {
      ++closer;
      EXPECT_NEAR(pruned.distance_m, full.distance_m, 1e-12) << "sample " << i << ", cutoff " << cutoff;
    } else {
      ++farther;
      EXPECT_EQ(pruned.method, DistanceMethod::kNone) << "sample " << i << ": " << pruned.distance_m
                                                      << " found beyond the cutoff " << cutoff;
    }
  }
  EXPECT_GT(closer, samples / 10);
  EXPECT_GT(farther, samples / 10);
}

// ---------------------------------------------------------------------------------------------
// Gradients against central differences, on a small arm:
//   world ─ j1 (revolute z) ─ link1 ─ j2 (revolute y) ─ link2 ─ j3 (prismatic x) ─ tip
// with a box "table" fixed in the world.

KinematicModel ArmModel() {
  ModelBuilder builder;
  builder.AddBody(
      FixedBody("table", Pose({0.45, 0.1, 0.35}, Rz(0.3)), {Shape::Box({0.3, 0.3, 0.2})}));
  Body link1;
  link1.name = "link1";
  link1.parent = 0;
  link1.joint_name = "j1";
  link1.joint_type = JointType::kRevolute;
  link1.axis_J = Vector3d::UnitZ();
  link1.X_PJ = Pose({0, 0, 0.2});
  link1.collision = {Shape::Capsule(0.04, 0.3, Pose({0, 0, 0.15})),
                     Shape::Box({0.08, 0.12, 0.08}, Pose({0.02, 0, 0.3}, Rz(0.2)))};
  const int b1 = builder.AddBody(link1, Dof{"j1", -1, true, -3.2, 3.2});
  Body link2;
  link2.name = "link2";
  link2.parent = b1;
  link2.joint_name = "j2";
  link2.joint_type = JointType::kRevolute;
  link2.axis_J = Vector3d::UnitY();
  link2.X_PJ = Pose({0, 0, 0.35});
  link2.collision = {Shape::Capsule(0.035, 0.5, Pose({0.25, 0, 0}, kAlongX))};
  const int b2 = builder.AddBody(link2, Dof{"j2", -1, true, -0.4, 1.2});
  Body tip;
  tip.name = "tip";
  tip.parent = b2;
  tip.joint_name = "j3";
  tip.joint_type = JointType::kPrismatic;
  tip.axis_J = Vector3d::UnitX();
  tip.X_PJ = Pose({0.5, 0, 0});
  tip.collision = {Shape::Sphere(0.05),
                   Shape::Box({0.06, 0.1, 0.04}, Pose({0.05, 0, 0}, Rx(0.3) * Rz(0.5)))};
  builder.AddBody(tip, Dof{"j3", -1, true, -0.2, 0.2});
  return std::move(builder).Build();
}

std::vector<CollisionPair> ArmPairs(const KinematicModel& model) {
  std::vector<CollisionPair> pairs = MakePairs(model, {"link1", "link2", "tip"}, {"table"}, 0.1);
  const std::vector<CollisionPair> self = MakePairs(model, {"tip"}, {"link1"}, 0.1);
  pairs.insert(pairs.end(), self.begin(), self.end());
  return pairs;
}

// DistanceGradient against central differences of the signed distance (h = 1e-6) at random
// configurations, skipping where the witness geometry or feature switches between the two
// sides or |d| is tiny. tolerance(pd) gives the allowed error (infinity: report only).
// Returns the number checked; expects most to be.
template <typename Tolerance>
int CheckGradients(const KinematicModel& model, const CollisionModel& collision, int samples,
                   int* penetrating, Tolerance tolerance) {
  KinematicState state(model);
  CollisionState workspace(collision);
  std::mt19937 rng(Seed());
  const int n = model.num_dofs();
  const double h = 1e-6;
  Eigen::RowVectorXd grad(n);
  int total = 0, checked = 0;
  *penetrating = 0;
  double worst[4] = {0, 0, 0, 0};  // per DistanceMethod
  for (int s = 0; s < samples; ++s) {
    Eigen::VectorXd q(n);
    for (int j = 0; j < n; ++j) {
      q[j] = std::uniform_real_distribution<double>(model.lower_limits()[j],
                                                    model.upper_limits()[j])(rng);
    }
    for (int p = 0; p < collision.num_pairs(); ++p) {
      state.Update(q);
      const PairDistance pd = collision.ComputeDistance(state, p);
      workspace.DistanceGradient(state, pd, grad);
      ++total;
      if (std::abs(pd.distance_m) < 1e-4) continue;
      Eigen::RowVectorXd fd(n);
      bool smooth = true;
      for (int j = 0; j < n && smooth; ++j) {
        PairDistance side[2];
        for (int k = 0; k < 2; ++k) {
          Eigen::VectorXd qk = q;
          qk[j] += k == 0 ? h : -h;
          state.Update(qk);
          side[k] = collision.ComputeDistance(state, p);
          smooth = smooth && side[k].shape_a == pd.shape_a && side[k].shape_b == pd.shape_b &&
                   (side[k].n_W - pd.n_W).norm() < 1e-3 &&
                   (side[k].distance_m < 0) == (pd.distance_m < 0);
        }
        fd[j] = (side[0].distance_m - side[1].distance_m) / (2 * h);
      }
      if (!smooth) continue;
      ++checked;
      if (pd.distance_m < 0) ++*penetrating;
      const double error = (fd - grad).cwiseAbs().maxCoeff();
      double& w = worst[static_cast<int>(pd.method)];
      w = std::max(w, error);
      EXPECT_LT(error, tolerance(pd))
          << "sample " << s << " pair " << collision.pair(p).name << " (" << ToString(pd.method)
          << ") d = " << pd.distance_m << " at q = " << q.transpose() << "\n analytic " << grad
          << "\n numeric  " << fd;
    }
  }
  std::printf(
      "gradient check: %d of %d pair distances checked (%d penetrating); worst error: "
      "analytic %.3g, fcl %.3g, estimate %.3g\n",
      checked, total, *penetrating, worst[1], worst[2], worst[3]);
  EXPECT_GT(checked, total / 2);
  return checked;
}

TEST(CollisionGradient, MatchesCentralDifferences) {
  const KinematicModel model = ArmModel();
  const CollisionModel collision(model, ArmPairs(model));
  ASSERT_EQ(collision.num_pairs(), 4);
  int penetrating = 0;
  CheckGradients(model, collision, Samples(400), &penetrating, [](const PairDistance& pd) {
    EXPECT_EQ(pd.method, DistanceMethod::kAnalytic);
    return 1e-5;
  });
  EXPECT_GT(penetrating, 20);
}

// The same against a cylinder, a convex mesh and an octree in the world.
TEST(CollisionGradient, MatchesCentralDifferencesBeyondPrimitives) {
  ModelBuilder builder;
  const KinematicModel arm = ArmModel();
  for (int b = 1; b < arm.num_bodies(); ++b) {
    Body body = arm.body(b);
    if (body.name == "table") continue;
    Dof dof;
    if (body.dof >= 0) dof = arm.dof(body.dof);
    body.dof = -1;
    body.parent = builder.FindBody(arm.body(body.parent).name);
    builder.AddBody(body, dof);
  }
  auto mesh = CubeMesh();
  for (Vector3d& v : mesh->vertices) v = v.cwiseProduct(Vector3d(0.3, 0.2, 0.15));
  builder.AddBody(
      FixedBody("post", Pose({0.45, -0.25, 0.5}, Rx(0.3)), {Shape::Cylinder(0.05, 0.6)}));
  builder.AddBody(FixedBody("crate", Pose({0.4, 0.3, 0.4}, Rz(0.4)), {MeshShape(mesh)}));
  const KinematicModel model = std::move(builder).Build();
  CollisionModel collision(model);
  auto tree = std::make_shared<octomap::OcTree>(0.05);
  for (double x = 0.3; x < 0.8; x += 0.05) {
    for (double y = -0.1; y < 0.1; y += 0.05) tree->updateNode(x + 0.025, y + 0.025, 0.325, true);
  }
  tree->updateInnerOccupancy();
  collision.AddOctree(tree, 0);
  collision.AddPairs(MakePairs(model, {"link2", "tip"}, {"post", "crate", "world"}, 0.1));
  // Exact paths to 1e-5; FCL's (the tip's box against the post: its GJK polished by
  // alternating projections, which converge slowly between near-parallel features) to 1e-4.
  // The prism search for a box in a cylinder only estimates the direction: its worst error is
  // printed, not bounded.
  const int post = model.FindBody("post");
  int penetrating = 0;
  CheckGradients(model, collision, Samples(300), &penetrating, [&](const PairDistance& pd) {
    if (pd.method == DistanceMethod::kFcl) return 1e-4;
    const bool cylinder = collision.pair(pd.pair).body_b == post;
    if (pd.method == DistanceMethod::kEstimate && cylinder) {
      return std::numeric_limits<double>::infinity();
    }
    return 1e-5;
  });
  EXPECT_GT(penetrating, 10);
}

TEST(CollisionGradient, ZeroForTheWorldAndInfiniteDistance) {
  const KinematicModel model = ArmModel();
  CollisionModel collision(model, ArmPairs(model));
  collision.AddOctree(std::make_shared<octomap::OcTree>(0.1), 0);  // empty
  collision.AddPairs(MakePairs(model, {"tip"}, {"world"}, 0.1));
  KinematicState state(model);
  CollisionState workspace(collision);
  const PairDistance pd = collision.ComputeDistance(state, collision.num_pairs() - 1);
  EXPECT_EQ(pd.method, DistanceMethod::kNone);
  EXPECT_TRUE(std::isinf(pd.distance_m));
  Eigen::RowVectorXd grad = Eigen::RowVectorXd::Constant(model.num_dofs(), 7.0);
  workspace.DistanceGradient(state, pd, grad);
  EXPECT_TRUE(grad.isZero());
  EXPECT_EQ(ProximityPenalty(pd.distance_m, 0.1, nullptr), 0.0);
}

TEST(CollisionAllocation, AnalyticQueriesDoNotAllocate) {
  const KinematicModel model = ArmModel();
  const CollisionModel collision(model, ArmPairs(model));
  KinematicState state(model);
  CollisionState workspace(collision);
  std::vector<PairDistance> out;
  Eigen::RowVectorXd grad(model.num_dofs());
  Eigen::VectorXd q = model.NeutralConfiguration();
  state.Update(q);
  collision.ComputeDistances(state, &out);  // sizes `out`
  g_allocations = 0;
  g_count_allocations = true;
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  for (int i = 0; i < 100; ++i) {
    q[0] = 0.03 * i;
    q[1] = 0.01 * i;
    state.Update(q);
    collision.ComputeDistances(state, &out);
    for (const PairDistance& pd : out) workspace.DistanceGradient(state, pd, grad);
  }
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(true);
#endif
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // The guard counts: sizing a fresh output does allocate.
  std::vector<PairDistance> fresh;
  g_allocations = 0;
  g_count_allocations = true;
  collision.ComputeDistances(state, &fresh);
  g_count_allocations = false;
  EXPECT_GT(g_allocations.load(), 0);
}

// ---------------------------------------------------------------------------------------------
// Octrees.

// Occupied 0.1 m cells [1.0, 1.2] × [0, 0.1] × [0, 0.1] and [1.0, 1.1] × [0.1, 0.2] × [0, 0.1].
std::shared_ptr<octomap::OcTree> SmallOctree() {
  auto tree = std::make_shared<octomap::OcTree>(0.1);
  tree->updateNode(octomap::point3d(1.05f, 0.05f, 0.05f), true);
  tree->updateNode(octomap::point3d(1.15f, 0.05f, 0.05f), true);
  tree->updateNode(octomap::point3d(1.05f, 0.15f, 0.05f), true);
  tree->updateInnerOccupancy();
  return tree;
}

struct OctreeScene {
  OctreeScene(const Shape& shape, const Isometry3d& X_OS,
              std::shared_ptr<const octomap::OcTree> tree = SmallOctree(),
              const Isometry3d& X_WO_in = Pose({0.2, -0.3, 0.1}, Rz(0.4) * Rx(0.2)))
      : X_WO(X_WO_in),
        model([&] {
          ModelBuilder builder;
          builder.AddBody(FixedBody("probe", X_WO * X_OS, {shape}));
          return std::move(builder).Build();
        }()),
        collision(model),
        state(model) {
    collision.AddOctree(std::move(tree), 0, X_WO, "scene");
    collision.AddPairs(MakePairs(model, {"probe"}, {"world"}, 0.1));
  }
  Isometry3d X_WO;
  KinematicModel model;
  CollisionModel collision;
  KinematicState state;
};

TEST(CollisionOctree, SphereApart) {
  const double resolution = 0.1;
  const OctreeScene scene(Shape::Sphere(0.2), Pose({0.5, 0.05, 0.05}));
  const PairDistance pd = scene.collision.ComputeDistance(scene.state, 0);
  EXPECT_EQ(pd.method, DistanceMethod::kAnalytic);  // cell by cell near it
  EXPECT_EQ(pd.shape_b, 0);
  EXPECT_EQ(scene.collision.GeometryName(0, 0), "scene");
  EXPECT_GT(pd.distance_m, 0.0);
  EXPECT_NEAR(pd.distance_m, 0.3, resolution);
  // The cells are exact boxes, so in fact the answer is exact (octomap's float centres):
  EXPECT_NEAR(pd.distance_m, 0.3, 1e-6);
  EXPECT_LT((pd.p_A_W - scene.X_WO * Vector3d(0.7, 0.05, 0.05)).norm(), 1e-6) << Str(pd.p_A_W);
  EXPECT_LT((pd.p_B_W - scene.X_WO * Vector3d(1.0, 0.05, 0.05)).norm(), 1e-6) << Str(pd.p_B_W);
  ExpectInvariants(pd, 1e-6);
}

TEST(CollisionOctree, SphereNearACorner) {
  const OctreeScene scene(Shape::Sphere(0.1), Pose({1.4, 0.3, 0.05}));
  const PairDistance pd = scene.collision.ComputeDistance(scene.state, 0);
  // Nearest cell corner edge: (1.2, 0.1) in x–y for the first row, (1.1, 0.2) for the second.
  const double expected = std::min(std::hypot(0.2, 0.2), std::hypot(0.3, 0.1)) - 0.1;
  EXPECT_GT(pd.distance_m, 0.0);
  EXPECT_NEAR(pd.distance_m, expected, 1e-6);
  ExpectInvariants(pd, 1e-6);
}

TEST(CollisionOctree, CapsuleApart) {
  const OctreeScene scene(Shape::Capsule(0.05, 0.6), Pose({0.5, 0.1, 0.05}, kAlongY));
  const PairDistance pd = scene.collision.ComputeDistance(scene.state, 0);
  EXPECT_NEAR(pd.distance_m, 0.45, 1e-6);
  EXPECT_NEAR(pd.n_W.dot(scene.X_WO.linear() * Vector3d::UnitX()), -1.0, 1e-6);
  ExpectInvariants(pd, 1e-6);
}

TEST(CollisionOctree, SpherePenetrating) {
  const OctreeScene scene(Shape::Sphere(0.2), Pose({0.85, 0.05, 0.05}));
  const PairDistance pd = scene.collision.ComputeDistance(scene.state, 0);
  EXPECT_EQ(pd.method, DistanceMethod::kEstimate);
  // Cell by cell with the exact routines; octomap keeps cell centres in float (~1e-7 m).
  EXPECT_NEAR(pd.distance_m, -0.05, 1e-6);
  // From the octree toward the sphere: −x in the octree frame.
  EXPECT_NEAR(pd.n_W.dot(scene.X_WO.linear() * Vector3d::UnitX()), -1.0, 1e-9) << Str(pd.n_W);
  EXPECT_LT((pd.p_A_W - scene.X_WO * Vector3d(1.05, 0.05, 0.05)).norm(), 1e-6) << Str(pd.p_A_W);
  EXPECT_LT((pd.p_B_W - scene.X_WO * Vector3d(1.0, 0.05, 0.05)).norm(), 1e-6) << Str(pd.p_B_W);
  ExpectInvariants(pd, 1e-9);
}

TEST(CollisionOctree, CapsulePenetrating) {
  // Lying across both cells of the first row, 0.03 into their top faces (z = 0.1).
  const OctreeScene scene(Shape::Capsule(0.05, 0.3), Pose({1.1, 0.05, 0.12}, kAlongX));
  const PairDistance pd = scene.collision.ComputeDistance(scene.state, 0);
  EXPECT_EQ(pd.method, DistanceMethod::kEstimate);
  EXPECT_NEAR(pd.distance_m, -0.03, 1e-6);
  EXPECT_NEAR(pd.n_W.dot(scene.X_WO.linear() * Vector3d::UnitZ()), 1.0, 1e-9) << Str(pd.n_W);
  ExpectInvariants(pd, 1e-9);
}

// Random shapes against a random octree (with a pruned 8-cell block, i.e. a coarser leaf),
// against brute force: every occupied leaf as a box, the least distance.
TEST(CollisionOctree, AgreesWithEveryCell) {
  std::mt19937 rng(Seed());
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto tree = std::make_shared<octomap::OcTree>(0.05);
  for (int i = 0; i < 60; ++i) {
    tree->updateNode(
        octomap::point3d(0.3f * static_cast<float>(unit(rng)), 0.3f * static_cast<float>(unit(rng)),
                         0.1f * static_cast<float>(unit(rng))),
        true);
  }
  for (const float x : {0.425f, 0.475f}) {  // a 2 × 2 × 2 block at depth 15
    for (const float y : {0.425f, 0.475f}) {
      for (const float z : {0.025f, 0.075f}) tree->updateNode(octomap::point3d(x, y, z), true);
    }
  }
  tree->updateInnerOccupancy();
  tree->prune();
  std::vector<std::pair<Vector3d, double>> cells;  // centre, size
  bool coarse = false;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    if (!tree->isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    cells.emplace_back(Vector3d(c.x(), c.y(), c.z()), it.getSize());
    coarse = coarse || it.getSize() > 0.06;
  }
  ASSERT_TRUE(coarse);
  const Isometry3d X_WO = Pose({0.1, -0.2, 0.3}, Rz(0.5) * Ry(0.2));
  int contact = 0, below_cutoff = 0;
  const int samples = Samples(120);
  for (int i = 0; i < samples; ++i) {
    Shape shape;
    switch (i % 4) {
      case 0:
        shape = Shape::Sphere(0.03 + 0.05 * std::abs(unit(rng)));
        break;
      case 1:
        shape = Shape::Capsule(0.02 + 0.03 * std::abs(unit(rng)), 0.3 * std::abs(unit(rng)));
        break;
      case 2:
        shape = Shape::Box({0.1, 0.05 + 0.1 * std::abs(unit(rng)), 0.04});
        break;
      default:
        shape = Shape::Cylinder(0.03, 0.2);
    }
    const Eigen::Quaterniond q(unit(rng), unit(rng), unit(rng), unit(rng));
    const Isometry3d X_OS = Pose(Vector3d(0.5 * unit(rng), 0.5 * unit(rng), 0.25 * unit(rng)),
                                 q.normalized().toRotationMatrix());
    const OctreeScene scene(shape, X_OS, tree, X_WO);
    const PairDistance pd = scene.collision.ComputeDistance(scene.state, 0);
    double brute = std::numeric_limits<double>::infinity();
    for (const auto& [c, size] : cells) {
      brute = std::min(brute, Distance(shape, X_WO * X_OS, Shape::Box(Vector3d::Constant(size)),
                                       X_WO * Eigen::Translation3d(c))
                                  .distance_m);
    }
    if (brute < 0) ++contact;
    // 1e-7: octomap hands out the brute force's cell centres in float.
    EXPECT_NEAR(pd.distance_m, brute, 1e-7) << "sample " << i << " " << ToString(shape.type);
    ExpectInvariants(pd, 1e-9);
    // With a cutoff the search skips the cells no nearer than it: the same answer below it,
    // "not closer" beyond.
    for (const double cutoff : {0.03, 0.1}) {
      const PairDistance pruned = scene.collision.ComputeDistance(scene.state, 0, cutoff);
      if (pd.distance_m < cutoff) {
        ++below_cutoff;
        EXPECT_EQ(pruned.distance_m, pd.distance_m) << "sample " << i << ", cutoff " << cutoff;
        EXPECT_EQ(pruned.p_A_W, pd.p_A_W) << "sample " << i;
      } else {
        EXPECT_EQ(pruned.method, DistanceMethod::kNone) << "sample " << i << ", cutoff " << cutoff;
      }
    }
  }
  EXPECT_GT(contact, samples / 10);
  EXPECT_GT(below_cutoff, samples / 5);
}

// ---------------------------------------------------------------------------------------------
// Threads: a const model shared by workers with their own states gives the serial answers.

TEST(CollisionThreads, SharedModelGivesSerialAnswers) {
  ModelBuilder builder;
  Body arm;
  arm.name = "arm";
  arm.parent = 0;
  arm.joint_name = "j";
  arm.joint_type = JointType::kRevolute;
  arm.axis_J = Vector3d::UnitZ();
  arm.collision = {Shape::Capsule(0.05, 0.8, Pose({0.5, 0, 0.05}, kAlongX)),
                   Shape::Cylinder(0.04, 0.2, Pose({0.9, 0, 0.05}))};
  builder.AddBody(arm, Dof{"j", -1, false});
  builder.AddBody(FixedBody("cube", Pose({0.7, 0.4, 0.3}), {MeshShape(CubeMesh())}));
  builder.AddBody(FixedBody("post", Pose({-0.6, 0.2, 0}), {Shape::Box({0.1, 0.1, 1})}));
  const KinematicModel model = std::move(builder).Build();
  CollisionModel collision(model);
  collision.AddOctree(SmallOctree(), 0, Pose({-0.3, -0.9, 0}));
  collision.AddPairs(MakePairs(model, {"arm"}, {"cube", "post", "world"}, 0.1));
  const int count = 200;
  auto run = [&](std::vector<PairDistance>* all) {
    KinematicState state(model);
    std::vector<PairDistance> out;
    for (int i = 0; i < count; ++i) {
      state.Update(Eigen::VectorXd::Constant(1, 2 * kPi * i / count));
      collision.ComputeDistances(state, &out);
      all->insert(all->end(), out.begin(), out.end());
    }
  };
  std::vector<PairDistance> serial, first, second;
  run(&serial);
  std::thread t1(run, &first), t2(run, &second);
  t1.join();
  t2.join();
  ASSERT_EQ(serial.size(), first.size());
  ASSERT_EQ(serial.size(), second.size());
  int below_zero = 0;
  for (std::size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(serial[i].distance_m, first[i].distance_m) << i;
    EXPECT_EQ(serial[i].distance_m, second[i].distance_m) << i;
    EXPECT_EQ(serial[i].p_A_W, first[i].p_A_W) << i;
    if (serial[i].distance_m < 0) ++below_zero;
  }
  EXPECT_GT(below_zero, 0);
}

// ---------------------------------------------------------------------------------------------
// The penalty.

TEST(CollisionPenalty, OneSidedAndContinuouslyDifferentiable) {
  const double theta = 0.1, kappa = 10.0;
  double dc = 1.0;
  EXPECT_EQ(ProximityPenalty(0.2, theta, &dc, kappa), 0.0);
  EXPECT_EQ(dc, 0.0);
  EXPECT_NEAR(ProximityPenalty(0.04, theta, &dc, kappa), 0.06 * 0.06, 1e-15);
  EXPECT_NEAR(dc, -0.12, 1e-15);
  EXPECT_NEAR(ProximityPenalty(-0.02, theta, &dc, kappa), 0.12 * 0.12 + kappa * 0.02 * 0.02, 1e-15);
  // dc/dd against central differences, and continuity of c and c' at d = θ and d = 0.
  for (const double d : {-0.3, -0.05, -1e-3, 1e-3, 0.03, 0.099, 0.0999999}) {
    const double h = 1e-7;
    ProximityPenalty(d, theta, &dc, kappa);
    const double fd = (ProximityPenalty(d + h, theta, nullptr, kappa) -
                       ProximityPenalty(d - h, theta, nullptr, kappa)) /
                      (2 * h);
    EXPECT_NEAR(dc, fd, 1e-6) << "d = " << d;
  }
  for (const double at : {theta, 0.0}) {
    double left = 0, right = 0;
    const double c_left = ProximityPenalty(at - 1e-12, theta, &left, kappa);
    const double c_right = ProximityPenalty(at + 1e-12, theta, &right, kappa);
    EXPECT_NEAR(c_left, c_right, 1e-12) << "at " << at;
    EXPECT_NEAR(left, right, 1e-10) << "at " << at;
  }
  EXPECT_EQ(ProximityPenalty(0.0, 0.0, &dc), 0.0);
  EXPECT_GT(ProximityPenalty(-0.01, 0.0, &dc), 0.0);
  EXPECT_LT(dc, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Bad input.

// Expects InputError whose message contains `needle`.
template <typename F>
void ExpectInputError(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no InputError; expected one mentioning '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(CollisionInput, BadPairsAreRejected) {
  const KinematicModel model = TwoBodyModel({Shape::Sphere(0.1)}, Isometry3d::Identity(),
                                            {Shape::Sphere(0.1)}, Pose({1, 0, 0}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  ExpectInputError([&] { CollisionModel(model, {{1, 3, 0.1, "far"}}); }, "far");
  ExpectInputError([&] { CollisionModel(model, {{-1, 2, 0.1, "negative"}}); }, "negative");
  ExpectInputError([&] { CollisionModel(model, {{1, 1, 0.1, "self"}}); }, "itself");
  ExpectInputError(
      [&] {
        CollisionModel(model, {{0, 1, 0.1, "world"}});
      },
      "'world' has no collision geometry");
  ExpectInputError([&] { CollisionModel(model, {{1, 2, -0.1, "neg"}}); }, "threshold -0.1");
  ExpectInputError([&] { CollisionModel(model, {{1, 2, nan, "nan"}}); }, "nan");
  ExpectInputError([&] { CollisionModel(model, {{1, 2, inf, "inf"}}); }, "inf");
  // A failed AddPairs adds nothing.
  CollisionModel collision(model, {{1, 2, 0.1, "good"}});
  ExpectInputError([&] { collision.AddPairs({{1, 2, 0.1, "ok"}, {2, 2, 0.1, "bad"}}); }, "bad");
  EXPECT_EQ(collision.num_pairs(), 1);
  // With an octree the world has geometry.
  collision.AddOctree(SmallOctree(), 0);
  collision.AddPairs({{1, 0, 0.1, "a/world"}});
  EXPECT_EQ(collision.num_pairs(), 2);
}

TEST(CollisionInput, MakePairs) {
  const KinematicModel model = TwoBodyModel({Shape::Sphere(0.1)}, Isometry3d::Identity(),
                                            {Shape::Sphere(0.1)}, Pose({1, 0, 0}));
  const std::vector<CollisionPair> self = MakePairs(model, {"a", "b"}, {"a", "b"}, 0.002);
  ASSERT_EQ(self.size(), 1u);
  EXPECT_EQ(self[0].body_a, 1);
  EXPECT_EQ(self[0].body_b, 2);
  EXPECT_EQ(self[0].threshold_m, 0.002);
  EXPECT_EQ(self[0].name, "a/b");
  ExpectInputError([&] { MakePairs(model, {"a"}, {"basket"}, 0.1); }, "basket");
  ExpectInputError([&] { MakePairs(model, {"a"}, {"b"}, -1.0); }, "-1");
}

TEST(CollisionInput, BadShapesOctreesAndStates) {
  ExpectInputError(
      [] {
        const KinematicModel m = TwoBodyModel({Shape::Sphere(0.0)}, Isometry3d::Identity(),
                                              {Shape::Sphere(0.1)}, Isometry3d::Identity());
        CollisionModel c(m);
      },
      "radius 0");
  ExpectInputError(
      [] {
        auto mesh = CubeMesh();
        mesh->triangles.push_back({0, 1, 8});
        const KinematicModel m = TwoBodyModel({MeshShape(mesh)}, Isometry3d::Identity(),
                                              {Shape::Sphere(0.1)}, Isometry3d::Identity());
        CollisionModel c(m);
      },
      "vertex index");
  ExpectInputError(
      [] {
        const KinematicModel m = TwoBodyModel({Shape::Box({1, -1, 1})}, Isometry3d::Identity(),
                                              {Shape::Sphere(0.1)}, Isometry3d::Identity());
        CollisionModel c(m);
      },
      "body 'a' shape 0");
  const KinematicModel model = TwoBodyModel({Shape::Sphere(0.1)}, Isometry3d::Identity(),
                                            {Shape::Sphere(0.1)}, Pose({1, 0, 0}));
  CollisionModel collision(model, {{1, 2, 0.1, "a/b"}});
  ExpectInputError([&] { collision.AddOctree(nullptr, 0); }, "null");
  ExpectInputError([&] { collision.AddOctree(SmallOctree(), 3); }, "body 3");
  const KinematicModel arm = ArmModel();
  const KinematicState other(arm);
  std::vector<PairDistance> out;
  ExpectInputError([&] { collision.ComputeDistances(other, &out); }, "bodies");
  const KinematicState state(model);
  ExpectInputError([&] { collision.ComputeDistance(state, 1); }, "pair 1");
  CollisionState workspace(collision);
  const PairDistance pd = collision.ComputeDistance(state, 0);
  Eigen::RowVectorXd wrong(3);
  ExpectInputError([&] { workspace.DistanceGradient(state, pd, wrong); }, "3 entries");
}

}  // namespace
}  // namespace fg::models
