// Robot description files: the shipped arm7 description loads and makes the scenario the
// built-in arm7 one is (task, start, pairs), and every kind of broken file is refused with an
// error naming the file and what is wrong.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

#include <functional>

#include "fg/models/error.h"
#include "fg/models/robot_description.h"
#include "fg/models/urdf_loader.h"

namespace fg::models {
namespace {

const std::string kArm7 = std::string(FG_ROBOTS_DIR) + "/arm7.json";

PerceivedScene BoxOnTable() {
  PerceivedScene scene;
  scene.object_shapes = {Shape::Box(Eigen::Vector3d(0.06, 0.10, 0.16))};
  scene.X_WO.translation() << 0.52, -0.05, 0.68;
  scene.has_table = true;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  X_WT.translation() << 0.63, 0.0, 0.58;
  scene.table = Shape::Box(Eigen::Vector3d(0.8, 1.2, 0.04), X_WT);
  scene.object_signature = "box:60x100x160@10mm";
  return scene;
}

TEST(RobotDescriptionTest, Arm7DescriptionMakesTheArm7Scenario) {
  const RobotDescription robot = LoadRobotDescription(kArm7);
  EXPECT_EQ(robot.name, "arm7");
  EXPECT_TRUE(std::filesystem::exists(robot.urdf)) << robot.urdf;
  const Scenario s = MakeRobotScenario(robot, BoxOnTable());
  EXPECT_EQ(s.name, "perceived");
  EXPECT_EQ(s.placement, "box:60x100x160@10mm");
  EXPECT_EQ(s.task.dim(), 5);
  EXPECT_EQ(s.task.FindElement("hand_position"), 0);
  EXPECT_EQ(s.task.FindElement("hand_axis"), 1);
  EXPECT_EQ(s.pairs.size(), robot.object_links.size() + robot.table_links.size() + robot.self_pairs.size());
  ASSERT_NE(s.collision, nullptr);
  EXPECT_EQ(s.model.body(s.object).name, "object");
  EXPECT_GE(s.model.FindBody("camera"), 0);
  EXPECT_GE(s.model.FindBody("table"), 0);
  ASSERT_EQ(s.finger_dofs.size(), 1u);
  EXPECT_EQ(s.inverse_weights[s.finger_dofs[0]], 0.0);
  EXPECT_EQ(s.grasp_hand.name, "arm7_hand");
  // The built-in arm7 scenario's start posture, joint for joint.
  const Scenario builtin = MakeArm7Scenario("box", "near");
  for (const Dof& d : builtin.model.dofs()) {
    const int i = s.model.FindDof(d.name);
    ASSERT_GE(i, 0) << d.name;
    EXPECT_NEAR(s.q_start[i], builtin.q_start[builtin.model.DofIndex(d.name)], 1e-6) << d.name;
  }
  // Without a table there are no table pairs.
  PerceivedScene bare = BoxOnTable();
  bare.has_table = false;
  EXPECT_EQ(MakeRobotScenario(robot, bare).pairs.size(), robot.object_links.size() + robot.self_pairs.size());
  bare.object_shapes.clear();
  EXPECT_THROW(MakeRobotScenario(robot, bare), InputError);
}

// Writes `text` to a temporary file next to nothing else; removed by the caller's scope.
struct TempFile {
  explicit TempFile(const std::string& text) {
    path = (std::filesystem::temp_directory_path() / ("fg_robot_" + std::to_string(getpid()) + "_" +
                                                      std::to_string(counter++) + ".json")).string();
    std::ofstream(path) << text;
  }
  ~TempFile() { std::filesystem::remove(path); }
  std::string path;
  static inline int counter = 0;
};

std::string ErrorOf(const std::string& text) {
  TempFile file(text);
  try {
    LoadRobotDescription(file.path);
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.path), std::string::npos) << what;  // names the file
    return what;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

// The arm7 description with one line replaced.
std::string Arm7With(const std::string& from, const std::string& to) {
  std::ifstream in(kArm7);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  // Relative paths are relative to the file: the temporary one is elsewhere.
  const size_t urdf = text.find("\"../../models/urdf/arm7.urdf\"");
  if (urdf != std::string::npos) text.replace(urdf, 29, "\"" + ModelPath("arm7") + "\"");
  return text;
}

// A FIFO or a device named as a description, as its URDF, or as a mesh the URDF names: refused,
// naming it (a FIFO blocked the reader until a writer came, /dev/zero read until memory ran out).
TEST(RobotDescriptionTest, FifosAndDevicesAreRefusedNotRead) {
  const std::string fifo = (std::filesystem::temp_directory_path() / ("fg_fifo_" + std::to_string(getpid()))).string();
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto error_of = [](const std::function<void()>& load) {
    try {
      load();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string description = error_of([&] { LoadRobotDescription(fifo); });
  EXPECT_NE(description.find(fifo + ": cannot be read: it is not a regular file"), std::string::npos) << description;
  const std::string urdf = error_of([&] { LoadUrdf(fifo); });
  EXPECT_NE(urdf.find(fifo + ": cannot be read as a URDF file: it is not a regular file"), std::string::npos) << urdf;
  const std::string zero = error_of([&] { LoadUrdf("/dev/zero"); });
  EXPECT_NE(zero.find("/dev/zero: cannot be read as a URDF file: it is not a regular file"), std::string::npos) << zero;
  const std::string described = error_of([&] {
    LoadRobotDescription(TempFile(Arm7With("\"urdf\": \"../../models/urdf/arm7.urdf\"", "\"urdf\": \"" + fifo + "\"")).path);
  });
  EXPECT_NE(described.find("not a regular file"), std::string::npos) << described;
  // A mesh: the URDF's only link's collision mesh is the FIFO.
  const std::string urdf_file = fifo + ".urdf";
  std::ofstream(urdf_file) << "<robot name=\"r\"><link name=\"a\"><collision><geometry><mesh filename=\"" << fifo
                           << "\"/></geometry></collision></link></robot>";
  const std::string mesh = error_of([&] { LoadUrdf(urdf_file); });
  std::filesystem::remove(urdf_file);
  EXPECT_NE(mesh.find("not a regular file"), std::string::npos) << mesh;
  std::filesystem::remove(fifo);
}

TEST(RobotDescriptionTest, BrokenFilesAreRefusedNamingTheProblem) {
  EXPECT_NE(ErrorOf(Arm7With("\"name\": \"arm7\",", "\"name\": \"arm7\"")).find("not JSON"), std::string::npos);
  EXPECT_NE(ErrorOf(Arm7With("\"collision\"", "\"colision\"")).find("unknown key \"colision\""), std::string::npos);
  EXPECT_NE(ErrorOf(Arm7With("\"palm_link\": \"palm\"", "\"palm_link\": \"paml\"")).find("\"paml\" is no link"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Arm7With("\"finger_joint\": \"finger_1_proximal_joint\",", "")).find("missing \"finger_joint\""),
            std::string::npos);
  EXPECT_NE(ErrorOf(Arm7With("\"joint2\": -0.3", "\"joint22\": -0.3")).find("start joint \"joint22\""),
            std::string::npos);
  EXPECT_NE(ErrorOf(Arm7With("[\"link3\", 0.05]", "[\"link3\", -0.05]")).find("clearance must be in"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Arm7With("\"grasp_axis\": [0.0, 1.0, 0.0]", "\"grasp_axis\": [0.0, 0.0, 0.0]")).find("must not be zero"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Arm7With("\"parent\": \"world\"", "\"parent\": \"moon\"")).find("camera.parent \"moon\""),
            std::string::npos);
  const std::string no_urdf = ErrorOf(Arm7With("\"urdf\": \"../../models/urdf/arm7.urdf\"", "\"urdf\": \"/nonexistent/robot.urdf\""));
  EXPECT_NE(no_urdf.find("/nonexistent/robot.urdf"), std::string::npos) << no_urdf;
  EXPECT_NE(ErrorOf(Arm7With("\"floating_base\": false", "\"floating_base\": true")).find("floating-base robot"),
            std::string::npos);
  // A start outside the joint's limits is refused, not clamped into them.
  const std::string outside = ErrorOf(Arm7With("\"joint2\": -0.3", "\"joint2\": 100"));
  EXPECT_NE(outside.find("start.joint2 = 100 is outside the joint's limits"), std::string::npos) << outside;
  // A number beyond double's range names the file.
  const std::string overflow = ErrorOf(Arm7With("\"joint2\": -0.3", "\"joint2\": 1e999"));
  EXPECT_NE(overflow.find("robot description"), std::string::npos) << overflow;
  EXPECT_NE(overflow.find("not JSON"), std::string::npos) << overflow;
  EXPECT_THROW(LoadRobotDescription("/nonexistent/robot.json"), InputError);
  // Found at load, naming the field (they failed every plan later, naming neither file nor field):
  // a link paired with itself, a link without shapes in a pair, values beyond sense.
  const std::string self = ErrorOf(Arm7With("[\"link6\", \"base_link\", 0.03]", "[\"link6\", \"link6\", 0.03]"));
  EXPECT_NE(self.find("collision.self[3] pairs link \"link6\" with itself"), std::string::npos) << self;
  const std::string bare = ErrorOf(Arm7With("[\"link7\", 0.01], [\"link6\", 0.01]]", "[\"link7\", 0.01], [\"palm\", 0.01]]"));
  EXPECT_NE(bare.find("collision.object[8] \"palm\" has no <collision> geometry"), std::string::npos) << bare;
  const std::string centre = ErrorOf(Arm7With("\"grasp_centre_m\": [0.0, 0.0, 0.04]", "\"grasp_centre_m\": [1e300, 0.0, 0.04]"));
  EXPECT_NE(centre.find("hand.grasp_centre_m: must be within 1 m"), std::string::npos) << centre;
  const std::string far = ErrorOf(Arm7With("\"xyz\": [0.55, -1.0, 1.35]", "\"xyz\": [0.55, -1.0, 1e300]"));
  EXPECT_NE(far.find("camera.xyz: must be within 100 m"), std::string::npos) << far;
  const std::string turned = ErrorOf(Arm7With("\"rpy\": [-2.1566980930970288, 0.0, 0.0]", "\"rpy\": [1e300, 0.0, 0.0]"));
  EXPECT_NE(turned.find("camera.rpy: must be angles"), std::string::npos) << turned;
}

}  // namespace
}  // namespace fg::models
