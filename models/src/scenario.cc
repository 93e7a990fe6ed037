#include "fg/models/scenario.h"

#include <cmath>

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

// ---- arm7 scenes -------------------------------------------------------------------------
// The arm's base stands on the floor at the world origin; the table (top at 0.60 m) in front
// of it along +x, its long side across, the near edge 0.23 m from the base's axis (the base
// cylinder has a radius of 0.10 m, link1 of 0.07 m).
constexpr double kArm7TableNearEdge_m = 0.23;
// The arm7 hand's grasp centre in the palm frame: 4 cm ahead of the palm face, about the radius
// of the objects it closes around (mug 4 cm, cylinder 3.5 cm, the box's half width 3 cm); the
// proximal finger segments stand upright at 5 cm from the palm axis.
const Eigen::Vector3d kArm7GraspCentre_P(0.0, 0.0, 0.04);

// An object and its reference grasp (the fixed target): a side grasp from the arm's side, the
// grasp axis horizontal across the reach, so finger 1 is above and fingers 2 and 3 close round
// the object from below on either side (the lowest points of the open hand 6.3 cm below the
// palm's axis); the grasp centre level with the object's top, so that whatever roll about the
// axis the optimizer leaves (down to a grasp from above, over an obstacle) the palm clears the
// object's near top edge.
struct Arm7ObjectSpec {
  const char* name;
  double yaw_rad;            // turned by this from facing the arm (object +x along the reach)
  double grasp_height_m;     // the grasp centre above the object's base
  double depth_m;            // from the object's axis to its face toward the arm
};
const Arm7ObjectSpec kArm7Objects[] = {
    {"mug", 0.0, 0.10, 0.04},       // r 0.04, h 0.10; the handle (object +x) away from the arm
    {"box", M_PI / 2, 0.16, 0.05},  // 0.06 × 0.10 × 0.16; the narrow 6 cm face toward the arm
    {"cylinder", 0.0, 0.20, 0.035},  // r 0.035, h 0.20
};
// A reference side grasp leaves this gap between the palm and the object [m]: the roll about
// the grasp axis is free, and a palm turned by 10° still clears a corner of the box.
constexpr double kPalmGap_m = 0.01;

struct Arm7PlacementSpec {
  const char* name;
  double x_m, y_m;      // the object's base centre on the table top, world frame
  double yaw_offset_rad;  // added to the object's own yaw: not every placement faces the arm
};
const Arm7PlacementSpec kArm7Placements[] = {
    {"near", 0.52, -0.05, 0.0},
    {"far", 0.70, 0.08, -0.45},
    {"left", 0.47, 0.34, 0.6},
};
constexpr const char* kObstacleSuffix = "-obstacle";
// The obstacle: a wall standing on the table across the reach, between the hand's start and the
// object, its face toward the object this far in front of the object's axis (12 to 13.5 cm from
// the object), as high as the reference grasp's centre (the object's top): the reach from the
// arm's side (the initialization) passes the lower half of the hand and the wrist through it;
// the motion has to come over it, the palm pitched down onto the object. (At 11 cm, and 3 cm
// higher, the optimized motions stopped against it, the palm short of the object's top edge.)
// Its 20 cm length stands on the table at every placement (scenario_test).
constexpr double kObstacleDistance_m = 0.17;
const Eigen::Vector3d kObstacleSize_m(0.04, 0.20, 0.0);  // radial, across; the height per object
constexpr double kObstacleAboveGrasp_m = 0.0;
// The camera on a post to the right of the table, 1.35 m up, looking at the middle of the
// placements on the table top.
const Eigen::Vector3d kCameraEye_W(0.55, -1.0, 1.35);
const Eigen::Vector3d kCameraTarget_W(0.55, 0.1, 0.62);

}  // namespace

Body GraspAxisFrame(const std::string& name, const Eigen::Vector3d& p_W, double reach_yaw) {
  Eigen::Matrix3d R_RF;
  R_RF.col(0) = Eigen::Vector3d(1.0, -1.0, 0.0).normalized();
  R_RF.col(1) = Eigen::Vector3d(-1.0, -1.0, -2.0).normalized();
  R_RF.col(2) = Eigen::Vector3d(1.0, 1.0, -1.0).normalized();
  Eigen::Isometry3d X_WF = Eigen::Isometry3d::Identity();
  X_WF.linear() = Eigen::AngleAxisd(reach_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R_RF;
  X_WF.translation() = p_W;
  return MakeFixedBody(name, 0, X_WF);
}

std::vector<std::string> PaperBasketPlacements() {
  std::vector<std::string> names;
  for (const PlacementSpec& p : kPlacements) names.push_back(p.name);
  return names;
}

std::vector<std::string> ScenarioNames() { return {"paper-basket", "arm7-mug", "arm7-box", "arm7-cylinder"}; }

namespace {

// The object of an arm7 scenario name ("arm7-mug" → "mug"), or "" for another name.
std::string Arm7Object(const std::string& name) {
  const std::string prefix = "arm7-";
  if (name.compare(0, prefix.size(), prefix) != 0) return "";
  const std::string object = name.substr(prefix.size());
  for (const Arm7ObjectSpec& o : kArm7Objects) {
    if (object == o.name) return object;
  }
  return "";
}

void ThrowUnknownScenario(const std::string& name) {
  std::string known;
  for (const std::string& n : ScenarioNames()) known += (known.empty() ? "" : ", ") + n;
  FG_THROW_UNLESS(false, "unknown scenario \"", name, "\" (known: ", known, ")");
}

}  // namespace

std::string ScenarioRobot(const std::string& name) {
  if (name == "paper-basket") return "humanoid";
  if (!Arm7Object(name).empty()) return "arm7";
  ThrowUnknownScenario(name);
  return {};
}

std::vector<std::string> ScenarioPlacements(const std::string& name) {
  if (name == "paper-basket") return PaperBasketPlacements();
  if (!Arm7Object(name).empty()) return Arm7Placements();
  ThrowUnknownScenario(name);
  return {};
}

Scenario MakeScenario(const std::string& name, const std::string& placement) {
  if (name == "paper-basket") return MakePaperBasketScenario(placement);
  const std::string object = Arm7Object(name);
  if (!object.empty()) return MakeArm7Scenario(object, placement);
  ThrowUnknownScenario(name);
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

  s.grasp_hand = {"humanoid_right_hand", ModelPath("humanoid"), "r_hand", "r_palm",
                  "r_index_proximal_joint", "r_hand"};
  // The reference grasp: the top bar at its centre, the palm facing world +x, the grasp axis
  // along the bar (y = z × x of that palm).
  state.Update(s.q_start);
  s.reference_grasp.p_O = (state.X_WB(s.object).inverse() * state.X_WB(handle_top)).translation();
  s.reference_grasp.approach_W = Eigen::Vector3d::UnitX();
  s.reference_grasp.axis_W = Eigen::Vector3d::UnitX().cross(Eigen::Vector3d::UnitZ());
  return s;
}

std::vector<std::string> Arm7Placements() {
  std::vector<std::string> names;
  for (const Arm7PlacementSpec& p : kArm7Placements) names.push_back(p.name);
  for (const Arm7PlacementSpec& p : kArm7Placements) names.push_back(std::string(p.name) + kObstacleSuffix);
  return names;
}

Scenario MakeArm7Scenario(const std::string& object, const std::string& placement) {
  const Arm7ObjectSpec* o = nullptr;
  std::string objects;
  for (const Arm7ObjectSpec& spec : kArm7Objects) {
    if (object == spec.name) o = &spec;
    objects += (objects.empty() ? "" : ", ") + std::string(spec.name);
  }
  FG_THROW_UNLESS(o != nullptr, "unknown arm7 object \"", object, "\" (known: ", objects, ")");
  const std::string name = "arm7-" + object;
  const Arm7PlacementSpec* spec = nullptr;
  bool obstacle = false;
  for (const Arm7PlacementSpec& p : kArm7Placements) {
    if (placement == p.name) spec = &p;
    if (placement == std::string(p.name) + kObstacleSuffix) spec = &p, obstacle = true;
  }
  if (spec == nullptr) {
    std::string known;
    for (const std::string& p : Arm7Placements()) known += (known.empty() ? "" : ", ") + p;
    FG_THROW_UNLESS(false, "unknown placement \"", placement, "\" for scenario ", name, " (known: ", known, ")");
  }

  Scenario s;
  s.name = name;
  s.placement = placement;
  ModelBuilder builder;
  AddUrdf(ModelPath("arm7"), UrdfOptions{}, &builder);
  UrdfOptions table;
  table.X_PR = Pose(kArm7TableNearEdge_m + kTableDepth_m / 2, 0.0, 0.0, M_PI / 2);
  AddUrdf(ModelPath("table"), table, &builder);
  // The object faces the arm: its yaw is the reach's direction from the base plus its own.
  const double reach_yaw = std::atan2(spec->y_m, spec->x_m);
  UrdfOptions object_options;
  object_options.X_PR = Pose(spec->x_m, spec->y_m, kTableTop_m, reach_yaw + o->yaw_rad + spec->yaw_offset_rad);
  AddUrdf(ModelPath(object), object_options, &builder);
  // The frame the grasp axis is measured in (polar angles), turned like the reach R (x along it,
  // y to the left, z up): its pole (and the antipole, as singular) is the diagonal (1, 1, −1) of
  // R, 55° from the axis of the reference grasps (−y) and from the vertical, 88° from the start
  // posture's (back and down); the azimuth, 0 along (1, −1, 0) of R, has its cut 60° or more
  // from the reference grasps' axes (30°), the vertical's (−90°) and the start's (121°).
  builder.AddBody(GraspAxisFrame("object_axis_frame", Eigen::Vector3d(spec->x_m, spec->y_m, kTableTop_m), reach_yaw));
  const Eigen::Vector3d reach_W(std::cos(reach_yaw), std::sin(reach_yaw), 0.0);
  const double obstacle_height_m = o->grasp_height_m + kObstacleAboveGrasp_m;
  if (obstacle) {
    const Eigen::Vector3d p_W =
        Eigen::Vector3d(spec->x_m, spec->y_m, kTableTop_m) - (kObstacleDistance_m + 0.5 * kObstacleSize_m.x()) * reach_W;
    Body box = MakeFixedBody("obstacle", 0, Pose(p_W.x(), p_W.y(), p_W.z(), reach_yaw));
    box.mass = 1.0;
    const Eigen::Vector3d size(kObstacleSize_m.x(), kObstacleSize_m.y(), obstacle_height_m);
    box.collision.push_back(Shape::Box(size, Pose(0.0, 0.0, 0.5 * size.z())));
    box.collision.back().name = "obstacle";
    builder.AddBody(std::move(box));
  }
  {
    // The camera's optical frame: +z along the view, +x right in the image, +y down.
    const Eigen::Vector3d z = (kCameraTarget_W - kCameraEye_W).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.linear() << x, z.cross(x), z;
    X_WC.translation() = kCameraEye_W;
    builder.AddBody(MakeFixedBody("camera", 0, X_WC));
  }
  s.robot_urdfs = {ModelPath("arm7"), ModelPath("table"), ModelPath(object)};
  s.model = std::move(builder).Build();
  const KinematicModel& m = s.model;

  // Start posture: the upper arm leaning back a little, the forearm raised forward, the hand
  // 0.35 m above the table in front of its near edge, the palm facing forward and down, its
  // grasp axis along the forearm (90° from the grasp axes of side grasps, either way round);
  // open fingers.
  Eigen::VectorXd q = m.NeutralConfiguration();
  q[m.DofIndex("joint2")] = -0.3;
  q[m.DofIndex("joint4")] = 0.9;
  q[m.DofIndex("joint6")] = 1.8;
  q[m.DofIndex("joint7")] = -M_PI / 2;
  s.q_start = q.cwiseMax(m.lower_limits()).cwiseMin(m.upper_limits());

  s.hand = m.BodyIndex("palm");
  s.object = m.BodyIndex(object);
  s.object_bodies = {s.object};
  s.finger_dofs = {m.DofIndex("finger_1_proximal_joint")};
  s.inverse_weights = Eigen::VectorXd::Ones(m.num_dofs());
  for (const int f : s.finger_dofs) s.inverse_weights[f] = 0.0;
  // The task: the grasp centre relative to the object (3) and the palm's grasp axis (+y, the
  // axis finger 1 curls around) as polar angles in object_axis_frame (2). A fixed base needs no
  // balance or feet, and the arm has no head: 5-D, the arm's 7 DoF leave 2 to the null space.
  s.task = TaskVector(m, {TaskElement::Position("hand_position", s.hand, s.object, kArm7GraspCentre_P),
                          TaskElement::AxisPolar("hand_axis", s.hand, Eigen::Vector3d::UnitY(),
                                                 m.BodyIndex("object_axis_frame"))});

  // Collision pairs: palm and finger segments against the object at 2 mm, the wrist against it
  // at 1 cm; hand, fingertips and the arm's links against the table (the hand has to come close
  // to the table top for a side grasp: 1 cm; the elbow 5 cm); with an obstacle, the hand, the
  // fingertips and the forearm against it; the hand against the upper arm and the base.
  const char* const fingers[] = {"finger_1_proximal", "finger_1_distal", "finger_2_proximal",
                                 "finger_2_distal", "finger_3_proximal", "finger_3_distal"};
  const double kObject = 0.002, kHandTable = 0.01, kArmTable = 0.05, kObstacle = 0.02, kSelf = 0.03;
  AddPair(m, "hand", object.c_str(), kObject, &s.pairs);
  for (const char* f : fingers) AddPair(m, f, object.c_str(), kObject, &s.pairs);
  for (const char* link : {"link7", "link6"}) AddPair(m, link, object.c_str(), 0.01, &s.pairs);
  for (const char* part : {"hand", "finger_1_distal", "finger_2_distal", "finger_3_distal", "link7", "link6"}) {
    AddPair(m, part, "table", kHandTable, &s.pairs);
  }
  for (const char* link : {"link5", "link4", "link3"}) AddPair(m, link, "table", kArmTable, &s.pairs);
  if (obstacle) {
    for (const char* part : {"hand", "finger_1_distal", "finger_2_distal", "finger_3_distal", "link6", "link5",
                             "link4"}) {
      AddPair(m, part, "obstacle", kObstacle, &s.pairs);
    }
  }
  for (const char* link : {"link3", "link2", "base_link"}) AddPair(m, "hand", link, kSelf, &s.pairs);
  AddPair(m, "link6", "base_link", kSelf, &s.pairs);
  s.collision = std::make_shared<const CollisionModel>(m, s.pairs);

  s.grasp_hand = {"arm7_hand", ModelPath("arm7"), "hand", "palm", "finger_1_proximal_joint", "hand"};
  // The reference grasp (see Arm7ObjectSpec): from the side, the palm kPalmGap_m off the
  // object's face toward the arm.
  const Eigen::Vector3d up_W = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d across_W = up_W.cross(reach_W);  // to the left of the reach
  KinematicState state(m);
  state.Update(s.q_start);
  const Eigen::Isometry3d& X_WO = state.X_WB(s.object);
  const Eigen::Vector3d p_WG = X_WO.translation() + o->grasp_height_m * up_W -
                               (o->depth_m + kPalmGap_m - kArm7GraspCentre_P.z()) * reach_W;
  s.reference_grasp.p_O = X_WO.inverse() * p_WG;
  s.reference_grasp.approach_W = reach_W;
  s.reference_grasp.axis_W = -across_W;  // palm x = y × z = up: finger 1 above
  return s;
}

}  // namespace fg::models
