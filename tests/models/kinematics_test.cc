// Forward kinematics known answers, mimic couplings, the floating base, and the geometric and
// centre-of-mass Jacobians against central differences.

#include "fg/models/kinematics.h"

#include <gtest/gtest.h>

#include <random>

#include "fg/models/error.h"
#include "test_util.h"

namespace fg::models {
namespace {

Eigen::Isometry3d Translation(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << x, y, z;
  return X;
}

// world ─rz─ link1 (1 m) ─rz─ link2 (0.5 m) ─prismatic x─ slider ─mimic of joint1─ follower
KinematicModel PlanarArm() {
  ModelBuilder builder;
  Body link1;
  link1.name = "link1";
  link1.parent = 0;
  link1.joint_name = "joint1";
  link1.joint_type = JointType::kRevolute;
  link1.mass = 2.0;
  link1.com_B = Eigen::Vector3d(0.5, 0, 0);
  Dof d1;
  d1.lower = -3;
  d1.upper = 3;
  const int b1 = builder.AddBody(link1, d1);
  Body link2 = link1;
  link2.name = "link2";
  link2.parent = b1;
  link2.joint_name = "joint2";
  link2.X_PJ = Translation(1.0, 0, 0);
  link2.mass = 1.0;
  link2.com_B = Eigen::Vector3d(0.25, 0, 0);
  const int b2 = builder.AddBody(link2, d1);
  Body slider;
  slider.name = "slider";
  slider.parent = b2;
  slider.joint_name = "slide";
  slider.joint_type = JointType::kPrismatic;
  slider.axis_J = Eigen::Vector3d::UnitX();
  slider.X_PJ = Translation(0.5, 0, 0);
  slider.mass = 0.5;
  Dof ds;
  ds.lower = 0;
  ds.upper = 0.2;
  const int b3 = builder.AddBody(slider, ds);
  Body follower;
  follower.name = "follower";
  follower.parent = b3;
  follower.joint_name = "follow";
  follower.joint_type = JointType::kRevolute;
  follower.axis_J = Eigen::Vector3d(0, 1, 1);  // not a principal axis
  follower.dof = ModelBuilder::kDeferredDof;
  follower.mass = 0.3;
  follower.com_B = Eigen::Vector3d(0.1, 0.05, 0);
  const int b4 = builder.AddBody(follower);
  builder.BindMimic(b4, builder.FindDof("joint1"), -0.5, 0.1);
  return std::move(builder).Build();
}

TEST(KinematicsTest, PlanarArmKnownAnswer) {
  const KinematicModel model = PlanarArm();
  ASSERT_EQ(model.num_dofs(), 3);
  EXPECT_EQ(model.num_mimic_joints(), 1);
  EXPECT_DOUBLE_EQ(model.total_mass(), 3.8);
  KinematicState state(model);
  state.Update(Eigen::Vector3d(M_PI / 2, -M_PI / 2, 0.1));
  // link2 origin at (0, 1, 0); slider at link2 + 0.5 along link2's x = world x, plus 0.1.
  EXPECT_TRUE(state.X_WB(model.BodyIndex("link2")).translation().isApprox(Eigen::Vector3d(0, 1, 0),
                                                                           1e-12));
  EXPECT_TRUE(state.X_WB(model.BodyIndex("slider"))
                  .translation()
                  .isApprox(Eigen::Vector3d(0.6, 1, 0), 1e-12));
  // The follower rotates by −0.5 · π/2 + 0.1 about (0, 1, 1)/√2 relative to the slider.
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(-0.5 * M_PI / 2 + 0.1, Eigen::Vector3d(0, 1, 1).normalized())
          .toRotationMatrix();
  const Eigen::Matrix3d R_SF = state.X_WB(model.BodyIndex("slider")).linear().transpose() *
                               state.X_WB(model.BodyIndex("follower")).linear();
  EXPECT_TRUE(R_SF.isApprox(expected, 1e-12));
}

TEST(KinematicsTest, FloatingBaseIsTranslationThenYawPitchRoll) {
  ModelBuilder builder;
  const int last = builder.AddFloatingBase(0, "");
  Body root;
  root.name = "root";
  root.parent = last;
  builder.AddBody(root);
  const KinematicModel model = std::move(builder).Build();
  ASSERT_EQ(model.num_dofs(), 6);
  KinematicState state(model);
  Eigen::VectorXd q(6);
  q << 0.1, -0.2, 0.3, 0.4, -0.5, 0.6;
  state.Update(q);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Isometry3d& X = state.X_WB(model.BodyIndex("root"));
  EXPECT_TRUE(X.linear().isApprox(R, 1e-12));
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0.1, -0.2, 0.3), 1e-12));
  EXPECT_FALSE(model.dof(3).limited);
}

TEST(KinematicsTest, FrameJacobianMatchesFiniteDifferences) {
  const KinematicModel model = PlanarArm();
  const int tip = model.BodyIndex("follower");
  const Eigen::Vector3d p_B(0.2, -0.1, 0.3);
  std::mt19937 rng(fg::testing::TestSeed());
  for (int trial = 0; trial < fg::testing::TestCount(20); ++trial) {
    const Eigen::VectorXd q = fg::testing::RandomConfiguration(model, &rng);
    KinematicState state(model);
    state.Update(q);
    Eigen::MatrixXd J(6, model.num_dofs());
    state.FrameJacobian(tip, state.X_WB(tip) * p_B, J);
    const double h = 1e-6;
    Eigen::MatrixXd Jn(6, model.num_dofs());
    for (int j = 0; j < model.num_dofs(); ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      KinematicState sp(model), sm(model);
      sp.Update(qp);
      sm.Update(qm);
      Jn.col(j).head<3>() = (sp.X_WB(tip) * p_B - sm.X_WB(tip) * p_B) / (2 * h);
      const Eigen::AngleAxisd w(sp.X_WB(tip).linear() * sm.X_WB(tip).linear().transpose());
      Jn.col(j).tail<3>() = w.angle() * w.axis() / (2 * h);
    }
    ASSERT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-7) << "analytic\n" << J << "\nnumerical\n" << Jn;
  }
}

TEST(KinematicsTest, CenterOfMassAndItsJacobian) {
  const KinematicModel model = PlanarArm();
  KinematicState state(model);
  state.Update(Eigen::Vector3d::Zero());
  // At q = 0 everything lies on the x axis except the follower's COM offset in y (rotated by
  // the mimic offset 0.1 about (0,1,1)/√2).
  Eigen::Vector3d expected = 2.0 * Eigen::Vector3d(0.5, 0, 0) + 1.0 * Eigen::Vector3d(1.25, 0, 0) +
                             0.5 * Eigen::Vector3d(1.5, 0, 0);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.1, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  expected += 0.3 * (Eigen::Vector3d(1.5, 0, 0) + R * Eigen::Vector3d(0.1, 0.05, 0));
  EXPECT_TRUE(state.com_W().isApprox(expected / 3.8, 1e-12));

  std::mt19937 rng(fg::testing::TestSeed());
  for (int trial = 0; trial < fg::testing::TestCount(20); ++trial) {
    const Eigen::VectorXd q = fg::testing::RandomConfiguration(model, &rng);
    state.Update(q);
    Eigen::MatrixXd J(3, model.num_dofs());
    state.CenterOfMassJacobian(J);
    const Eigen::MatrixXd Jn = fg::testing::NumericalJacobian(
        [&](const Eigen::VectorXd& qq) {
          KinematicState s(model);
          s.Update(qq);
          return Eigen::VectorXd(s.com_W());
        },
        q, 1e-6);
    ASSERT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-8) << J << "\n\n" << Jn;
  }
}

TEST(KinematicsTest, RejectsBadConfigurations) {
  const KinematicModel model = PlanarArm();
  KinematicState state(model);
  EXPECT_THROW(state.Update(Eigen::Vector2d::Zero()), InputError);
  EXPECT_THROW(state.Update(Eigen::Vector3d(0, std::nan(""), 0)), InputError);
  EXPECT_THROW(state.Update(Eigen::Vector3d(0, INFINITY, 0)), InputError);
}

TEST(KinematicsTest, BuilderRejectsBadBodies) {
  ModelBuilder builder;
  Body b;
  b.name = "a";
  b.parent = 0;
  builder.AddBody(b);
  EXPECT_THROW(builder.AddBody(b), InputError);  // duplicate
  b.name = "orphan";
  b.parent = 42;
  EXPECT_THROW(builder.AddBody(b), InputError);
  b.name = "heavy";
  b.parent = 0;
  b.mass = -1.0;
  EXPECT_THROW(builder.AddBody(b), InputError);
  b.mass = 0.0;
  b.name = "deferred";
  b.joint_type = JointType::kRevolute;
  b.dof = ModelBuilder::kDeferredDof;
  builder.AddBody(b);
  EXPECT_THROW(builder.Build(), InputError);  // mimic never bound
}

TEST(KinematicsTest, WithFixedJointPoseMovesOnlyThatBody) {
  ModelBuilder builder;
  Body table;
  table.name = "table";
  table.parent = 0;
  builder.AddBody(table);
  const KinematicModel model = std::move(builder).Build();
  const KinematicModel moved = model.WithFixedJointPose("table", Translation(1, 2, 3));
  KinematicState state(moved);
  state.Update(Eigen::VectorXd::Zero(0));
  EXPECT_TRUE(state.X_WB(1).translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(model.body(1).X_PJ.translation().isZero());
  EXPECT_THROW(PlanarArm().WithFixedJointPose("link1", Translation(0, 0, 0)), InputError);
}

}  // namespace
}  // namespace fg::models
