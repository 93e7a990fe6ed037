// The perception pipeline on simulated tabletop scenes (table, basket, mug, box, cylinder at
// known poses, seen by the simulated depth camera) and on bad clouds.

#include "fg/perception/perceive.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <random>

#include "fg/models/collision.h"
#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "fg/perception/depth_camera.h"
#include "sim_scene.h"

namespace fg::perception {
namespace {

using testing::MakeTabletopScene;
using testing::TabletopScene;
using testing::TrueObject;

// Two views of the table from the robot's side, about 1.1 m from its centre.
const Eigen::Vector3d kTableCenter(0.0, 0.0, 0.6);
Eigen::Isometry3d ViewA() { return LookAt(Eigen::Vector3d(0.9, 0.1, 1.3), kTableCenter); }
Eigen::Isometry3d ViewB() { return LookAt(Eigen::Vector3d(0.55, -0.75, 1.25), kTableCenter); }

PointCloud Render(const TabletopScene& scene, const Eigen::Isometry3d& X_WC,
                  std::uint32_t seed = 1) {
  DepthCameraOptions options;
  options.seed = seed;
  const DepthCamera camera(scene.model, options);
  models::KinematicState state(scene.model);
  state.Update(Eigen::VectorXd::Zero(scene.model.num_dofs()));
  return camera.Render(state, X_WC);
}

PerceptionOptions WithHint(const Eigen::Vector3d& hint) {
  PerceptionOptions options;
  options.target_hint_W = hint;
  return options;
}

// The index of the estimate nearest a true object, or -1.
int Nearest(const PerceptionResult& r, const TrueObject& truth) {
  int best = -1;
  double best_d = 0.05;  // an estimate farther than 5 cm is not this object
  for (size_t i = 0; i < r.objects.size(); ++i) {
    const double d = (r.objects[i].center_W - truth.center_W).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// Dimensions within `fraction` and centre within `tol_m` of the truth.
void ExpectMatches(const ObjectEstimate& e, const TrueObject& truth, double fraction = 0.10,
                   double tol_m = 0.01) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(e.dims_m[k], truth.dims_m[k], fraction * truth.dims_m[k])
        << truth.name << " dimension " << k << ": estimated " << e.dims_m.transpose() << ", true "
        << truth.dims_m.transpose();
  }
  EXPECT_LT((e.center_W - truth.center_W).norm(), tol_m)
      << truth.name << ": centre " << e.center_W.transpose() << ", true "
      << truth.center_W.transpose();
}

class TabletopTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new TabletopScene(MakeTabletopScene());
    cloud_a_ = new PointCloud(Render(*scene_, ViewA(), 1));
    cloud_b_ = new PointCloud(Render(*scene_, ViewB(), 2));
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete cloud_a_;
    delete cloud_b_;
  }
  static TabletopScene* scene_;
  static PointCloud* cloud_a_;
  static PointCloud* cloud_b_;
};
TabletopScene* TabletopTest::scene_ = nullptr;
PointCloud* TabletopTest::cloud_a_ = nullptr;
PointCloud* TabletopTest::cloud_b_ = nullptr;

TEST_F(TabletopTest, FindsTheTableAndEveryObject) {
  const PerceptionResult r = Perceive(*cloud_a_, ViewA());
  ASSERT_EQ(r.status, PerceptionStatus::kSuccess) << r.message;
  ASSERT_TRUE(r.support.found);
  EXPECT_NEAR(r.support.height_m, scene_->table_height_m, 0.01);
  EXPECT_GT(r.support.plane.normal_W.z(), std::cos(0.02));  // level within ~1°
  // The visible table top is most of the 1.2 × 0.8 m top.
  EXPECT_GT(r.support.extent_m.x(), 0.9);
  EXPECT_LT(r.support.extent_m.x(), 1.25);
  EXPECT_GT(r.support.extent_m.y(), 0.6);
  EXPECT_LT(r.support.extent_m.y(), 0.85);
  // The sensor is 0.7 m above the top.
  EXPECT_NEAR(r.support.sensor_height_m, 0.7, 0.01);
  // The collision box's top face is the plane.
  const models::Shape& table = r.support.collision_box;
  EXPECT_EQ(table.type, models::ShapeType::kBox);
  EXPECT_NEAR(table.X_BS.translation().z() + 0.5 * table.box_size.z(), r.support.height_m, 1e-6);

  ASSERT_EQ(r.objects.size(), scene_->objects.size()) << r.message;
  for (const TrueObject& truth : scene_->objects) {
    EXPECT_GE(Nearest(r, truth), 0) << truth.name << " not found";
  }
  // Without a hint the target is the largest: the basket.
  ASSERT_GE(r.target, 0);
  EXPECT_EQ(r.target, Nearest(r, scene_->object("basket")));
  for (const ObjectEstimate& o : r.objects) {
    EXPECT_FALSE(o.signature.empty());
    EXPECT_GE(o.hull.triangles.size(), 4u);
    EXPECT_GT(o.num_points, 100);
  }
}

// The acceptance: the target's dimensions within 10 %, its position within 1 cm, the
// right primitive; for each object chosen as the target by a hint near it.
TEST_F(TabletopTest, TargetVolumeWithinTolerance) {
  for (const std::string name : {"box", "cylinder", "mug", "basket"}) {
    SCOPED_TRACE(name);
    const TrueObject& truth = scene_->object(name);
    for (const auto& [cloud, X_WC] : {std::pair{cloud_a_, ViewA()}, std::pair{cloud_b_, ViewB()}}) {
      const PerceptionResult r = Perceive(*cloud, X_WC, WithHint(truth.center_W));
      ASSERT_EQ(r.status, PerceptionStatus::kSuccess) << r.message;
      EXPECT_NEAR(r.support.height_m, scene_->table_height_m, 0.01);
      ASSERT_GE(r.target, 0);
      const ObjectEstimate& t = r.target_object();
      EXPECT_EQ(t.primitive.type, truth.primitive)
          << "residuals box " << t.residual_m[0] << " cylinder " << t.residual_m[1] << " sphere "
          << t.residual_m[2];
      ExpectMatches(t, truth);
    }
  }
}

TEST_F(TabletopTest, BoundingBoxesHoldTheWholeObject) {
  const PerceptionResult r = Perceive(*cloud_a_, ViewA());
  ASSERT_TRUE(r.ok()) << r.message;
  // The mug's upright box includes its handle: 0.04 + 0.08 = 0.12 across, 0.08, 0.10 high.
  const int mug = Nearest(r, scene_->object("mug"));
  ASSERT_GE(mug, 0);
  const OrientedBox& box = r.objects[mug].box;
  EXPECT_NEAR(box.size_m.x(), 0.12, 0.012);
  EXPECT_NEAR(box.size_m.y(), 0.08, 0.008);
  EXPECT_NEAR(box.size_m.z(), 0.10, 0.01);
  EXPECT_GT(box.X_WB.linear().col(2).z(), 0.999);  // upright
  // Every hull vertex lies within the box (grown by a few millimetres of noise).
  const Eigen::Isometry3d X_BW = box.X_WB.inverse();
  for (const Eigen::Vector3d& v : r.objects[mug].hull.vertices) {
    const Eigen::Vector3d q = (X_BW * v).cwiseAbs() - 0.5 * box.size_m;
    EXPECT_LT(q.maxCoeff(), 0.006) << v.transpose();
  }
}

TEST_F(TabletopTest, HullIsClosedAndOutward) {
  const PerceptionResult r = Perceive(*cloud_a_, ViewA());
  ASSERT_TRUE(r.ok()) << r.message;
  for (const ObjectEstimate& o : r.objects) {
    const models::TriangleMesh& m = o.hull;
    ASSERT_GE(m.triangles.size(), 4u);
    // Closed: V − E + F = 2 for a triangulated convex polyhedron (E = 3F/2).
    EXPECT_EQ(static_cast<int>(m.vertices.size()) - 3 * static_cast<int>(m.triangles.size()) / 2 +
                  static_cast<int>(m.triangles.size()),
              2);
    // Outward: the signed volume by the divergence theorem is positive, and the points of the
    // object are inside every face's plane.
    double volume = 0.0;
    for (const Eigen::Vector3i& t : m.triangles) {
      volume += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
    }
    // Between a third of the box and a little more (the box ignores 0.5 % extreme points
    // at each side, the hull does not).
    EXPECT_GT(volume, 0.3 * o.box.size_m.prod());
    EXPECT_LT(volume, 1.15 * o.box.size_m.prod());
    for (const Eigen::Vector3i& t : m.triangles) {
      const Eigen::Vector3d n =
          (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
      EXPECT_LE(n.dot(o.box.X_WB.translation() - m.vertices[t[0]]), 1e-12);
    }
  }
}

TEST_F(TabletopTest, SameObjectSameSignatureFromTwoViews) {
  const PerceptionResult a = Perceive(*cloud_a_, ViewA());
  const PerceptionResult b = Perceive(*cloud_b_, ViewB());
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  std::vector<std::string> keys;
  for (const TrueObject& truth : scene_->objects) {
    SCOPED_TRACE(truth.name);
    const int ia = Nearest(a, truth), ib = Nearest(b, truth);
    ASSERT_GE(ia, 0);
    ASSERT_GE(ib, 0);
    // The candidate rule always matches two views of one object …
    EXPECT_TRUE(SignaturesMatch(a.objects[ia], b.objects[ib]))
        << a.objects[ia].signature << " vs " << b.objects[ib].signature;
    // … and for these objects, whose true sizes sit mid-bucket, the keys are equal.
    if (truth.name == "box" || truth.name == "cylinder") {
      EXPECT_EQ(a.objects[ia].signature, b.objects[ib].signature);
    }
    keys.push_back(a.objects[ia].signature);
  }
  // Different objects, different keys, and no candidate of one is another's key.
  for (size_t i = 0; i < keys.size(); ++i) {
    for (size_t j = i + 1; j < keys.size(); ++j) {
      EXPECT_NE(keys[i], keys[j]);
      const int ii = Nearest(a, scene_->objects[i]), jj = Nearest(a, scene_->objects[j]);
      EXPECT_FALSE(SignaturesMatch(a.objects[ii], a.objects[jj])) << keys[i] << " vs " << keys[j];
    }
  }
  EXPECT_EQ(a.objects[Nearest(a, scene_->object("box"))].signature, "box:60x100x160@10mm");
  EXPECT_EQ(a.objects[Nearest(a, scene_->object("cylinder"))].signature, "cylinder:d70xh200@10mm");
}

TEST_F(TabletopTest, RotatedObjectsKeepTheirSignature) {
  // The same objects turned by 0.7 rad on the table, a third view.
  const TabletopScene turned = MakeTabletopScene(0.7);
  const Eigen::Isometry3d X_WC = LookAt(Eigen::Vector3d(0.95, 0.35, 1.35), kTableCenter);
  const PerceptionResult r = Perceive(Render(turned, X_WC, 3), X_WC);
  const PerceptionResult a = Perceive(*cloud_a_, ViewA());
  ASSERT_TRUE(r.ok()) << r.message;
  for (const std::string name : {"box", "cylinder"}) {
    const int i = Nearest(r, turned.object(name)), j = Nearest(a, scene_->object(name));
    ASSERT_GE(i, 0) << name;
    ASSERT_GE(j, 0) << name;
    EXPECT_EQ(r.objects[i].signature, a.objects[j].signature) << name;
    ExpectMatches(r.objects[i], turned.object(name));
  }
}

TEST_F(TabletopTest, ObstacleOctreeHoldsTheOthersNotTheTargetNorTheTable) {
  const TrueObject& box = scene_->object("box");
  const PerceptionResult r = Perceive(*cloud_a_, ViewA(), WithHint(box.center_W));
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(r.obstacles);
  // Occupied leaves in the axis-aligned box of centre p and half-size h.
  auto occupied_in = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
    int n = 0;
    const octomap::point3d lo(p.x() - h.x(), p.y() - h.y(), p.z() - h.z());
    const octomap::point3d hi(p.x() + h.x(), p.y() + h.y(), p.z() + h.z());
    for (auto it = r.obstacles->begin_leafs_bbx(lo, hi), end = r.obstacles->end_leafs_bbx();
         it != end; ++it) {
      n += r.obstacles->isNodeOccupied(*it) ? 1 : 0;
    }
    return n;
  };
  // The region of an object: its footprint's circumcircle, from 1.5 cm above the table to
  // 1 cm over its top.
  auto region = [](const TrueObject& o, Eigen::Vector3d* center, Eigen::Vector3d* half) {
    const double r = 0.5 * o.dims_m.head<2>().norm() + 0.01;
    const double bottom = 0.615, top = o.center_W.z() + 0.5 * o.dims_m.z() + 0.01;
    *center = Eigen::Vector3d(o.center_W.x(), o.center_W.y(), 0.5 * (bottom + top));
    *half = Eigen::Vector3d(r, r, 0.5 * (top - bottom));
  };
  Eigen::Vector3d c, h;
  region(box, &c, &h);
  EXPECT_EQ(occupied_in(c, h), 0);  // the target is not an obstacle
  for (const std::string other : {"cylinder", "mug", "basket"}) {
    region(scene_->object(other), &c, &h);
    EXPECT_GT(occupied_in(c, h), 30) << other;
  }
  // Nor is the table top, away from the objects.
  EXPECT_EQ(occupied_in(Eigen::Vector3d(0.35, 0.0, 0.6), Eigen::Vector3d(0.05, 0.05, 0.02)), 0);
  EXPECT_NEAR(r.obstacles->getResolution(), PerceptionOptions{}.octree_resolution_m, 1e-12);
}

TEST_F(TabletopTest, ObstaclesPlugIntoTheCollisionModel) {
  const TrueObject& box = scene_->object("box");
  const PerceptionResult r = Perceive(*cloud_a_, ViewA(), WithHint(box.center_W));
  ASSERT_TRUE(r.ok()) << r.message;
  // A probe sphere at the cylinder's centre, the scene octree on the world.
  models::ModelBuilder builder;
  models::Body probe;
  probe.name = "probe";
  probe.parent = 0;
  probe.collision.push_back(models::Shape::Sphere(
      0.01, Eigen::Isometry3d(Eigen::Translation3d(scene_->object("cylinder").center_W))));
  builder.AddBody(probe);
  const models::KinematicModel model = std::move(builder).Build();
  models::CollisionModel collision(model);
  collision.AddOctree(r.obstacles, 0);
  collision.AddPairs({models::CollisionPair{1, 0, 0.1, "probe/scene"}});
  models::KinematicState state(model);
  state.Update(Eigen::VectorXd::Zero(0));
  const models::PairDistance d = collision.ComputeDistance(state, 0);
  // The probe sits inside the cylinder (r 0.035); the seen surface is at most ~5 cm away.
  EXPECT_LT(d.distance_m, 0.05);
}

TEST_F(TabletopTest, NanoflannAndPclAgree) {
  PerceptionOptions nano;
  PerceptionOptions pcl;
  pcl.neighbor_search = NeighborSearch::kPcl;
  const PerceptionResult a = Perceive(*cloud_a_, ViewA(), nano);
  const PerceptionResult b = Perceive(*cloud_a_, ViewA(), pcl);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_EQ(a.counts.after_outliers, b.counts.after_outliers);
  EXPECT_EQ(a.counts.plane_inliers, b.counts.plane_inliers);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].num_points, b.objects[i].num_points);
    EXPECT_EQ(a.objects[i].signature, b.objects[i].signature);
  }
}

TEST_F(TabletopTest, HintFarFromEveryObjectIsTargetNotFound) {
  const PerceptionResult r = Perceive(*cloud_a_, ViewA(), WithHint(Eigen::Vector3d(0.4, 0.3, 0.7)));
  EXPECT_EQ(r.status, PerceptionStatus::kTargetNotFound) << r.message;
  EXPECT_EQ(r.target, -1);
  EXPECT_EQ(r.objects.size(), scene_->objects.size());  // still reported
  ASSERT_TRUE(r.obstacles);                             // all of them obstacles
}

TEST_F(TabletopTest, PlaneAxisConstraint) {
  PerceptionOptions options;
  options.plane_axis_W = Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(Perceive(*cloud_a_, ViewA(), options).ok());
  // No plane has a normal along x in this scene.
  options.plane_axis_W = Eigen::Vector3d::UnitX();
  options.plane_max_tilt_rad = 0.1;
  EXPECT_EQ(Perceive(*cloud_a_, ViewA(), options).status, PerceptionStatus::kNoPlane);
}

TEST_F(TabletopTest, CancelStopsBetweenSteps) {
  int calls = 0;
  const PerceptionResult r =
      Perceive(*cloud_a_, ViewA(), PerceptionOptions{}, [&] { return ++calls >= 3; });
  EXPECT_EQ(r.status, PerceptionStatus::kCancelled);
  EXPECT_EQ(calls, 3);
  EXPECT_TRUE(r.objects.empty());
  EXPECT_TRUE(r.support.found == false);  // stopped after outlier removal, before the plane
}

TEST_F(TabletopTest, TimingsAndCountsAreFilled) {
  const PerceptionResult r = Perceive(*cloud_a_, ViewA());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.counts.input, 640 * 480);
  EXPECT_EQ(r.counts.finite, CountFinite(*cloud_a_));
  EXPECT_LE(r.counts.voxels, r.counts.in_workspace);
  EXPECT_LE(r.counts.after_outliers, r.counts.voxels);
  EXPECT_GT(r.counts.plane_inliers, r.counts.after_outliers / 2);
  const PerceptionTimings& t = r.timings;
  const double steps = t.filter_transform_crop_ms + t.voxel_ms + t.outliers_ms + t.plane_ms +
                       t.clustering_ms + t.estimation_ms + t.octree_ms;
  EXPECT_GT(steps, 0.0);
  EXPECT_LE(steps, t.total_ms + 1e-6);
}

TEST_F(TabletopTest, LabelsMatchTheObjects) {
  PerceptionOptions options;
  options.keep_labels = true;
  const PerceptionResult r = Perceive(*cloud_a_, ViewA(), options);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.labels.size(), cloud_a_->points.size());
  std::vector<int> per_object(r.objects.size(), 0);
  int plane = 0;
  for (size_t i = 0; i < r.labels.size(); ++i) {
    const int l = r.labels[i];
    if (!cloud_a_->points[i].allFinite()) {
      EXPECT_EQ(l, PerceptionResult::kLabelDiscarded);
    }
    if (l >= 0) ++per_object.at(l);
    if (l == PerceptionResult::kLabelPlane) ++plane;
  }
  // Every object's estimate was made from exactly its labelled (full-resolution) points.
  for (size_t k = 0; k < r.objects.size(); ++k) EXPECT_EQ(per_object[k], r.objects[k].num_points);
  EXPECT_GT(plane, r.counts.finite / 2);
  EXPECT_TRUE(Perceive(*cloud_a_, ViewA()).labels.empty());  // only when asked for
}

// A floor below the table: the crop box keeps the pipeline on the table; without it the
// larger floor would win RANSAC and the table top would be "on" it.
TEST(PerceiveCropTest, CropBoxRemovesTheFloor) {
  const TabletopScene scene = MakeTabletopScene(0.0, /*floor=*/true);
  const Eigen::Isometry3d X_WC = LookAt(Eigen::Vector3d(1.6, 0.2, 1.5), kTableCenter);
  const PointCloud cloud = Render(scene, X_WC);
  PerceptionOptions options;
  options.target_hint_W = scene.object("cylinder").center_W;
  options.crop_min_W = Eigen::Vector3d(-0.8, -0.6, 0.5);
  options.crop_max_W = Eigen::Vector3d(0.8, 0.6, 1.2);
  const PerceptionResult r = Perceive(cloud, X_WC, options);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.support.height_m, 0.6, 0.01);
  EXPECT_LT(r.counts.in_workspace, r.counts.finite);
  ExpectMatches(r.target_object(), scene.object("cylinder"), 0.10, 0.01);
}

// ---- Bad clouds: each its own status, never a crash -------------------------------------

PointCloud RandomCloud(int n, std::uint32_t seed, const Eigen::Vector3f& lo,
                       const Eigen::Vector3f& hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Eigen::Vector3f> points(n);
  for (Eigen::Vector3f& p : points) {
    p = lo + (hi - lo).cwiseProduct(Eigen::Vector3f(u(rng), u(rng), u(rng)));
  }
  return PointCloud::Unorganized(std::move(points));
}

TEST(BadCloudTest, Empty) {
  const PerceptionResult r = Perceive(PointCloud{}, Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, PerceptionStatus::kEmptyCloud) << r.message;
  EXPECT_FALSE(r.message.empty());
}

TEST(BadCloudTest, AllNaN) {
  PointCloud cloud;
  cloud.width = 640;
  cloud.height = 480;
  cloud.points.assign(640 * 480, Eigen::Vector3f::Constant(std::nanf("")));
  cloud.points[7] = Eigen::Vector3f(1, std::numeric_limits<float>::infinity(), 1);
  const PerceptionResult r = Perceive(cloud, Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, PerceptionStatus::kAllInvalid) << r.message;
}

TEST(BadCloudTest, FewerPointsThanTheMinimum) {
  const PerceptionResult r =
      Perceive(RandomCloud(50, 1, Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones()),
               Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, PerceptionStatus::kTooFewPoints) << r.message;
  // Enough points, but too few of them in the workspace crop box.
  PerceptionOptions options;
  options.crop_min_W = Eigen::Vector3d(5, 5, 5);
  options.crop_max_W = Eigen::Vector3d(6, 6, 6);
  const PerceptionResult r2 =
      Perceive(RandomCloud(5000, 2, Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones()),
               Eigen::Isometry3d::Identity(), options);
  EXPECT_EQ(r2.status, PerceptionStatus::kTooFewPoints) << r2.message;
}

// Synthetic scenes of sampled surfaces, in the world; the sensor 1.5 m above the origin.
class SurfaceScene {
 public:
  // The rectangle centre ± u/2 ± v/2, a point every `step`.
  void Rect(const Eigen::Vector3d& center, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double step = 0.005) {
    const int nu = static_cast<int>(u.norm() / step), nv = static_cast<int>(v.norm() / step);
    for (int i = 0; i <= nu; ++i) {
      for (int j = 0; j <= nv; ++j) {
        const Eigen::Vector3d p = center + (i / double(nu) - 0.5) * u + (j / double(nv) - 0.5) * v;
        points_W_.push_back(p.cast<float>());
      }
    }
  }
  // A box's top and four sides between heights z0 and z1, centred at (x, y), edge `a`.
  void Box(double x, double y, double a, double z0, double z1) {
    const double h = z1 - z0, zc = 0.5 * (z0 + z1);
    Rect({x, y, z1}, {a, 0, 0}, {0, a, 0});
    Rect({x - a / 2, y, zc}, {0, a, 0}, {0, 0, h});
    Rect({x + a / 2, y, zc}, {0, a, 0}, {0, 0, h});
    Rect({x, y - a / 2, zc}, {a, 0, 0}, {0, 0, h});
    Rect({x, y + a / 2, zc}, {a, 0, 0}, {0, 0, h});
  }
  void Table() { Rect({0.8, 0.0, 0.7}, {1.0, 0, 0}, {0, 1.0, 0}); }
  Eigen::Isometry3d X_WS() const { return Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.5)); }
  PointCloud Cloud() const {
    std::vector<Eigen::Vector3f> p_S;
    for (const Eigen::Vector3f& p : points_W_) p_S.push_back(p - Eigen::Vector3f(0, 0, 1.5f));
    return PointCloud::Unorganized(p_S);
  }

 private:
  std::vector<Eigen::Vector3f> points_W_;
};

// A plate 15 cm above a box's top (a shelf, a lamp) is an obstacle, not part of the box: it
// was merged into it (a 25 cm "box" of the plate's footprint) and vanished from the obstacles.
TEST(SurfaceSceneTest, SomethingWellAboveAnObjectIsAnObstacleNotPartOfIt) {
  SurfaceScene scene;
  scene.Table();
  scene.Box(0.8, 0.0, 0.10, 0.7, 0.8);
  scene.Rect({0.8, 0.0, 0.95}, {0.2, 0, 0}, {0, 0.2, 0});
  const PerceptionResult r = Perceive(scene.Cloud(), scene.X_WS(), WithHint({0.8, 0.0, 0.75}));
  ASSERT_EQ(r.status, PerceptionStatus::kSuccess) << r.message;
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_NEAR(r.target_object().dims_m.z(), 0.10, 0.01) << r.target_object().dims_m.transpose();
  EXPECT_NEAR(r.target_object().dims_m.x(), 0.10, 0.01) << r.target_object().dims_m.transpose();
  ASSERT_TRUE(r.obstacles != nullptr);
  int plate_cells = 0;  // occupied cells at the plate's height (it covers ~400 of 1 cm²)
  for (auto it = r.obstacles->begin_leafs(); it != r.obstacles->end_leafs(); ++it) {
    plate_cells += r.obstacles->isNodeOccupied(*it) && std::abs(it.getZ() - 0.95) < 0.02 ? 1 : 0;
  }
  EXPECT_GT(plate_cells, 300) << "the plate is no obstacle";
}

// A pan standing near the table's edge with its handle reaching 14 cm beyond it, 6 cm above
// the table: the handle is part of the object, not an obstacle (it was cut off at the edge of
// the plane's extent and left an obstacle where the hand would take the handle). Something
// beyond the edge that touches no object (a chair's back) stays an obstacle; with
// overhang_m = 0 the object ends at the edge.
TEST(SurfaceSceneTest, AnObjectReachingOverTheTablesEdgeIsWhole) {
  SurfaceScene scene;
  scene.Table();                                                 // x in [0.3, 1.3]
  scene.Box(1.22, 0.0, 0.12, 0.7, 0.78);                          // the pan: x in [1.16, 1.28]
  scene.Rect({1.36, 0.0, 0.76}, {0.16, 0, 0}, {0, 0.03, 0});      // its handle: x to 1.44
  scene.Rect({1.40, 0.35, 0.85}, {0.02, 0, 0}, {0, 0.3, 0}, 0.004);  // apart, beyond the edge
  auto cells = [](const PerceptionResult& r, double x0, double x1, double y0, double y1) {
    int n = 0;
    for (auto it = r.obstacles->begin_leafs(); it != r.obstacles->end_leafs(); ++it) {
      n += r.obstacles->isNodeOccupied(*it) && it.getX() > x0 && it.getX() < x1 && it.getY() > y0 && it.getY() < y1;
    }
    return n;
  };
  const PerceptionResult r = Perceive(scene.Cloud(), scene.X_WS(), WithHint({1.22, 0.0, 0.75}));
  ASSERT_EQ(r.status, PerceptionStatus::kSuccess) << r.message;
  const ObjectEstimate& pan = r.target_object();
  EXPECT_NEAR(pan.dims_m.x(), 0.28, 0.015) << pan.dims_m.transpose();
  EXPECT_NEAR(pan.dims_m.y(), 0.12, 0.015) << pan.dims_m.transpose();
  ASSERT_TRUE(r.obstacles != nullptr);
  EXPECT_EQ(cells(r, 1.31, 1.45, -0.03, 0.03), 0) << "the handle beyond the edge is an obstacle";
  EXPECT_GT(cells(r, 1.38, 1.42, 0.2, 0.5), 20) << "what stands apart beyond the edge is no obstacle";
  PerceptionOptions clipped = WithHint({1.22, 0.0, 0.75});
  clipped.overhang_m = 0.0;
  const PerceptionResult c = Perceive(scene.Cloud(), scene.X_WS(), clipped);
  ASSERT_EQ(c.status, PerceptionStatus::kSuccess) << c.message;
  EXPECT_LT(c.target_object().dims_m.x(), 0.16) << c.target_object().dims_m.transpose();
  EXPECT_GT(cells(c, 1.31, 1.45, -0.03, 0.03), 20);
}

// A hint at an object whose foot the view hides (it floats, to the pipeline) is answered
// target_not_found naming that, not with the next object standing nearby.
TEST(SurfaceSceneTest, HintAtAnObjectWithAHiddenFootIsNotTakenForAnother) {
  SurfaceScene scene;
  scene.Table();
  scene.Box(0.65, 0.0, 0.10, 0.7, 0.8);   // in front, whole
  scene.Box(0.80, 0.0, 0.10, 0.83, 1.0);  // behind, its lowest 13 cm hidden
  const PerceptionResult r = Perceive(scene.Cloud(), scene.X_WS(), WithHint({0.80, 0.0, 0.95}));
  EXPECT_EQ(r.status, PerceptionStatus::kTargetNotFound) << r.message;
  EXPECT_EQ(r.target, -1);
  EXPECT_NE(r.message.find("does not stand on the plane"), std::string::npos) << r.message;
  // The front box is still found by a hint at it.
  const PerceptionResult front = Perceive(scene.Cloud(), scene.X_WS(), WithHint({0.65, 0.0, 0.75}));
  ASSERT_EQ(front.status, PerceptionStatus::kSuccess) << front.message;
  EXPECT_NEAR(front.target_object().center_W.x(), 0.65, 0.01);
}

// With the world's up given, a wall bigger than the table is not taken for the support.
TEST(SurfaceSceneTest, PlaneAxisKeepsAWallFromBeingTheTable) {
  SurfaceScene scene;
  scene.Table();
  scene.Box(0.8, 0.0, 0.10, 0.7, 0.9);
  scene.Rect({1.4, 0.0, 1.0}, {0, 3.0, 0}, {0, 0, 2.0});
  PerceptionOptions options = WithHint({0.8, 0.0, 0.8});
  options.plane_axis_W = Eigen::Vector3d::UnitZ();
  const PerceptionResult r = Perceive(scene.Cloud(), scene.X_WS(), options);
  ASSERT_EQ(r.status, PerceptionStatus::kSuccess) << r.message;
  EXPECT_NEAR(r.support.height_m, 0.7, 0.005);
  EXPECT_NEAR(r.target_object().dims_m.z(), 0.20, 0.015);
}

// Points along a line span no plane: said so, without a RANSAC sample (PCL wrote a line on
// stderr for each degenerate one, ~700 here).
TEST(BadCloudTest, PointsAlongALine) {
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 2000; ++i) line.emplace_back(0.001f * i, 0.0005f * i, 1.0f);
  const PerceptionResult r = Perceive(PointCloud::Unorganized(line), Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, PerceptionStatus::kNoPlane) << r.message;
  EXPECT_NE(r.message.find("along one line"), std::string::npos) << r.message;
}

TEST(BadCloudTest, AllPointsIdentical) {
  const PointCloud cloud = PointCloud::Unorganized(
      std::vector<Eigen::Vector3f>(5000, Eigen::Vector3f(0.1f, -0.2f, 1.3f)));
  const PerceptionResult r = Perceive(cloud, Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, PerceptionStatus::kAllPointsIdentical) << r.message;
}

TEST(BadCloudTest, NoPlane) {
  // Uniform in a 1 m cube: no plane holds 10 % of the points within 1 cm.
  const PerceptionResult r =
      Perceive(RandomCloud(30000, 3, Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones()),
               Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, PerceptionStatus::kNoPlane) << r.message;
  EXPECT_FALSE(r.support.found);
}

TEST(BadCloudTest, NothingOnThePlane) {
  // The bare table.
  models::ModelBuilder builder;
  models::AddUrdf(models::ModelPath("table"), {}, &builder);
  TabletopScene scene;
  scene.model = std::move(builder).Build();
  const PerceptionResult r = Perceive(Render(scene, ViewA()), ViewA());
  EXPECT_EQ(r.status, PerceptionStatus::kNothingOnPlane) << r.message;
  EXPECT_TRUE(r.support.found);
  EXPECT_NEAR(r.support.height_m, 0.6, 0.01);
  EXPECT_TRUE(r.objects.empty());
}

TEST(BadCloudTest, MorePointsThanTheMaximum) {
  PerceptionOptions options;
  options.max_points = 1000;
  const PerceptionResult r =
      Perceive(RandomCloud(1001, 4, Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones()),
               Eigen::Isometry3d::Identity(), options);
  EXPECT_EQ(r.status, PerceptionStatus::kTooManyPoints) << r.message;
}

TEST(BadCloudTest, EachCaseHasItsOwnStatus) {
  // The statuses above are distinct values with distinct names.
  const std::vector<PerceptionStatus> all = {
      PerceptionStatus::kSuccess,        PerceptionStatus::kEmptyCloud,
      PerceptionStatus::kTooManyPoints,  PerceptionStatus::kAllInvalid,
      PerceptionStatus::kTooFewPoints,   PerceptionStatus::kAllPointsIdentical,
      PerceptionStatus::kNoPlane,        PerceptionStatus::kNothingOnPlane,
      PerceptionStatus::kTargetNotFound, PerceptionStatus::kCancelled};
  for (size_t i = 0; i < all.size(); ++i) {
    for (size_t j = i + 1; j < all.size(); ++j) {
      EXPECT_STRNE(ToString(all[i]), ToString(all[j]));
    }
  }
}

TEST(BadInputTest, InconsistentLayoutOrOptionsThrow) {
  PointCloud cloud = PointCloud::Unorganized({Eigen::Vector3f::Zero()});
  cloud.width = 2;  // 2 × 1 but one point
  EXPECT_THROW(Perceive(cloud, Eigen::Isometry3d::Identity()), InputError);
  PerceptionOptions bad;
  bad.voxel_size_m = -0.01;
  EXPECT_THROW(Perceive(PointCloud{}, Eigen::Isometry3d::Identity(), bad), InputError);
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("voxel_size_m"), std::string::npos) << why;
  Eigen::Isometry3d nan_pose = Eigen::Isometry3d::Identity();
  nan_pose(0, 3) = std::nan("");
  EXPECT_THROW(Perceive(PointCloud{}, nan_pose), InputError);
  EXPECT_TRUE(PerceptionOptions{}.IsValid(&why)) << why;
  // Options that would make the estimate throw, PCL's RANSAC count overflow, or the octree
  // drop points silently: refused, naming them.
  auto refused = [](PerceptionOptions o, const std::string& named) {
    std::string why;
    EXPECT_FALSE(o.IsValid(&why)) << named;
    EXPECT_NE(why.find(named), std::string::npos) << why;
  };
  PerceptionOptions o;
  o.cluster_min_voxels = 3;  // an object's shape needs 4 points
  refused(o, "cluster_min_voxels must be ≥ 4");
  o = PerceptionOptions{};
  o.plane_max_iterations = 2000000000;
  refused(o, "plane_max_iterations must be in [1, 1000000]");
  o = PerceptionOptions{};
  o.estimate.circle_ransac_iterations = 2000000000;
  refused(o, "circle_ransac_iterations must be in [1, 1000000]");
  o = PerceptionOptions{};
  o.octree_resolution_m = 1e-5;  // ±0.33 m of keys, inside the crop box
  refused(o, "octree_resolution_m 1e-05 reaches");
}

}  // namespace
}  // namespace fg::perception
