// The simulated depth camera: exact ray casting of every shape type, the optical-frame
// conventions, and the noise model (σ = k z², grazing-angle dropouts).

#include "fg/perception/depth_camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fg/models/error.h"

namespace fg::perception {
namespace {

// A model with one body holding `shape` at X_WS.
models::KinematicModel OneShape(const models::Shape& shape) {
  models::ModelBuilder builder;
  models::Body body;
  body.name = "thing";
  body.parent = 0;
  body.collision.push_back(shape);
  builder.AddBody(body);
  return std::move(builder).Build();
}

DepthCameraOptions NoNoise() {
  DepthCameraOptions options;
  options.noise.enabled = false;
  return options;
}

// A camera at the origin looking along world +x (so C's z is world x).
Eigen::Isometry3d LookAlongX() { return LookAt(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()); }

Eigen::Isometry3d At(double x, double y, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
}

TEST(LookAtTest, OpticalFrameConvention) {
  const Eigen::Isometry3d X_WC = LookAlongX();
  EXPECT_TRUE(X_WC.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));   // z forward
  EXPECT_TRUE(X_WC.linear().col(0).isApprox(-Eigen::Vector3d::UnitY()));  // x right
  EXPECT_TRUE(X_WC.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ()));  // y down
  EXPECT_NEAR(X_WC.linear().determinant(), 1.0, 1e-12);
  EXPECT_THROW(LookAt(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), InputError);
  EXPECT_THROW(LookAt(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()), InputError);
}

// The depth of the central ray against each shape type, 2 m in front of the camera.
TEST(DepthCameraTest, ExactDepthOfEveryShapeType) {
  struct Case {
    models::Shape shape;
    double depth;  // of the surface nearest the camera along the optical axis
  };
  const models::TriangleMesh tetra{
      {{-0.1, -0.1, -0.1}, {0.1, -0.1, -0.1}, {0.0, 0.1, -0.1}, {0.0, 0.0, 0.1}},
      {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}},
      "tetra"};
  models::Shape mesh;
  mesh.type = models::ShapeType::kMesh;
  mesh.mesh = std::make_shared<models::TriangleMesh>(tetra);
  // Turned so that its base (z = −0.1, which holds its frame's (0, 0)) faces the camera.
  mesh.X_BS = At(2.0, 0.0, 0.0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
  const std::vector<Case> cases = {
      {models::Shape::Sphere(0.1, At(2.0, 0.0, 0.0)), 1.9},
      {models::Shape::Box(Eigen::Vector3d(0.3, 0.2, 0.2), At(2.0, 0.0, 0.0)), 1.85},
      // Cylinder along world z: its side; along x: its cap.
      {models::Shape::Cylinder(0.05, 0.3, At(2.0, 0.0, 0.0)), 1.95},
      {models::Shape::Cylinder(
           0.05, 0.3, At(2.0, 0.0, 0.0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
       1.85},
      // Capsule along x: its spherical end.
      {models::Shape::Capsule(
           0.05, 0.3, At(2.0, 0.0, 0.0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
       1.80},
      // The tetrahedron's base, 0.1 in front of its frame: x = 2 − 0.1.
      {mesh, 1.9},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(models::ToString(c.shape.type));
    const models::KinematicModel model = OneShape(c.shape);
    models::KinematicState state(model);
    state.Update(Eigen::VectorXd::Zero(0));
    const DepthCamera camera(model, NoNoise());
    const CameraIntrinsics& K = camera.options().intrinsics;
    EXPECT_NEAR(camera.RayDepth(state, LookAlongX(), K.cx, K.cy), c.depth, 1e-9);
    const PointCloud cloud = camera.Render(state, LookAlongX());
    // The pixel nearest the principal point agrees, and its point lies on the ray.
    const int u = static_cast<int>(std::lround(K.cx)), v = static_cast<int>(std::lround(K.cy));
    const Eigen::Vector3f p = cloud.points[v * K.width + u];
    ASSERT_TRUE(p.allFinite());
    EXPECT_NEAR(p.z(), camera.RayDepth(state, LookAlongX(), u, v), 1e-5);
    EXPECT_NEAR(p.x(), (u - K.cx) / K.fx * p.z(), 1e-6);
    EXPECT_NEAR(p.y(), (v - K.cy) / K.fy * p.z(), 1e-6);
  }
}

TEST(DepthCameraTest, OrganizedImageLayoutAndMisses) {
  // A 0.2 m box 2 m ahead, shifted right (−y in the world, +x in the image) and down.
  const models::KinematicModel model =
      OneShape(models::Shape::Box(Eigen::Vector3d(0.02, 0.2, 0.2), At(2.0, -0.5, -0.3)));
  models::KinematicState state(model);
  state.Update(Eigen::VectorXd::Zero(0));
  const DepthCamera camera(model, NoNoise());
  const PointCloud cloud = camera.Render(state, LookAlongX());
  const CameraIntrinsics& K = camera.options().intrinsics;
  ASSERT_EQ(cloud.width, K.width);
  ASSERT_EQ(cloud.height, K.height);
  ASSERT_TRUE(cloud.organized());
  // The box covers pixels around u = cx + fx · 0.5 / 1.99, v = cy + fy · 0.3 / 1.99 …
  const int u = static_cast<int>(K.cx + K.fx * 0.5 / 1.99),
            v = static_cast<int>(K.cy + K.fy * 0.3 / 1.99);
  ASSERT_TRUE(cloud.points[v * K.width + u].allFinite());
  EXPECT_NEAR(cloud.points[v * K.width + u].z(), 1.99, 1e-6);
  // … and misses the principal point: no return there.
  EXPECT_FALSE(cloud.points[static_cast<int>(K.cy) * K.width + static_cast<int>(K.cx)].allFinite());
  // Its image is about fx · 0.2 / 1.99 ≈ 53 pixels square.
  const int hits = CountFinite(cloud);
  EXPECT_NEAR(hits, std::pow(K.fx * 0.2 / 1.99, 2), 250);
}

TEST(DepthCameraTest, DepthRangeLimits) {
  const models::KinematicModel near = OneShape(models::Shape::Sphere(0.1, At(0.3, 0, 0)));
  const models::KinematicModel far = OneShape(models::Shape::Sphere(0.5, At(7.0, 0, 0)));
  for (const models::KinematicModel* m : {&near, &far}) {
    models::KinematicState state(*m);
    state.Update(Eigen::VectorXd::Zero(0));
    EXPECT_EQ(CountFinite(DepthCamera(*m, NoNoise()).Render(state, LookAlongX())), 0);
  }
}

TEST(DepthCameraTest, NoiseGrowsWithTheSquareOfTheDepth) {
  for (double depth : {1.0, 2.0}) {
    // A wall facing the camera.
    const models::KinematicModel model =
        OneShape(models::Shape::Box(Eigen::Vector3d(0.02, 3.0, 3.0), At(depth + 0.01, 0, 0)));
    models::KinematicState state(model);
    state.Update(Eigen::VectorXd::Zero(0));
    const DepthCamera camera(model);  // default noise: σ = 0.0015 z²
    const PointCloud cloud = camera.Render(state, LookAlongX());
    double sum = 0.0, sum_sq = 0.0;
    int n = 0;
    for (const Eigen::Vector3f& p : cloud.points) {
      if (!p.allFinite()) continue;
      const double e = p.z() - depth;
      sum += e;
      sum_sq += e * e;
      ++n;
    }
    ASSERT_GT(n, 100000);
    const double mean = sum / n, sigma = std::sqrt(sum_sq / n - mean * mean);
    const double expected = camera.options().noise.sigma_per_m * depth * depth;
    EXPECT_NEAR(mean, 0.0, 0.05 * expected) << "depth " << depth;
    EXPECT_NEAR(sigma, expected, 0.03 * expected) << "depth " << depth;
  }
}

TEST(DepthCameraTest, DropoutsAtGrazingAngles) {
  // A floor seen from 0.3 m above, up to the horizon: the incidence angle grows with the
  // distance along it (70° at 0.8 m, 85° at 3.4 m).
  const models::KinematicModel model =
      OneShape(models::Shape::Box(Eigen::Vector3d(20.0, 20.0, 0.02), At(0, 0, -0.31)));
  models::KinematicState state(model);
  state.Update(Eigen::VectorXd::Zero(0));
  const Eigen::Isometry3d X_WC = LookAt(Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 0.0, -0.35));
  DepthCameraOptions clean;
  clean.noise.sigma_per_m = 0.0;  // dropouts only
  const DepthCamera camera(model, clean);
  const PointCloud cloud = camera.Render(state, X_WC);
  // Count returns by incidence angle, from the exact normal (+z) and the ray.
  int kept_shallow = 0, total_shallow = 0, kept_grazing = 0, total_grazing = 0;
  const CameraIntrinsics& K = clean.intrinsics;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const double z = camera.RayDepth(state, X_WC, u, v);
      if (!(z >= K.min_depth_m && z <= K.max_depth_m)) continue;
      const Eigen::Vector3d d_W =
          X_WC.linear() * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0).normalized();
      const double theta = std::acos(std::abs(d_W.z()));
      const bool kept = cloud.points[v * K.width + u].allFinite();
      if (theta < clean.noise.grazing_start_rad - 0.01) {
        ++total_shallow;
        kept_shallow += kept ? 1 : 0;
      } else if (theta > clean.noise.grazing_end_rad + 0.01) {
        ++total_grazing;
        kept_grazing += kept ? 1 : 0;
      }
    }
  }
  ASSERT_GT(total_shallow, 1000);
  ASSERT_GT(total_grazing, 1000);
  EXPECT_EQ(kept_shallow, total_shallow);  // below 70°: every return kept
  EXPECT_EQ(kept_grazing, 0);              // beyond 85°: none
}

TEST(DepthCameraTest, SeededAndReproducible) {
  const models::KinematicModel model = OneShape(models::Shape::Sphere(0.3, At(1.5, 0.0, 0.0)));
  models::KinematicState state(model);
  state.Update(Eigen::VectorXd::Zero(0));
  DepthCameraOptions options;
  options.noise.dropout_probability = 0.1;
  const DepthCamera camera(model, options);
  const PointCloud a = camera.Render(state, LookAlongX());
  const PointCloud b = camera.Render(state, LookAlongX());
  std::mt19937 other(99);
  const PointCloud c = camera.Render(state, LookAlongX(), &other);
  int same_ab = 0, same_ac = 0, valid = 0;
  for (size_t i = 0; i < a.points.size(); ++i) {
    const bool fa = a.points[i].allFinite(), fb = b.points[i].allFinite(),
               fc = c.points[i].allFinite();
    valid += fa ? 1 : 0;
    same_ab += (fa == fb && (!fa || a.points[i] == b.points[i])) ? 1 : 0;
    same_ac += (fa == fc && (!fa || a.points[i] == c.points[i])) ? 1 : 0;
  }
  EXPECT_EQ(same_ab, static_cast<int>(a.points.size()));
  EXPECT_LT(same_ac, static_cast<int>(a.points.size()) - valid / 2);
}

TEST(DepthCameraTest, BadInput) {
  DepthCameraOptions bad;
  bad.intrinsics.fx = 0.0;
  const models::KinematicModel model = OneShape(models::Shape::Sphere(0.1, At(1, 0, 0)));
  EXPECT_THROW(DepthCamera(model, bad), InputError);
  bad = DepthCameraOptions{};
  bad.noise.grazing_end_rad = 0.5;  // before the start
  EXPECT_THROW(DepthCamera(model, bad), InputError);
  const models::KinematicModel zero = OneShape(models::Shape::Sphere(0.0));
  EXPECT_THROW(DepthCamera{zero}, InputError);
  const DepthCamera camera(model);
  models::ModelBuilder two;  // a state of another model
  models::Body a, b;
  a.name = "a";
  a.parent = 0;
  b.name = "b";
  b.parent = 0;
  two.AddBody(a);
  two.AddBody(b);
  const models::KinematicModel two_bodies = std::move(two).Build();
  models::KinematicState state(two_bodies);
  state.Update(Eigen::VectorXd::Zero(0));
  EXPECT_THROW(camera.Render(state, LookAlongX()), InputError);
}

}  // namespace
}  // namespace fg::perception
