// Second-order task kinematics against central finite differences of the task Jacobian: for
// every task type, absolute and relative to a moving body, through the floating base and the
// mimic-coupled fingers of the humanoid, and on a built model with a mid-chain prismatic joint,
// skew joint axes and one coordinate that drives joints on two branches.

#include "fg/models/task_derivatives.h"

#include <gtest/gtest.h>

#include <iomanip>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fg/models/error.h"
#include "fg/models/task.h"
#include "fg/models/urdf_loader.h"
#include "test_util.h"

namespace fg::models {
namespace {

constexpr double kStep = 1e-6;       // central-difference step
constexpr double kTolerance = 1e-6;  // max abs error against the differences
// Draws where some |J_ij| exceeds this lie near a singularity of an angle map (a gaze target
// or a polar axis near its pole). There the third derivative of J is large, and the truncation
// error of the h = 1e-6 differences alone exceeds the tolerance, so such draws are replaced.
constexpr double kMaxJacobianEntry = 5.0;

std::string Scientific(double value) {
  std::ostringstream out;
  out << std::scientific << std::setprecision(2) << value;
  return out.str();
}

Eigen::MatrixXd JacobianAt(const KinematicModel& model, const TaskVector& task,
                           const Eigen::VectorXd& q) {
  KinematicState state(model);
  state.Update(q);
  Eigen::VectorXd x(task.dim());
  Eigen::MatrixXd J;
  task.Evaluate(state, x, &J);
  return J;
}

Eigen::MatrixXd RandomMatrix(int rows, int cols, std::mt19937* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd M(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) M(i, j) = normal(*rng);
  }
  return M;
}

// Both derivatives of `task` on seeded random configurations, directions and weights:
//  - dJ along v against (J(q + h v) − J(q − h v)) / 2h,
//  - ∇⟨G, J⟩ against central differences of ⟨G, J(q)⟩ per coordinate,
//  - ∇⟨G, J⟩ against Σ_i [dJ(G_i)]_{i,k} (the symmetry of ∂J_ij/∂q_k in j, k).
void CheckDerivatives(const KinematicModel& model, const TaskVector& task, const std::string& label,
                      bool expect_nonzero = true) {
  std::mt19937 rng(fg::testing::TestSeed());
  const int count = fg::testing::TestCount(12);
  const int n = model.num_dofs();
  KinematicState state(model);
  TaskDerivativeWorkspace workspace(model);
  double worst_rate = 0.0, worst_gradient = 0.0;
  double largest_rate = 0.0, largest_gradient = 0.0;
  int replaced = 0;
  for (int trial = 0; trial < count; ++trial) {
    const Eigen::VectorXd q = fg::testing::RandomConfiguration(model, &rng);
    const Eigen::VectorXd v = RandomMatrix(n, 1, &rng);
    const Eigen::MatrixXd G = RandomMatrix(task.dim(), n, &rng);
    if (JacobianAt(model, task, q).cwiseAbs().maxCoeff() > kMaxJacobianEntry) {
      ++replaced;
      ASSERT_LT(replaced, count) << label << ": most random configurations are near-singular";
      --trial;
      continue;
    }
    state.Update(q);

    Eigen::MatrixXd dJ;
    TaskJacobianDerivative(task, state, v, &dJ, &workspace);
    const Eigen::MatrixXd dJ_numeric =
        (JacobianAt(model, task, q + kStep * v) - JacobianAt(model, task, q - kStep * v)) /
        (2.0 * kStep);
    const double rate_error = (dJ - dJ_numeric).cwiseAbs().maxCoeff();
    worst_rate = std::max(worst_rate, rate_error);
    ASSERT_LT(rate_error, kTolerance) << label << ": dJ along v, trial " << trial << "\nanalytic:\n"
                                      << dJ << "\nnumerical:\n"
                                      << dJ_numeric;

    Eigen::VectorXd g(n);
    ContractedJacobianGradient(task, state, G, g, &workspace);
    Eigen::VectorXd g_numeric(n);
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += kStep;
      qm[k] -= kStep;
      g_numeric[k] = ((G.array() * JacobianAt(model, task, qp).array()).sum() -
                      (G.array() * JacobianAt(model, task, qm).array()).sum()) /
                     (2.0 * kStep);
    }
    const double gradient_error = (g - g_numeric).cwiseAbs().maxCoeff();
    worst_gradient = std::max(worst_gradient, gradient_error);
    ASSERT_LT(gradient_error, kTolerance)
        << label << ": gradient of <G, J>, trial " << trial << "\nanalytic:  " << g.transpose()
        << "\nnumerical: " << g_numeric.transpose();

    Eigen::VectorXd g_rows = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd dJ_i;
    for (int i = 0; i < task.dim(); ++i) {
      TaskJacobianDerivative(task, state, G.row(i).transpose(), &dJ_i, &workspace);
      g_rows += dJ_i.row(i).transpose();
    }
    ASSERT_LT((g - g_rows).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + g.cwiseAbs().maxCoeff()))
        << label << ": reverse sweep vs one directional derivative per row, trial " << trial
        << "\nreverse: " << g.transpose() << "\nrows:    " << g_rows.transpose();

    largest_rate = std::max(largest_rate, dJ.cwiseAbs().maxCoeff());
    largest_gradient = std::max(largest_gradient, g.cwiseAbs().maxCoeff());
  }
  if (expect_nonzero) {
    // The element must curve at all, or the checks prove nothing.
    EXPECT_GT(largest_rate, 1e-3) << label << " has a zero dJ";
    EXPECT_GT(largest_gradient, 1e-3) << label << " has a zero gradient";
  }
  ::testing::Test::RecordProperty(label + ".max_abs_error_dJ", Scientific(worst_rate));
  ::testing::Test::RecordProperty(label + ".max_abs_error_g", Scientific(worst_gradient));
  ::testing::Test::RecordProperty(label + ".replaced_draws", std::to_string(replaced));
}

// ---------------------------------------------------------------------------------------------
// The humanoid: floating base, legs, arms, head with camera, mimic-coupled fingers.

class HumanoidTaskDerivativesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    UrdfOptions options;
    options.floating_base = true;
    model_ = LoadUrdf(ModelPath("humanoid"), options);
  }
  int Body(const char* name) const { return model_.BodyIndex(name); }
  void Check(const TaskElement& element) {
    CheckDerivatives(model_, TaskVector(model_, {element}),
                     element.name + " (" + ToString(element.type) + ")");
  }

  KinematicModel model_;
};

TEST_F(HumanoidTaskDerivativesTest, PositionAbsolute) {
  Check(TaskElement::Position("r_palm", Body("r_palm")));
  Check(TaskElement::Position("r_hand_xz", Body("r_hand"), 0, Eigen::Vector3d(0.03, -0.02, 0.05),
                              {true, false, true}));
}

TEST_F(HumanoidTaskDerivativesTest, PositionRelativeToMovingBody) {
  Check(TaskElement::Position("r_palm_in_l_hand", Body("r_palm"), Body("l_hand"),
                              Eigen::Vector3d(0.01, 0.02, -0.03)));
  Check(TaskElement::Position("l_sole_in_r_sole_y", Body("l_sole"), Body("r_sole"),
                              Eigen::Vector3d::Zero(), {false, true, false}));
}

TEST_F(HumanoidTaskDerivativesTest, PositionThroughMimicJoints) {
  Check(TaskElement::Position("r_thumb_tip_in_palm", Body("r_thumb_distal"), Body("r_palm"),
                              Eigen::Vector3d(0.0, 0.0, 0.03)));
  Check(TaskElement::Position("r_index_tip", Body("r_index_distal"), 0,
                              Eigen::Vector3d(0.0, 0.0, 0.03)));
  // Both chains hold joints of the same finger coordinate.
  Check(TaskElement::Position("r_index_tip_in_thumb", Body("r_index_distal"),
                              Body("r_thumb_distal"), Eigen::Vector3d(0.0, 0.0, 0.03)));
}

TEST_F(HumanoidTaskDerivativesTest, AxisPolarAbsolute) {
  Check(TaskElement::AxisPolar("r_palm_axis", Body("r_palm"), Eigen::Vector3d(1.0, 0.3, -0.2)));
}

TEST_F(HumanoidTaskDerivativesTest, AxisPolarRelative) {
  Check(TaskElement::AxisPolar("r_palm_axis_in_head", Body("r_palm"), Eigen::Vector3d::UnitX(),
                               Body("head")));
  Check(TaskElement::AxisPolar("r_index_axis_in_torso", Body("r_index_distal"),
                               Eigen::Vector3d(0.2, 1.0, 0.1), Body("torso")));
}

TEST_F(HumanoidTaskDerivativesTest, OrientationAbsolute) {
  Check(TaskElement::Orientation("l_sole", Body("l_sole")));
}

TEST_F(HumanoidTaskDerivativesTest, OrientationRelative) {
  Check(TaskElement::Orientation("l_sole_in_r_sole", Body("l_sole"), Body("r_sole")));
  Check(TaskElement::Orientation("r_index_in_torso", Body("r_index_distal"), Body("torso")));
  Check(TaskElement::Orientation("r_thumb_in_l_hand", Body("r_thumb_distal"), Body("l_hand")));
}

TEST_F(HumanoidTaskDerivativesTest, CenterOfMassAbsolute) {
  Check(TaskElement::CenterOfMass("com_xy", {true, true, false}));
}

TEST_F(HumanoidTaskDerivativesTest, CenterOfMassRelative) {
  Check(TaskElement::CenterOfMass("com_in_l_sole", {true, true, true}, Body("l_sole")));
  Check(TaskElement::CenterOfMass("com_in_r_hand_xz", {true, false, true}, Body("r_hand")));
}

TEST_F(HumanoidTaskDerivativesTest, GazeAtWorldPoint) {
  Check(TaskElement::Gaze("gaze", Body("camera"), 0, Eigen::Vector3d(0.6, -0.2, 0.8)));
}

TEST_F(HumanoidTaskDerivativesTest, GazeAtMovingBody) {
  Check(TaskElement::Gaze("gaze_hand", Body("camera"), Body("r_palm"),
                          Eigen::Vector3d(0.0, 0.0, 0.02)));
  Check(TaskElement::Gaze("gaze_index", Body("camera"), Body("r_index_distal"),
                          Eigen::Vector3d(0.0, 0.0, 0.03)));
}

TEST_F(HumanoidTaskDerivativesTest, JointsHaveNoCurvature) {
  const TaskVector task(model_, {TaskElement::Joints("arm", {model_.DofIndex("r_shoulder_pitch"),
                                                             model_.DofIndex("r_elbow_pitch"),
                                                             model_.DofIndex("base_yaw")})});
  std::mt19937 rng(fg::testing::TestSeed());
  KinematicState state(model_);
  state.Update(fg::testing::RandomConfiguration(model_, &rng));
  Eigen::MatrixXd dJ = Eigen::MatrixXd::Ones(1, 1);
  TaskJacobianDerivative(task, state, RandomMatrix(model_.num_dofs(), 1, &rng), &dJ);
  ASSERT_EQ(dJ.rows(), 3);
  ASSERT_EQ(dJ.cols(), model_.num_dofs());
  EXPECT_EQ(dJ.cwiseAbs().maxCoeff(), 0.0);
  Eigen::VectorXd g = Eigen::VectorXd::Ones(model_.num_dofs());
  ContractedJacobianGradient(task, state, RandomMatrix(3, model_.num_dofs(), &rng), g);
  EXPECT_EQ(g.cwiseAbs().maxCoeff(), 0.0);
}

// The paper's 21-D task (hand position and approach axis relative to a reference, COM xy, both
// feet, gaze), stacked, with the torso standing in for the basket.
TEST_F(HumanoidTaskDerivativesTest, PaperTaskStack) {
  const TaskVector task(
      model_,
      {TaskElement::Position("hand_position", Body("r_palm"), Body("torso")),
       TaskElement::AxisPolar("hand_axis", Body("r_palm"), Eigen::Vector3d::UnitZ(), Body("torso")),
       TaskElement::CenterOfMass("com", {true, true, false}),
       TaskElement::Position("l_foot_position", Body("l_sole")),
       TaskElement::Orientation("l_foot_orientation", Body("l_sole")),
       TaskElement::Position("r_foot_position", Body("r_sole")),
       TaskElement::Orientation("r_foot_orientation", Body("r_sole")),
       TaskElement::Gaze("gaze", Body("camera"), Body("r_palm"), Eigen::Vector3d::Zero()),
       TaskElement::Joints("fingers", {model_.DofIndex("r_index_proximal_joint")})});
  ASSERT_EQ(task.dim(), 22);
  CheckDerivatives(model_, task, "paper_task");
}

TEST_F(HumanoidTaskDerivativesTest, WorkspaceIsReusableAcrossTasks) {
  // A workspace carries nothing from one call to the next: results with a reused workspace
  // equal those with a fresh one, whatever ran before.
  const TaskVector a(
      model_, {TaskElement::CenterOfMass("com"),
               TaskElement::Gaze("gaze", Body("camera"), Body("r_palm"), Eigen::Vector3d::Zero())});
  const TaskVector b(model_, {TaskElement::Position("p", Body("l_hand"), Body("r_hand")),
                              TaskElement::Orientation("o", Body("l_sole"))});
  std::mt19937 rng(fg::testing::TestSeed());
  const int n = model_.num_dofs();
  KinematicState state(model_);
  state.Update(fg::testing::RandomConfiguration(model_, &rng));
  const Eigen::VectorXd v = RandomMatrix(n, 1, &rng);
  const Eigen::MatrixXd Gb = RandomMatrix(b.dim(), n, &rng);
  TaskDerivativeWorkspace shared(model_);
  Eigen::MatrixXd dJ_a, dJ_b, dJ_fresh;
  Eigen::VectorXd g_a(n), g_b(n), g_fresh(n);
  TaskJacobianDerivative(a, state, v, &dJ_a, &shared);
  ContractedJacobianGradient(a, state, RandomMatrix(a.dim(), n, &rng), g_a, &shared);
  TaskJacobianDerivative(b, state, v, &dJ_b, &shared);
  ContractedJacobianGradient(b, state, Gb, g_b, &shared);
  TaskJacobianDerivative(b, state, v, &dJ_fresh);
  ContractedJacobianGradient(b, state, Gb, g_fresh);
  EXPECT_EQ((dJ_b - dJ_fresh).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((g_b - g_fresh).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(g_b.cwiseAbs().maxCoeff(), 1e-3);
}

TEST_F(HumanoidTaskDerivativesTest, RejectsMismatchedSizes) {
  const TaskVector task(model_, {TaskElement::Position("p", Body("r_palm"))});
  const int n = model_.num_dofs();
  KinematicState state(model_);
  Eigen::MatrixXd dJ;
  Eigen::VectorXd g(n), g_short(n - 1);
  EXPECT_THROW(TaskJacobianDerivative(task, state, Eigen::VectorXd::Zero(n + 1), &dJ), InputError);
  EXPECT_THROW(ContractedJacobianGradient(task, state, Eigen::MatrixXd::Zero(2, n), g), InputError);
  EXPECT_THROW(ContractedJacobianGradient(task, state, Eigen::MatrixXd::Zero(3, n), g_short),
               InputError);
  ModelBuilder builder;
  models::Body body;
  body.name = "link";
  body.parent = 0;
  body.joint_name = "joint";
  body.joint_type = JointType::kRevolute;
  Dof dof;
  dof.lower = -1.0;
  dof.upper = 1.0;
  builder.AddBody(body, dof);
  const KinematicModel other = std::move(builder).Build();
  TaskDerivativeWorkspace wrong(other);
  EXPECT_THROW(TaskJacobianDerivative(task, state, Eigen::VectorXd::Zero(n), &dJ, &wrong),
               InputError);
  EXPECT_THROW(ContractedJacobianGradient(task, state, Eigen::MatrixXd::Zero(3, n), g, &wrong),
               InputError);
}

// ---------------------------------------------------------------------------------------------
// A built model for what the humanoid lacks: a prismatic joint whose axis turns (mid-chain),
// skew joint axes, a mimic with a negative multiplier and an offset, and one coordinate that
// drives joints on two branches.

Eigen::Isometry3d Pose(double x, double y, double z, double angle, const Eigen::Vector3d& axis) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << x, y, z;
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return X;
}

class BuiltModelTaskDerivativesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ModelBuilder builder;
    const int base = builder.AddFloatingBase(0, "", Pose(0.1, -0.2, 0.9, 0.3, {0, 0, 1}));
    const int trunk = Add(&builder, "trunk", base, JointType::kFixed, {0, 0, 1},
                          Pose(0, 0, 0.1, 0.2, {1, 0, 0}), 8.0);
    const int upper = Add(&builder, "upper", trunk, JointType::kRevolute, {0.3, -0.5, 0.8},
                          Pose(0.1, 0.2, 0.3, 0.4, {0, 1, 0}), 2.0);
    const int slider = Add(&builder, "slider", upper, JointType::kPrismatic, {0.2, 0.9, -0.1},
                           Pose(0.0, 0.05, 0.25, -0.5, {1, 1, 0}), 1.0);
    const int lower = Add(&builder, "lower", slider, JointType::kRevolute, {1, 0, 0},
                          Pose(0.02, 0.0, 0.2, 0.0, {0, 0, 1}), 1.5);
    hand_ = Add(&builder, "hand", lower, JointType::kRevolute, {0, 1, 0},
                Pose(0.0, 0.0, 0.22, 0.1, {0, 0, 1}), 0.5);
    finger_ = Add(&builder, "finger", hand_, JointType::kRevolute, {0, 0, 1},
                  Pose(0.03, 0.01, 0.05, 0.0, {1, 0, 0}), 0.1);
    const int finger_dof = builder.body(finger_).dof;
    tip_ = Add(&builder, "tip", finger_, JointType::kRevolute, {0.1, 0.7, 0.7},
               Pose(0.0, 0.0, 0.04, 0.3, {0, 1, 0}), 0.05, finger_dof, -1.3, 0.2);
    // The same coordinate drives a joint on another branch.
    tail_ = Add(&builder, "tail", trunk, JointType::kRevolute, {0, 1, 0},
                Pose(-0.1, 0.0, -0.2, 0.0, {0, 0, 1}), 0.7, finger_dof, 0.7, -0.1);
    const int neck = Add(&builder, "neck", trunk, JointType::kRevolute, {0, 0, 1},
                         Pose(0.0, 0.0, 0.4, 0.0, {0, 0, 1}), 1.0);
    camera_ = Add(&builder, "camera", neck, JointType::kFixed, {0, 0, 1},
                  Pose(0.05, 0.0, 0.1, -1.2, {0, 1, 0}), 0.0);
    model_ = std::move(builder).Build();
  }

  // Adds a body with a joint of its own, or (mimic_dof >= 0) one driven by that coordinate.
  static int Add(ModelBuilder* builder, const std::string& name, int parent, JointType type,
                 const Eigen::Vector3d& axis, const Eigen::Isometry3d& X_PJ, double mass,
                 int mimic_dof = -1, double multiplier = 1.0, double offset = 0.0) {
    Body body;
    body.name = name;
    body.parent = parent;
    body.joint_name = name + "_joint";
    body.joint_type = type;
    body.axis_J = axis;
    body.X_PJ = X_PJ;
    body.mass = mass;
    body.com_B = Eigen::Vector3d(0.01, -0.02, 0.05);
    body.inertia_B = 0.01 * Eigen::Matrix3d::Identity();
    if (mimic_dof >= 0) body.dof = ModelBuilder::kDeferredDof;
    Dof dof;
    dof.lower = type == JointType::kPrismatic ? -0.1 : -1.5;
    dof.upper = type == JointType::kPrismatic ? 0.2 : 1.5;
    const int index = builder->AddBody(body, dof);
    if (mimic_dof >= 0) builder->BindMimic(index, mimic_dof, multiplier, offset);
    return index;
  }

  void Check(const TaskElement& element) {
    CheckDerivatives(model_, TaskVector(model_, {element}),
                     element.name + " (" + ToString(element.type) + ")");
  }

  KinematicModel model_;
  int hand_ = -1, finger_ = -1, tip_ = -1, tail_ = -1, camera_ = -1;
};

TEST_F(BuiltModelTaskDerivativesTest, ModelHasWhatTheTestsNeed) {
  ASSERT_EQ(model_.num_mimic_joints(), 2);
  EXPECT_EQ(model_.body(tip_).dof, model_.body(finger_).dof);
  EXPECT_EQ(model_.body(tail_).dof, model_.body(finger_).dof);
}

TEST_F(BuiltModelTaskDerivativesTest, Position) {
  Check(TaskElement::Position("hand", hand_, 0, Eigen::Vector3d(0.02, 0.03, 0.04)));
  Check(TaskElement::Position("tip_in_tail", tip_, tail_, Eigen::Vector3d(0.0, 0.01, 0.02)));
}

TEST_F(BuiltModelTaskDerivativesTest, AxisPolar) {
  Check(TaskElement::AxisPolar("tip_axis", tip_, Eigen::Vector3d(0.3, -0.4, 1.0)));
  Check(TaskElement::AxisPolar("tip_axis_in_tail", tip_, Eigen::Vector3d(1.0, 0.2, 0.1), tail_));
}

TEST_F(BuiltModelTaskDerivativesTest, Orientation) {
  Check(TaskElement::Orientation("hand", hand_));
  Check(TaskElement::Orientation("tip_in_camera", tip_, camera_));
}

TEST_F(BuiltModelTaskDerivativesTest, CenterOfMass) {
  Check(TaskElement::CenterOfMass("com"));
  Check(TaskElement::CenterOfMass("com_in_hand", {true, false, true}, hand_));
}

TEST_F(BuiltModelTaskDerivativesTest, Gaze) {
  Check(TaskElement::Gaze("gaze_world", camera_, 0, Eigen::Vector3d(1.5, 0.2, 0.8)));
  Check(TaskElement::Gaze("gaze_tip", camera_, tip_, Eigen::Vector3d(0.0, 0.0, 0.02)));
}

}  // namespace
}  // namespace fg::models
