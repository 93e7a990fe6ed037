#include "fg/models/robot_description.h"

#include <cmath>
#include <filesystem>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "fg/models/urdf_loader.h"

namespace fg::models {
namespace {

using Json = nlohmann::json;

// Reads one file's fields, naming the file and the field in every error.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& where, const std::string& what) const {
    FG_THROW_UNLESS(false, "robot description ", file_, ": ", where, ": ", what);
    std::abort();  // unreachable
  }
  // Only the known keys, so a misspelt one is an error rather than silently ignored.
  void OnlyKeys(const Json& object, const std::string& where, std::initializer_list<const char*> keys) const {
    if (!object.is_object()) Fail(where, "must be an object");
    const std::set<std::string> known(keys.begin(), keys.end());
    for (auto it = object.begin(); it != object.end(); ++it) {
      if (!known.count(it.key())) {
        std::string list;
        for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
        Fail(where, "unknown key \"" + it.key() + "\" (known: " + list + ")");
      }
    }
  }
  const Json& Field(const Json& object, const char* key, const std::string& where) const {
    if (!object.contains(key)) Fail(where, std::string("missing \"") + key + "\"");
    return object.at(key);
  }
  std::string String(const Json& object, const char* key, const std::string& where) const {
    const Json& v = Field(object, key, where);
    if (!v.is_string() || v.get<std::string>().empty()) Fail(where + "." + key, "must be a non-empty string");
    return v.get<std::string>();
  }
  double Number(const Json& v, const std::string& where) const {
    if (!v.is_number() || !std::isfinite(v.get<double>())) Fail(where, "must be a finite number");
    return v.get<double>();
  }
  Eigen::Vector3d Vector(const Json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != 3) Fail(where, "must be an array of 3 numbers");
    return Eigen::Vector3d(Number(v[0], where + "[0]"), Number(v[1], where + "[1]"), Number(v[2], where + "[2]"));
  }
  double Clearance(const Json& v, const std::string& where) const {
    const double c = Number(v, where);
    if (!(c >= 0.0 && c <= 1.0)) Fail(where, "a clearance must be in [0, 1] m");
    return c;
  }

 private:
  std::string file_;
};

void AddRobot(const RobotDescription& robot, ModelBuilder* builder) {
  const UrdfOptions options;  // the base fixed to the world at its origin
  try {
    AddUrdf(robot.urdf, options, builder);
  } catch (const InputError& e) {
    FG_THROW_UNLESS(false, "robot description ", robot.file, ": its urdf does not load: ", e.what());
  }
  const int parent = builder->FindBody(robot.camera_parent);
  FG_THROW_UNLESS(parent >= 0, "robot description ", robot.file, ": camera.parent \"", robot.camera_parent,
                  "\" is no link of ", robot.urdf, " (nor \"world\")");
  builder->AddBody(MakeFixedBody("camera", parent, robot.X_PC));
}

int NamedBody(const KinematicModel& m, const RobotDescription& robot, const std::string& link, const char* field) {
  const int b = m.FindBody(link);
  FG_THROW_UNLESS(b > 0, "robot description ", robot.file, ": ", field, " \"", link, "\" is no link of ", robot.urdf);
  return b;
}

// Every link and joint the description names exists in the model.
void CheckNames(const RobotDescription& robot, const KinematicModel& m) {
  NamedBody(m, robot, robot.hand_root_link, "hand.root_link");
  NamedBody(m, robot, robot.palm_link, "hand.palm_link");
  NamedBody(m, robot, robot.palm_contact_link, "hand.palm_contact_link");
  FG_THROW_UNLESS(m.FindDof(robot.finger_joint) >= 0, "robot description ", robot.file, ": hand.finger_joint \"",
                  robot.finger_joint, "\" is no moving joint of ", robot.urdf);
  // A link in a collision pair has a shape to collide with (else every plan is refused later,
  // naming neither the file nor the field).
  auto shaped = [&](const std::string& link, const std::string& field) {
    const int b = NamedBody(m, robot, link, field.c_str());
    FG_THROW_UNLESS(!m.body(b).collision.empty(), "robot description ", robot.file, ": ", field, " \"", link,
                    "\" has no <collision> geometry in ", robot.urdf, " to keep a clearance with");
  };
  for (size_t i = 0; i < robot.object_links.size(); ++i) {
    shaped(robot.object_links[i].link, "collision.object[" + std::to_string(i) + "]");
  }
  for (size_t i = 0; i < robot.table_links.size(); ++i) {
    shaped(robot.table_links[i].link, "collision.table[" + std::to_string(i) + "]");
  }
  for (size_t i = 0; i < robot.self_pairs.size(); ++i) {
    const SelfPair& p = robot.self_pairs[i];
    const std::string field = "collision.self[" + std::to_string(i) + "]";
    shaped(p.link_a, field);
    shaped(p.link_b, field);
    FG_THROW_UNLESS(p.link_a != p.link_b, "robot description ", robot.file, ": ", field, " pairs link \"", p.link_a,
                    "\" with itself");
  }
  for (const auto& [joint, value] : robot.start) {
    const int dof = m.FindDof(joint);
    FG_THROW_UNLESS(dof >= 0, "robot description ", robot.file, ": start joint \"", joint,
                    "\" is no moving joint of ", robot.urdf);
    const double lo = m.lower_limits()[dof], hi = m.upper_limits()[dof];
    FG_THROW_UNLESS(value >= lo - 1e-9 && value <= hi + 1e-9, "robot description ", robot.file, ": start.",
                    joint, " = ", value, " is outside the joint's limits [", lo, ", ", hi, "] in ", robot.urdf);
  }
}

// FNV-1a (64 bit) of the files' bytes in turn, as 16 hex digits.
std::string Digest(const std::vector<std::string>& files) {
  std::uint64_t h = 14695981039346656037ull;
  for (const std::string& file : files) {
    std::ifstream in(file, std::ios::binary);
    FG_THROW_UNLESS(in.good(), "cannot read ", file);
    char buffer[8192];
    while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
      for (std::streamsize i = 0; i < in.gcount(); ++i) {
        h ^= static_cast<unsigned char>(buffer[i]);
        h *= 1099511628211ull;
      }
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace

RobotDescription LoadRobotDescription(const std::string& path) {
  const std::string why = UnreadableFileReason(path);
  FG_THROW_UNLESS(why.empty(), "robot description ", path, ": cannot be read: ", why);
  std::ifstream in(path);
  FG_THROW_UNLESS(in.good(), "robot description ", path, ": cannot be read");
  Json j;
  try {
    j = Json::parse(in, nullptr, true, /*ignore_comments=*/true);
  } catch (const Json::exception& e) {  // not JSON, or a number beyond double's range
    FG_THROW_UNLESS(false, "robot description ", path, ": not JSON: ", e.what());
  }
  const Reader r(path);
  r.OnlyKeys(j, "the file", {"name", "urdf", "floating_base", "hand", "start", "camera", "collision"});
  RobotDescription robot;
  robot.file = path;
  robot.name = r.String(j, "name", "the file");
  const std::filesystem::path urdf = r.String(j, "urdf", "the file");
  robot.urdf = (urdf.is_absolute() ? urdf : std::filesystem::path(path).parent_path() / urdf).lexically_normal().string();
  if (j.contains("floating_base")) {
    if (!j["floating_base"].is_boolean()) r.Fail("floating_base", "must be true or false");
    // A free-floating robot planned with the hand task alone would float to the grasp: it needs
    // its feet held and its balance kept, tasks a description cannot state yet.
    if (j["floating_base"].get<bool>()) {
      r.Fail("floating_base", "a floating-base robot (feet and balance to hold) cannot be described yet; "
                              "the paper-basket scenario has the humanoid");
    }
  }
  const Json& hand = r.Field(j, "hand", "the file");
  r.OnlyKeys(hand, "hand", {"root_link", "palm_link", "finger_joint", "palm_contact_link", "grasp_centre_m", "grasp_axis"});
  robot.hand_root_link = r.String(hand, "root_link", "hand");
  robot.palm_link = r.String(hand, "palm_link", "hand");
  robot.finger_joint = r.String(hand, "finger_joint", "hand");
  robot.palm_contact_link = r.String(hand, "palm_contact_link", "hand");
  robot.grasp_centre_P = r.Vector(r.Field(hand, "grasp_centre_m", "hand"), "hand.grasp_centre_m");
  if (!(robot.grasp_centre_P.norm() <= 1.0)) r.Fail("hand.grasp_centre_m", "must be within 1 m of the palm frame");
  robot.grasp_axis_P = r.Vector(r.Field(hand, "grasp_axis", "hand"), "hand.grasp_axis");
  robot.grasp_axis_P = robot.grasp_axis_P.stableNormalized();  // (a huge vector's norm overflows)
  if (!(robot.grasp_axis_P.allFinite() && robot.grasp_axis_P.norm() > 0.5)) r.Fail("hand.grasp_axis", "must not be zero");
  if (j.contains("start")) {
    const Json& start = j["start"];
    if (!start.is_object()) r.Fail("start", "must be an object of joint: value");
    for (auto it = start.begin(); it != start.end(); ++it) {
      robot.start.emplace_back(it.key(), r.Number(it.value(), "start." + it.key()));
    }
  }
  if (j.contains("camera")) {
    const Json& camera = j["camera"];
    r.OnlyKeys(camera, "camera", {"parent", "xyz", "rpy"});
    if (camera.contains("parent")) robot.camera_parent = r.String(camera, "parent", "camera");
    const Eigen::Vector3d xyz = camera.contains("xyz") ? r.Vector(camera["xyz"], "camera.xyz") : Eigen::Vector3d::Zero();
    const Eigen::Vector3d rpy = camera.contains("rpy") ? r.Vector(camera["rpy"], "camera.rpy") : Eigen::Vector3d::Zero();
    if (!(xyz.cwiseAbs().maxCoeff() <= 100.0)) r.Fail("camera.xyz", "must be within 100 m of the camera's parent");
    if (!(rpy.cwiseAbs().maxCoeff() <= 2.0 * M_PI + 1e-9)) r.Fail("camera.rpy", "must be angles within ±2π rad");
    robot.X_PC = PoseFromXyzRpy(xyz, rpy);
  }
  const Json& collision = r.Field(j, "collision", "the file");
  r.OnlyKeys(collision, "collision", {"object", "table", "self"});
  auto links = [&](const char* key, std::vector<LinkClearance>* out) {
    if (!collision.contains(key)) return;
    const std::string where = std::string("collision.") + key;
    if (!collision[key].is_array()) r.Fail(where, "must be an array of [link, clearance_m]");
    for (size_t i = 0; i < collision[key].size(); ++i) {
      const Json& e = collision[key][i];
      const std::string at = where + "[" + std::to_string(i) + "]";
      if (!e.is_array() || e.size() != 2 || !e[0].is_string()) r.Fail(at, "must be [link, clearance_m]");
      out->push_back({e[0].get<std::string>(), r.Clearance(e[1], at + "[1]")});
    }
  };
  links("object", &robot.object_links);
  links("table", &robot.table_links);
  if (robot.object_links.empty()) r.Fail("collision.object", "names no link: the hand's links must keep a clearance from the object");
  if (collision.contains("self")) {
    if (!collision["self"].is_array()) r.Fail("collision.self", "must be an array of [link, link, clearance_m]");
    for (size_t i = 0; i < collision["self"].size(); ++i) {
      const Json& e = collision["self"][i];
      const std::string at = "collision.self[" + std::to_string(i) + "]";
      if (!e.is_array() || e.size() != 3 || !e[0].is_string() || !e[1].is_string()) {
        r.Fail(at, "must be [link, link, clearance_m]");
      }
      robot.self_pairs.push_back({e[0].get<std::string>(), e[1].get<std::string>(), r.Clearance(e[2], at + "[2]")});
    }
  }
  // The names against the URDF, now, so that a broken file fails when it is loaded.
  CheckNames(robot, MakeRobotModel(robot));
  robot.digest = Digest({path, robot.urdf});
  return robot;
}

KinematicModel MakeRobotModel(const RobotDescription& robot) {
  ModelBuilder builder;
  AddRobot(robot, &builder);
  return std::move(builder).Build();
}

Eigen::VectorXd RobotStart(const RobotDescription& robot, const KinematicModel& m) {
  Eigen::VectorXd q = m.NeutralConfiguration();
  for (const auto& [joint, value] : robot.start) {
    const int dof = m.FindDof(joint);
    FG_THROW_UNLESS(dof >= 0, "robot description ", robot.file, ": start joint \"", joint, "\" is no moving joint");
    q[dof] = value;
  }
  return q.cwiseMax(m.lower_limits()).cwiseMin(m.upper_limits());
}

Scenario MakeRobotScenario(const RobotDescription& robot, const PerceivedScene& scene) {
  FG_THROW_UNLESS(!scene.object_shapes.empty(), "the perceived scene has no object shape");
  Scenario s;
  s.name = "perceived";
  s.placement = scene.object_signature.empty() ? "object" : scene.object_signature;
  ModelBuilder builder;
  AddRobot(robot, &builder);
  const int robot_root = builder.num_bodies() > 1 ? 1 : 0;  // the URDF's first body below the world
  if (scene.has_table) {
    Body table = MakeFixedBody("table", 0, Eigen::Isometry3d::Identity(), {scene.table});
    table.collision.back().name = "table";
    builder.AddBody(std::move(table));
  }
  Body object = MakeFixedBody("object", 0, scene.X_WO, scene.object_shapes);
  object.mass = 0.1;
  builder.AddBody(std::move(object));
  // The frame the grasp axis is measured in, turned like the reach from the robot's base to
  // the object (GraspAxisFrame).
  // The base is fixed to the world (a floating base is refused): the URDF's root body stands
  // at its joint frame.
  Eigen::Vector3d reach_W = Eigen::Vector3d::UnitX();  // horizontal, unit
  Eigen::Vector3d reach = scene.X_WO.translation() - builder.body(robot_root).X_PJ.translation();
  reach.z() = 0.0;
  if (reach.norm() > 1e-6) reach_W = reach.normalized();
  builder.AddBody(GraspAxisFrame("object_axis_frame", scene.X_WO.translation(), std::atan2(reach_W.y(), reach_W.x())));
  s.model = std::move(builder).Build();
  const KinematicModel& m = s.model;
  CheckNames(robot, m);
  s.robot_urdfs = {robot.urdf};
  s.q_start = RobotStart(robot, m);
  s.hand = m.BodyIndex(robot.palm_link);
  s.object = m.BodyIndex("object");
  s.object_bodies = {s.object};
  s.finger_dofs = {m.DofIndex(robot.finger_joint)};
  s.inverse_weights = Eigen::VectorXd::Ones(m.num_dofs());
  for (const int f : s.finger_dofs) s.inverse_weights[f] = 0.0;
  s.task = TaskVector(m, {TaskElement::Position("hand_position", s.hand, s.object, robot.grasp_centre_P),
                          TaskElement::AxisPolar("hand_axis", s.hand, robot.grasp_axis_P,
                                                 m.BodyIndex("object_axis_frame"))});
  auto pair = [&](const std::string& a, const std::string& b, double clearance) {
    CollisionPair p;
    p.body_a = m.BodyIndex(a);
    p.body_b = m.BodyIndex(b);
    p.threshold_m = clearance;
    p.name = a + "/" + b;
    s.pairs.push_back(p);
  };
  for (const LinkClearance& l : robot.object_links) pair(l.link, "object", l.clearance_m);
  if (scene.has_table) {
    for (const LinkClearance& l : robot.table_links) pair(l.link, "table", l.clearance_m);
  }
  for (const SelfPair& p : robot.self_pairs) pair(p.link_a, p.link_b, p.clearance_m);
  s.collision = std::make_shared<const CollisionModel>(m, s.pairs);
  s.grasp_hand = {robot.name + "_hand", robot.urdf, robot.hand_root_link, robot.palm_link, robot.finger_joint,
                  robot.palm_contact_link};
  // The reference grasp (a plan without the task map): onto the object's centre along the
  // reach, the grasp axis horizontal across it.
  s.reference_grasp.p_O = Eigen::Vector3d::Zero();
  s.reference_grasp.approach_W = reach_W;
  s.reference_grasp.axis_W = Eigen::Vector3d::UnitZ().cross(reach_W);
  return s;
}

}  // namespace fg::models
