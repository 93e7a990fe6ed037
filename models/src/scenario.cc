#include "fg/models/scenario.h"

#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "fg/models/urdf_loader.h"

namespace fg::models {
namespace {

Eigen::Isometry3d Pose(double x, double y, double z, double yaw = 0.0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << x, y, z;
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

// The table stands 0.25 m in front of the robot, its long side across the robot's view.
constexpr double kTableNearEdge_m = 0.25;
constexpr double kTableDepth_m = 0.8;   // table.urdf: 1.2 m × 0.8 m, top at 0.60 m
constexpr double kTableTop_m = 0.60;
// The grasp centre in the palm frame r_palm: 3.5 cm ahead of the palm along its approach axis,
// the axis of a bar the hand closes around (about the hand's finger length).
const Eigen::Vector3d kGraspCentre_P(0.0, 0.0, 0.035);

struct PlacementSpec {
  const char* name;
  double x_m, y_m, yaw_rad;  // basket base centre on the table top, world frame
};

// The paper's Fig. 7: near the robot, far in front, to the left. The basket's handle spans
// its y axis, so from the robot the top bar runs across and the side bars stand left and right.
const PlacementSpec kPlacements[] = {
    {"near", 0.42, -0.10, 0.0},
    {"far", 0.62, -0.10, 0.0},
    {"left", 0.42, 0.25, 0.0},
};

void AddPair(const KinematicModel& model, const char* a, const char* b, double threshold,
             std::vector<CollisionPair>* pairs) {
  CollisionPair pair;
  pair.body_a = model.BodyIndex(a);
  pair.body_b = model.BodyIndex(b);
  pair.threshold_m = threshold;
  pair.name = std::string(a) + "/" + b;
  pairs->push_back(pair);
}

}  // namespace

std::vector<std::string> PaperBasketPlacements() {
  std::vector<std::string> names;
  for (const PlacementSpec& p : kPlacements) names.push_back(p.name);
  return names;
}

std::vector<std::string> ScenarioNames() { return {"paper-basket"}; }

Scenario MakeScenario(const std::string& name, const std::string& placement) {
  if (name == "paper-basket") return MakePaperBasketScenario(placement);
  std::string known;
  for (const std::string& n : ScenarioNames()) known += (known.empty() ? "" : ", ") + n;
  FG_THROW_UNLESS(false, "unknown scenario \"", name, "\" (known: ", known, ")");
  return {};
}

Scenario MakePaperBasketScenario(const std::string& placement) {
  const PlacementSpec* spec = nullptr;
  std::string known;
  for (const PlacementSpec& p : kPlacements) {
    if (placement == p.name) spec = &p;
    known += (known.empty() ? "" : ", ") + std::string(p.name);
  }
  FG_THROW_UNLESS(spec != nullptr, "unknown placement \"", placement,
                  "\" for scenario paper-basket (known: ", known, ")");

  Scenario s;
  s.name = "paper-basket";
  s.placement = placement;
  ModelBuilder builder;
  UrdfOptions robot;
  robot.floating_base = true;
  AddUrdf(ModelPath("humanoid"), robot, &builder);
  UrdfOptions table;
  table.X_PR = Pose(kTableNearEdge_m + kTableDepth_m / 2, 0.0, 0.0, M_PI / 2);
  AddUrdf(ModelPath("table"), table, &builder);
  UrdfOptions basket;
  basket.X_PR = Pose(spec->x_m, spec->y_m, kTableTop_m, spec->yaw_rad);
  AddUrdf(ModelPath("basket"), basket, &builder);
  // The frame the grasp axis is measured in (polar angles, see the task below). Its pole (z) is
  // the diagonal (1, 1, 1) of the basket frame, 55° or more from every direction the axis takes:
  // along the handle's bars (±y, ±z) and at the start (the hanging hand's grasp axis is −x). With
  // the basket's z as the pole a side-bar grasp would sit on the singular pole, with its x the
  // start posture would. The azimuth's cut (−x of this frame) lies between the basket's +x and
  // −y, away from them too.
  {
    Body frame;
    frame.name = "basket_axis_frame";
    frame.parent = builder.FindBody("basket");
    frame.joint_name = "basket_axis_frame_joint";
    frame.joint_type = JointType::kFixed;
    Eigen::Matrix3d R_OF;
    R_OF.col(0) = Eigen::Vector3d(-1.0, 1.0, 0.0).normalized();
    R_OF.col(1) = Eigen::Vector3d(-1.0, -1.0, 2.0).normalized();
    R_OF.col(2) = Eigen::Vector3d(1.0, 1.0, 1.0).normalized();
    frame.X_PJ.linear() = R_OF;
    builder.AddBody(std::move(frame));
  }
  s.robot_urdfs = {ModelPath("humanoid"), ModelPath("table"), ModelPath("basket")};
  s.model = std::move(builder).Build();
  const KinematicModel& m = s.model;

  // Start posture: standing with slightly bent knees, arms hanging a little away from the
  // body, soles on the floor (z = 0).
  Eigen::VectorXd q = m.NeutralConfiguration();
  for (const char* side : {"l_", "r_"}) {
    const std::string p = side;
    q[m.DofIndex(p + "hip_pitch")] = -0.25;
    q[m.DofIndex(p + "knee_pitch")] = 0.5;
    q[m.DofIndex(p + "ankle_pitch")] = -0.25;
    q[m.DofIndex(p + "elbow_pitch")] = -0.35;
  }
  q[m.DofIndex("r_shoulder_roll")] = -0.25;
  q[m.DofIndex("l_shoulder_roll")] = 0.25;
  q = q.cwiseMax(m.lower_limits()).cwiseMin(m.upper_limits());
  KinematicState state(m);
  state.Update(q);
  q[m.DofIndex("base_z")] -= state.X_WB(m.BodyIndex("r_sole")).translation().z();
  s.q_start = q;

  s.hand = m.BodyIndex("r_palm");
  s.object = m.BodyIndex("basket");
  for (const char* b : {"basket", "handle_top", "handle_left", "handle_right"}) {
    s.object_bodies.push_back(m.BodyIndex(b));
  }
  s.finger_dofs = {m.DofIndex("r_index_proximal_joint"), m.DofIndex("l_index_proximal_joint")};
  // Mobility: the arms and head move freely, the legs less, the upper body (floating base)
  // least, so the reach comes from the arm first; the fingers follow their own controller.
  s.inverse_weights = Eigen::VectorXd::Ones(m.num_dofs());
  for (const char* base : {"base_x", "base_y", "base_z", "base_yaw", "base_pitch", "base_roll"}) {
    s.inverse_weights[m.DofIndex(base)] = 0.2;
  }
  for (int i = 0; i < m.num_dofs(); ++i) {
    const std::string& name = m.dof(i).name;
    if (name.find("hip") != std::string::npos || name.find("knee") != std::string::npos ||
        name.find("ankle") != std::string::npos) {
      s.inverse_weights[i] = 0.5;
    }
  }
  for (const int f : s.finger_dofs) s.inverse_weights[f] = 0.0;

  // The paper's 21-D task: hand position (3, of the grasp centre: where the closed hand holds a
  // bar, so turning the hand about the bar keeps the bar in it) and the palm's grasp axis (+y, the axis the
  // fingers curl around, so a bar held in the hand lies along it) as polar angles (2) relative to
  // the basket (the axis in basket_axis_frame); centre of gravity, horizontal (2); both feet, full transforms (12); gaze
  // toward the top bar's centre (2).
  const int handle_top = m.BodyIndex("handle_top");
  s.task = TaskVector(
      m, {TaskElement::Position("hand_position", s.hand, s.object, kGraspCentre_P),
          TaskElement::AxisPolar("hand_axis", s.hand, Eigen::Vector3d::UnitY(),
                                 m.BodyIndex("basket_axis_frame")),
          TaskElement::CenterOfMass("com", {true, true, false}),
          TaskElement::Position("l_foot_position", m.BodyIndex("l_sole")),
          TaskElement::Orientation("l_foot_orientation", m.BodyIndex("l_sole")),
          TaskElement::Position("r_foot_position", m.BodyIndex("r_sole")),
          TaskElement::Orientation("r_foot_orientation", m.BodyIndex("r_sole")),
          TaskElement::Gaze("gaze", m.BodyIndex("camera"), handle_top,
                            Eigen::Vector3d::Zero())});

  // About 30 pairs (paper §IV): hand and finger segments against the basket at 2 mm; the
  // forearm against the basket; hand, forearm, body and thighs against the table and the
  // body (self-collision).
  const double kBasket = 0.002, kNear = 0.1;
  for (const char* part : {"r_hand", "r_thumb_distal", "r_index_distal", "r_middle_distal"}) {
    for (const char* b : {"basket", "handle_top", "handle_left", "handle_right"}) {
      AddPair(m, part, b, kBasket, &s.pairs);
    }
  }
  for (const char* b : {"basket", "handle_top", "handle_left", "handle_right"}) {
    AddPair(m, "r_forearm", b, 0.02, &s.pairs);
  }
  for (const char* part : {"r_hand", "r_forearm", "torso", "r_thigh", "l_thigh"}) {
    AddPair(m, part, "table", kNear, &s.pairs);
  }
  // Self-collision at 5 cm: the hanging arm of the start posture is closer than 0.1 m to the
  // body, which would charge the start for a "collision" it does not have.
  const double kSelf = 0.05;
  AddPair(m, "r_hand", "torso", kSelf, &s.pairs);
  AddPair(m, "r_forearm", "torso", kSelf, &s.pairs);
  AddPair(m, "r_hand", "r_thigh", kSelf, &s.pairs);
  AddPair(m, "r_forearm", "r_thigh", kSelf, &s.pairs);
  AddPair(m, "r_hand", "l_thigh", kSelf, &s.pairs);
  s.collision = std::make_shared<const CollisionModel>(m, s.pairs);
  return s;
}

}  // namespace fg::models
