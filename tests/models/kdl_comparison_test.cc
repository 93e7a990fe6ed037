// Forward kinematics of arm7 against Orocos KDL built from the same URDF: every link pose
// along the chain agrees to 1e-9, and so does the tip Jacobian.

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>

#include "fg/models/kinematics.h"
#include "fg/models/urdf_loader.h"
#include "test_util.h"

namespace fg::models {
namespace {

TEST(KdlComparisonTest, Arm7LinkPosesAndTipJacobianAgree) {
  const std::string path = ModelPath("arm7");
  const KinematicModel model = LoadUrdf(path);
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(path, tree));
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("base_link", "palm", chain));
  ASSERT_EQ(chain.getNrOfJoints(), 7u);
  // Our coordinate for each KDL chain joint, by name.
  std::vector<int> dof_of_joint;
  for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
    const KDL::Joint& joint = chain.getSegment(s).getJoint();
    if (joint.getType() != KDL::Joint::None) dof_of_joint.push_back(model.DofIndex(joint.getName()));
  }
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KinematicState state(model);
  std::mt19937 rng(fg::testing::TestSeed());
  const int palm = model.BodyIndex("palm");
  for (int trial = 0; trial < fg::testing::TestCount(50); ++trial) {
    const Eigen::VectorXd q = fg::testing::RandomConfiguration(model, &rng);
    state.Update(q);
    KDL::JntArray qk(chain.getNrOfJoints());
    for (unsigned j = 0; j < chain.getNrOfJoints(); ++j) qk(j) = q[dof_of_joint[j]];
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      KDL::Frame frame;
      ASSERT_GE(fk.JntToCart(qk, frame, static_cast<int>(s) + 1), 0);
      const std::string link = chain.getSegment(s).getName();
      const Eigen::Isometry3d& X = state.X_WB(model.BodyIndex(link));
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(X.translation()[r], frame.p(r), 1e-9) << link;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(X.linear()(r, c), frame.M(r, c), 1e-9) << link;
      }
    }
    // Tip Jacobian: KDL's reference point is the tip frame's origin, world axes.
    KDL::Jacobian Jk(chain.getNrOfJoints());
    ASSERT_GE(jac.JntToJac(qk, Jk), 0);
    Eigen::MatrixXd J(6, model.num_dofs());
    state.FrameJacobian(palm, state.X_WB(palm).translation(), J);
    for (unsigned j = 0; j < chain.getNrOfJoints(); ++j) {
      for (int r = 0; r < 6; ++r) EXPECT_NEAR(J(r, dof_of_joint[j]), Jk(r, j), 1e-9);
    }
  }
}

}  // namespace
}  // namespace fg::models
