// The real Kinect scene shared/data/milk_cartoon_all_small_clorox.pcd (640 × 480, organized,
// XYZRGBA, binary_compressed, sensor frame: z forward, y down). It shows a carpeted floor — the
// support plane — with, about 0.7 m in front of the sensor, a detergent bottle (left), a milk
// carton (middle) and a bleach bottle with a handle (right); farther back the wheels of an
// office chair, and a bottle cut off by the image's lower left corner. The sensor pose is not
// known, so the scene is perceived in the sensor frame. Asserted: what the picture defends.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include "fg/perception/perceive.h"
#include "fg/perception/signature.h"

namespace fg::perception {
namespace {

const std::string kScene = std::string(FG_SHARED_DATA_DIR) + "/milk_cartoon_all_small_clorox.pcd";

class KinectSceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { cloud_ = new PointCloud(LoadPcd(kScene)); }
  static void TearDownTestSuite() { delete cloud_; }
  static PointCloud* cloud_;
};
PointCloud* KinectSceneTest::cloud_ = nullptr;

// The objects whose centre is within `range` of the sensor, nearest-first by x (left to right).
std::vector<const ObjectEstimate*> Near(const PerceptionResult& r, double range) {
  std::vector<const ObjectEstimate*> near;
  for (const ObjectEstimate& o : r.objects) {
    if (o.center_W.norm() < range) near.push_back(&o);
  }
  std::sort(near.begin(), near.end(),
            [](const auto* a, const auto* b) { return a->center_W.x() < b->center_W.x(); });
  return near;
}

TEST_F(KinectSceneTest, FindsTheFloorUnderTheObjects) {
  const PerceptionResult r = Perceive(*cloud_, Eigen::Isometry3d::Identity());
  ASSERT_EQ(r.status, PerceptionStatus::kSuccess) << r.message;
  const SupportPlane& s = r.support;
  ASSERT_TRUE(s.found);
  // Its normal points up in the image (−y of the optical frame), tilted toward the sensor:
  // the sensor looks down at it.
  EXPECT_LT(s.plane.normal_W.y(), -0.7) << s.plane.normal_W.transpose();
  EXPECT_LT(s.plane.normal_W.z(), -0.3) << s.plane.normal_W.transpose();
  // The sensor is held at table-top height above it, not at a wall's distance.
  EXPECT_GT(s.sensor_height_m, 0.3);
  EXPECT_LT(s.sensor_height_m, 0.8);
  // The floor fills most of the picture.
  EXPECT_GT(r.counts.plane_inliers, r.counts.after_outliers / 2);
  EXPECT_GT(s.extent_m.x(), 1.0);
}

TEST_F(KinectSceneTest, SeparatesTheThreeObjectsInFront) {
  const PerceptionResult r = Perceive(*cloud_, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.ok()) << r.message;
  const std::vector<const ObjectEstimate*> near = Near(r, 1.0);
  ASSERT_EQ(near.size(), 3u) << r.message;  // detergent, milk carton, bleach (left to right)
  for (size_t i = 0; i < near.size(); ++i) {
    const ObjectEstimate& o = *near[i];
    SCOPED_TRACE(i);
    // Bottles and a carton of about 2 l: 20–30 cm tall, 3–16 cm across as seen.
    EXPECT_GT(o.box.size_m.z(), 0.18);
    EXPECT_LT(o.box.size_m.z(), 0.30);
    EXPECT_GT(o.box.size_m.y(), 0.03);
    EXPECT_LT(o.box.size_m.x(), 0.16);
    EXPECT_GT(o.num_points, 5000);
    for (size_t j = i + 1; j < near.size(); ++j) {
      EXPECT_GT((o.center_W - near[j]->center_W).norm(), 0.15);  // apart, not one blob
    }
  }
  // Left to right in the image (x of the optical frame grows to the right).
  EXPECT_LT(near[0]->center_W.x(), -0.1);
  EXPECT_GT(near[2]->center_W.x(), 0.1);
  // The detergent bottle is the shortest of the three, as in the picture.
  EXPECT_LT(near[0]->box.size_m.z(), near[1]->box.size_m.z());
  EXPECT_LT(near[0]->box.size_m.z(), near[2]->box.size_m.z());
  // The carton is a box.
  EXPECT_EQ(near[1]->primitive.type, PrimitiveType::kBox);
}

TEST_F(KinectSceneTest, EveryObjectIsOfTabletopSize) {
  const PerceptionResult r = Perceive(*cloud_, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GE(r.objects.size(), 3u);
  for (const ObjectEstimate& o : r.objects) {
    EXPECT_LT(o.box.size_m.maxCoeff(), 0.65) << o.signature;
    EXPECT_GT(o.box.size_m.z(), 0.012) << o.signature;
    EXPECT_FALSE(o.signature.empty());
  }
}

TEST_F(KinectSceneTest, HintPicksEachObject) {
  const PerceptionResult all = Perceive(*cloud_, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(all.ok()) << all.message;
  for (const ObjectEstimate* o : Near(all, 1.0)) {
    PerceptionOptions options;
    options.target_hint_W = o->center_W;
    const PerceptionResult r = Perceive(*cloud_, Eigen::Isometry3d::Identity(), options);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT((r.target_object().center_W - o->center_W).norm(), 1e-9);
    EXPECT_EQ(r.target_object().signature, o->signature);
  }
}

// With a sensor pose that levels the floor at z = 0, the same scene gives a table height of 0
// and a vertical normal, and the same objects.
TEST_F(KinectSceneTest, SensorPoseMovesTheSceneIntoTheWorld) {
  const PerceptionResult in_sensor = Perceive(*cloud_, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(in_sensor.ok()) << in_sensor.message;
  const Eigen::Vector3d n_S = in_sensor.support.plane.normal_W;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.linear() =
      Eigen::Quaterniond::FromTwoVectors(n_S, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WS.translation() = Eigen::Vector3d(0.2, -0.1, in_sensor.support.sensor_height_m);
  const PerceptionResult in_world = Perceive(*cloud_, X_WS);
  ASSERT_TRUE(in_world.ok()) << in_world.message;
  EXPECT_NEAR(in_world.support.height_m, 0.0, 0.01);
  EXPECT_GT(in_world.support.plane.normal_W.z(), 0.999);
  // (The voxels are aligned with the world's axes, so small far objects may split or join
  // differently; the three in front must be the same.)
  for (const ObjectEstimate* o : Near(in_sensor, 1.0)) {
    const Eigen::Vector3d expected = X_WS * o->center_W;
    double best = 1.0;
    const ObjectEstimate* match = nullptr;
    for (const ObjectEstimate& w : in_world.objects) {
      if ((w.center_W - expected).norm() < best) {
        best = (w.center_W - expected).norm();
        match = &w;
      }
    }
    ASSERT_NE(match, nullptr);
    EXPECT_LT(best, 0.01);
    EXPECT_NEAR(match->box.size_m.z(), o->box.size_m.z(), 0.01);
  }
}

// The sensor rolled by a fraction of a degree about its optical axis: each of the three objects
// in front is the same object by its signature in every view (signature.h rules 3 and 5),
// though the milk carton and the bleach bottle fit a cylinder about as well as a box, and some
// views take one, some the other. (Objects are matched by their points' centroid: the
// primitive's centre moves with the primitive chosen.)
TEST_F(KinectSceneTest, ASlightlyRolledSensorSeesTheSameObjects) {
  const PerceptionResult in_sensor = Perceive(*cloud_, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(in_sensor.ok()) << in_sensor.message;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.linear() = Eigen::Quaterniond::FromTwoVectors(in_sensor.support.plane.normal_W, Eigen::Vector3d::UnitZ())
                      .toRotationMatrix();
  X_WS.translation() = Eigen::Vector3d(0.0, 0.0, in_sensor.support.sensor_height_m);
  const PerceptionResult level = Perceive(*cloud_, X_WS);
  ASSERT_TRUE(level.ok()) << level.message;
  std::vector<const ObjectEstimate*> front;
  for (const ObjectEstimate* o : Near(in_sensor, 1.0)) {
    const Eigen::Vector3d expected = X_WS * o->centroid_W;
    for (const ObjectEstimate& w : level.objects) {
      if ((w.centroid_W - expected).norm() < 0.02) front.push_back(&w);
    }
  }
  ASSERT_EQ(front.size(), 3u);
  int views = 0, other_primitive = 0;
  for (const double degrees : {-0.7, -0.5, -0.35, -0.2, 0.2, 0.35, 0.5, 0.7}) {
    const Eigen::Isometry3d X_WR = X_WS * Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitZ());
    const PerceptionResult rolled = Perceive(*cloud_, X_WR);
    ASSERT_TRUE(rolled.ok()) << rolled.message;
    for (const ObjectEstimate* o : front) {
      const ObjectEstimate* match = nullptr;
      double best = 0.03;
      for (const ObjectEstimate& w : rolled.objects) {
        if ((w.centroid_W - o->centroid_W).norm() < best) {
          best = (w.centroid_W - o->centroid_W).norm();
          match = &w;
        }
      }
      ASSERT_NE(match, nullptr) << "rolled " << degrees << "°: no object near " << o->signature;
      ++views;
      other_primitive += match->primitive.type != o->primitive.type;
      EXPECT_TRUE(SignaturesMatch(*o, *match))
          << "rolled " << degrees << "°: " << o->signature << (o->alternative ? " (alternative)" : "") << " vs "
          << match->signature << (match->alternative ? " (alternative)" : "");
    }
  }
  std::cout << views << " views of the three objects, " << other_primitive << " of another primitive than level\n";
  EXPECT_GT(other_primitive, 0) << "no view chose another primitive: the test no longer shows rule 5";
}

}  // namespace
}  // namespace fg::perception
