// Every task element's Jacobian — each type, absolute and relative, through the floating base
// and the mimic-coupled fingers of the humanoid — against central finite differences.

#include <gtest/gtest.h>

#include <random>

#include "fg/models/error.h"
#include "fg/models/task.h"
#include "fg/models/urdf_loader.h"
#include "test_util.h"

namespace fg::models {
namespace {

class TaskJacobianTest : public ::testing::Test {
 protected:
  void SetUp() override {
    UrdfOptions options;
    options.floating_base = true;
    ModelBuilder builder;
    AddUrdf(ModelPath("humanoid"), options, &builder);
    model_ = std::move(builder).Build();
  }

  int Body(const char* name) const { return model_.BodyIndex(name); }

  // Checks the element's analytic Jacobian against central differences on seeded random
  // configurations; prints both on failure.
  void Check(const TaskElement& element) {
    const TaskVector task(model_, {element});
    std::mt19937 rng(fg::testing::TestSeed());
    KinematicState state(model_);
    const int count = fg::testing::TestCount(20);
    double worst = 0.0;
    for (int trial = 0; trial < count; ++trial) {
      const Eigen::VectorXd q = fg::testing::RandomConfiguration(model_, &rng);
      state.Update(q);
      Eigen::VectorXd x(task.dim());
      Eigen::MatrixXd J;
      task.Evaluate(state, x, &J);
      auto f = [&](const Eigen::VectorXd& qq) {
        KinematicState s(model_);
        s.Update(qq);
        Eigen::VectorXd y(task.dim());
        task.Evaluate(s, y, nullptr);
        return y;
      };
      auto diff = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
        return task.Difference(a, b);
      };
      const Eigen::MatrixXd Jn = fg::testing::NumericalJacobian(f, q, 1e-6, diff);
      const double err = (J - Jn).cwiseAbs().maxCoeff();
      worst = std::max(worst, err);
      ASSERT_LT(err, 1e-6) << element.name << " (" << ToString(element.type) << ") trial "
                           << trial << "\nanalytic:\n" << J << "\nnumerical:\n" << Jn;
      // The element must depend on q at all, or the check proves nothing.
      ASSERT_GT(J.cwiseAbs().maxCoeff(), 1e-3) << element.name << " has a zero Jacobian";
    }
    RecordProperty("max_abs_error", std::to_string(worst));
  }

  KinematicModel model_;
};

TEST_F(TaskJacobianTest, PositionAbsolute) {
  Check(TaskElement::Position("r_palm", Body("r_palm")));
}

TEST_F(TaskJacobianTest, PositionOffsetPointAndMask) {
  Check(TaskElement::Position("r_hand_xz", Body("r_hand"), 0, Eigen::Vector3d(0.03, -0.02, 0.05),
                              {true, false, true}));
}

TEST_F(TaskJacobianTest, PositionRelativeToMovingBody) {
  Check(TaskElement::Position("r_palm_in_l_hand", Body("r_palm"), Body("l_hand")));
}

TEST_F(TaskJacobianTest, PositionThroughMimicJoints) {
  // The distal finger segments move only through <mimic> couplings of one DoF.
  Check(TaskElement::Position("r_thumb_tip_in_palm", Body("r_thumb_distal"), Body("r_palm"),
                              Eigen::Vector3d(0.0, 0.0, 0.03)));
  Check(TaskElement::Position("r_middle_tip", Body("r_middle_distal"), 0,
                              Eigen::Vector3d(0.0, 0.0, 0.03)));
}

TEST_F(TaskJacobianTest, AxisPolarAbsolute) {
  Check(TaskElement::AxisPolar("r_palm_axis", Body("r_palm"), Eigen::Vector3d(1.0, 0.3, -0.2)));
}

TEST_F(TaskJacobianTest, AxisPolarRelative) {
  Check(TaskElement::AxisPolar("r_palm_axis_in_head", Body("r_palm"), Eigen::Vector3d::UnitX(),
                               Body("head")));
}

TEST_F(TaskJacobianTest, OrientationAbsolute) {
  Check(TaskElement::Orientation("l_sole", Body("l_sole")));
}

TEST_F(TaskJacobianTest, OrientationRelative) {
  Check(TaskElement::Orientation("l_sole_in_r_sole", Body("l_sole"), Body("r_sole")));
  Check(TaskElement::Orientation("r_index_in_torso", Body("r_index_distal"), Body("torso")));
}

TEST_F(TaskJacobianTest, CenterOfMassAbsolute) {
  Check(TaskElement::CenterOfMass("com_xy", {true, true, false}));
}

TEST_F(TaskJacobianTest, CenterOfMassRelative) {
  Check(TaskElement::CenterOfMass("com_in_l_sole", {true, true, true}, Body("l_sole")));
}

TEST_F(TaskJacobianTest, GazeAtWorldPoint) {
  Check(TaskElement::Gaze("gaze", Body("camera"), 0, Eigen::Vector3d(0.6, -0.2, 0.8)));
}

TEST_F(TaskJacobianTest, GazeAtMovingBody) {
  Check(TaskElement::Gaze("gaze_hand", Body("camera"), Body("r_palm"),
                          Eigen::Vector3d(0.0, 0.0, 0.02)));
}

TEST_F(TaskJacobianTest, Joints) {
  Check(TaskElement::Joints("arm", {model_.DofIndex("r_shoulder_pitch"),
                                    model_.DofIndex("r_elbow_pitch"),
                                    model_.DofIndex("base_yaw")}));
}

TEST_F(TaskJacobianTest, StackedVectorMatchesElements) {
  // The stack's rows are exactly its elements' rows, in order.
  const std::vector<TaskElement> elements = {
      TaskElement::Position("p", Body("r_palm")),
      TaskElement::AxisPolar("a", Body("r_palm"), Eigen::Vector3d::UnitX()),
      TaskElement::CenterOfMass("c", {true, true, false})};
  const TaskVector stack(model_, elements);
  ASSERT_EQ(stack.dim(), 7);
  std::mt19937 rng(fg::testing::TestSeed());
  KinematicState state(model_);
  state.Update(fg::testing::RandomConfiguration(model_, &rng));
  Eigen::VectorXd x(stack.dim());
  Eigen::MatrixXd J;
  stack.Evaluate(state, x, &J);
  for (size_t i = 0; i < elements.size(); ++i) {
    const TaskVector single(model_, {elements[i]});
    Eigen::VectorXd xi(single.dim());
    Eigen::MatrixXd Ji;
    single.Evaluate(state, xi, &Ji);
    EXPECT_TRUE(x.segment(stack.offset(i), xi.size()).isApprox(xi));
    EXPECT_TRUE(J.middleRows(stack.offset(i), xi.size()).isApprox(Ji));
  }
}

TEST_F(TaskJacobianTest, RejectsBadElements) {
  EXPECT_THROW(TaskVector(model_, {TaskElement::Position("p", 9999)}), InputError);
  EXPECT_THROW(TaskVector(model_, {TaskElement::Joints("j", {-1})}), InputError);
  EXPECT_THROW(TaskVector(model_, {TaskElement::AxisPolar("a", 1, Eigen::Vector3d::Zero())}),
               InputError);
  EXPECT_THROW(TaskVector(model_, {TaskElement::Position("none", 1, 0, Eigen::Vector3d::Zero(),
                                                         {false, false, false})}),
               InputError);
}

TEST_F(TaskJacobianTest, DifferenceWrapsAngles) {
  const TaskVector task(model_, {TaskElement::Orientation("o", Body("r_palm")),
                                 TaskElement::Position("p", Body("r_palm"))});
  Eigen::VectorXd a(6), b(6);
  a << 3.1, 0, -3.1, 1.0, 2.0, 3.0;
  b << -3.1, 0, 3.1, 0.5, 0.5, 0.5;
  const Eigen::VectorXd d = task.Difference(a, b);
  EXPECT_NEAR(d[0], 6.2 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(d[2], -6.2 + 2 * M_PI, 1e-12);
  EXPECT_NEAR(d[3], 0.5, 1e-12);
  EXPECT_NEAR(d[5], 2.5, 1e-12);
}

}  // namespace
}  // namespace fg::models
