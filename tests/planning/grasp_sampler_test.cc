// Grasp sampling (II-A) on the basket's handle with the humanoid's hand: valid grasps touch
// with the palm and fingers, lie on the handle, are reproducible for a seed whatever the
// thread count, and the rejections are counted by reason.

#include "fg/planning/grasp_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "fg/models/urdf_loader.h"

namespace fg::planning {
namespace {

GraspSamplerOptions HandleOptions(int n) {
  GraspSamplerOptions o;
  o.num_samples = n;
  o.sample_bodies = {"handle_top", "handle_left", "handle_right"};
  return o;
}

TEST(GraspSamplerTest, SamplesValidGraspsOnTheHandle) {
  const GraspSamplingResult r =
      SampleGrasps(HumanoidRightHand(), models::ModelPath("basket"), HandleOptions(100));
  ASSERT_EQ(r.samples.size(), 100u);
  int closure = 0;
  for (const GraspSample& s : r.samples) {
    ASSERT_GE(s.contacts.size(), 2u);
    bool palm = false;
    for (const auto& b : s.contact_bodies) palm |= b == "r_hand";
    EXPECT_TRUE(palm) << "a grasp without palm contact";
    for (const GraspContact& c : s.contacts) {
      EXPECT_NEAR(c.n_O.norm(), 1.0, 1e-9);
      EXPECT_LE(c.penetration_m, 0.002 + 1e-9);
    }
    // The palm is near the handle (within a hand's reach of a bar).
    EXPECT_LT((s.X_OP.translation() - Eigen::Vector3d(0, 0, 0.25)).norm(), 0.3);
    closure += s.quality.force_closure();
  }
  int rejected = 0;
  for (const auto& [reason, count] : r.rejected) {
    std::cout << "  rejected: " << reason << " × " << count << "\n";
    rejected += count;
  }
  std::cout << r.samples.size() << " valid of " << r.attempts << " attempts, " << closure
            << " force closure, " << r.time_ms << " ms\n";
  EXPECT_EQ(rejected + static_cast<int>(r.samples.size()), r.attempts);
  EXPECT_GT(closure, 0) << "no force-closure grasp among 100 samples";
}

TEST(GraspSamplerTest, ReproducibleForASeedWhateverTheThreads) {
  GraspSamplerOptions one = HandleOptions(40);
  one.threads = 1;
  GraspSamplerOptions two = one;
  two.threads = 2;
  const auto a = SampleGrasps(HumanoidRightHand(), models::ModelPath("basket"), one);
  const auto b = SampleGrasps(HumanoidRightHand(), models::ModelPath("basket"), two);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_EQ(a.rejected, b.rejected);
  for (size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_EQ(a.samples[i].attempt, b.samples[i].attempt);
    EXPECT_TRUE(a.samples[i].X_OP.isApprox(b.samples[i].X_OP, 0.0));
    EXPECT_EQ(a.samples[i].quality.quality, b.samples[i].quality.quality);
  }
  GraspSamplerOptions other = one;
  other.seed = 2;
  const auto c = SampleGrasps(HumanoidRightHand(), models::ModelPath("basket"), other);
  EXPECT_FALSE(c.samples.front().X_OP.isApprox(a.samples.front().X_OP, 1e-9));
}

TEST(GraspSamplerTest, SamplesAVolumeEstimate) {
  // A cylinder as perception estimates a bottle: radius 3.5 cm, 20 cm tall, standing on z = 0.
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation().z() = 0.10;
  GraspSamplerOptions o;
  o.num_samples = 50;
  const GraspSamplingResult r =
      SampleGrasps(HumanoidRightHand(), {models::Shape::Cylinder(0.035, 0.20, X)}, "bottle", o);
  ASSERT_EQ(r.samples.size(), 50u);
  for (const GraspSample& s : r.samples) {
    // Every contact lies on the cylinder's surface.
    for (const GraspContact& c : s.contacts) {
      const double radial = c.p_OC.head<2>().norm();
      const bool side = std::abs(radial - 0.035) < 3e-3 && c.p_OC.z() > -1e-3 && c.p_OC.z() < 0.201;
      const bool cap = radial <= 0.0351 && (std::abs(c.p_OC.z()) < 3e-3 || std::abs(c.p_OC.z() - 0.2) < 3e-3);
      EXPECT_TRUE(side || cap) << c.p_OC.transpose();
    }
  }
  EXPECT_THROW(SampleGrasps(HumanoidRightHand(), {}, "nothing", o), InputError);
}

// The basket as the evaluator's parts: every body's shapes in the basket's root frame.
std::vector<GraspEvaluator::Part> BasketParts() {
  const models::KinematicModel m = models::LoadUrdf(models::ModelPath("basket"));
  models::KinematicState state(m);
  state.Update(Eigen::VectorXd::Zero(m.num_dofs()));
  std::vector<GraspEvaluator::Part> parts;
  for (int b = 1; b < m.num_bodies(); ++b) {
    GraspEvaluator::Part part{m.body(b).name, {}};
    for (models::Shape s : m.body(b).collision) {
      s.X_BS = state.X_WB(1).inverse() * state.X_WB(b) * s.X_BS;
      part.shapes.push_back(s);
    }
    parts.push_back(part);
  }
  return parts;
}

// The evaluator closes the hand as the sampler does: from a sampled grasp's own palm pose it
// finds that grasp again (force closure or not, the same contacts).
TEST(GraspSamplerTest, EvaluatorReproducesSampledGrasps) {
  const GraspSamplingResult r =
      SampleGrasps(HumanoidRightHand(), models::ModelPath("basket"), HandleOptions(300));
  const GraspEvaluator evaluator(HumanoidRightHand(), BasketParts());
  int agree = 0, closure = 0, closure_agree = 0;
  for (const GraspSample& s : r.samples) {
    GraspSample again;
    const std::string why = evaluator.Evaluate(s.X_OP, &again);
    const bool same = why.empty() && again.quality.force_closure() == s.quality.force_closure() &&
                      again.contacts.size() == s.contacts.size();
    agree += same;
    closure += s.quality.force_closure();
    closure_agree += s.quality.force_closure() && why.empty() && again.quality.force_closure();
  }
  std::cout << agree << " of " << r.samples.size() << " grasps found again; " << closure_agree << " of "
            << closure << " force-closure ones\n";
  EXPECT_GE(agree, 0.9 * static_cast<double>(r.samples.size()));
  EXPECT_GE(closure_agree, 0.8 * closure);
  // Far from the object there is nothing to grasp; a broken pose is an error.
  GraspSample none;
  Eigen::Isometry3d away = Eigen::Isometry3d::Identity();
  away.translation() = Eigen::Vector3d(0.0, 0.0, 2.0);
  EXPECT_FALSE(evaluator.Evaluate(away, &none).empty());
  Eigen::Isometry3d broken = Eigen::Isometry3d::Identity();
  broken.translation().x() = std::nan("");
  EXPECT_THROW(evaluator.Evaluate(broken, &none), InputError);
}

// Contacts closes the hand as Evaluate does, without scoring: the same answer, contacts, palm
// pose and finger angle for every pose, the quality left unset.
TEST(GraspSamplerTest, ContactsAreTheEvaluationsWithoutItsScore) {
  const GraspSamplingResult r =
      SampleGrasps(HumanoidRightHand(), models::ModelPath("basket"), HandleOptions(40));
  const GraspEvaluator evaluator(HumanoidRightHand(), BasketParts());
  std::vector<Eigen::Isometry3d> poses;
  for (const GraspSample& s : r.samples) {
    poses.push_back(s.X_OP);
    Eigen::Isometry3d back = s.X_OP;  // 3 cm back along the approach: moved forward to touch
    back.translation() -= 0.03 * s.X_OP.linear().col(2);
    poses.push_back(back);
  }
  Eigen::Isometry3d away = Eigen::Isometry3d::Identity();
  away.translation() = Eigen::Vector3d(0.0, 0.0, 2.0);
  poses.push_back(away);
  int grasps = 0;
  for (const Eigen::Isometry3d& X_OP : poses) {
    GraspSample scored, unscored;
    const std::string why = evaluator.Evaluate(X_OP, &scored);
    EXPECT_EQ(evaluator.Contacts(X_OP, &unscored), why);
    if (!why.empty()) continue;
    ++grasps;
    ASSERT_EQ(unscored.contacts.size(), scored.contacts.size());
    for (size_t i = 0; i < scored.contacts.size(); ++i) {
      EXPECT_EQ(unscored.contacts[i].p_OC, scored.contacts[i].p_OC);
      EXPECT_EQ(unscored.contacts[i].n_O, scored.contacts[i].n_O);
    }
    EXPECT_EQ(unscored.contact_bodies, scored.contact_bodies);
    EXPECT_TRUE(unscored.X_OP.isApprox(scored.X_OP, 0.0));
    EXPECT_EQ(unscored.finger, scored.finger);
    EXPECT_EQ(unscored.quality.num_wrenches, 0);
    EXPECT_FALSE(unscored.quality.force_closure());
  }
  EXPECT_GE(grasps, 40);
}

TEST(GraspSamplerTest, BadInputIsNamed) {
  GraspSamplerOptions o = HandleOptions(10);
  o.sample_bodies = {"no_such_bar"};
  try {
    SampleGrasps(HumanoidRightHand(), models::ModelPath("basket"), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_bar"), std::string::npos);
  }
  o = HandleOptions(10);
  o.contact_tolerance_m = -1.0;
  EXPECT_THROW(SampleGrasps(HumanoidRightHand(), models::ModelPath("basket"), o), InputError);
  EXPECT_THROW(SampleGrasps(HumanoidRightHand(), "/no/such/object.urdf", HandleOptions(10)), InputError);
}

TEST(GraspSamplerTest, CancelStopsEarly) {
  int calls = 0;
  const auto r = SampleGrasps(HumanoidRightHand(), models::ModelPath("basket"), HandleOptions(1000),
                              nullptr, [&] { return ++calls > 1; });
  EXPECT_TRUE(r.cancelled);
  EXPECT_LT(r.samples.size(), 1000u);
}

}  // namespace
}  // namespace fg::planning
