// Loading every shipped model, URDFs as users bring them (meshes, package:// and relative
// paths, mimic chains), and every broken-file case with an error naming file, element, problem.

#include "fg/models/urdf_loader.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "fg/models/error.h"
#include "fg/models/kinematics.h"

namespace fg::models {
namespace {

const std::string kData = FG_TESTS_DATA_DIR;

UrdfOptions TestPackages() {
  UrdfOptions options;
  options.package_dirs["fg_test"] = kData;
  return options;
}

// Loads `file` expecting an InputError whose message contains every one of `parts`.
void ExpectLoadError(const std::string& file, const std::vector<std::string>& parts,
                     const UrdfOptions& options = TestPackages()) {
  try {
    LoadUrdf(file, options);
    FAIL() << file << " loaded without error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    for (const std::string& part : parts) {
      EXPECT_NE(what.find(part), std::string::npos)
          << "message \"" << what << "\" does not mention \"" << part << "\"";
    }
  }
}

// A long chain loads in a time proportional to its length (the loop check walked up from every
// link, scanning every joint at each step: 2000 links took over 30 s), and more links than
// fluentgrasp loads are refused naming the count.
TEST(UrdfLoaderTest, LongChainsLoadAndHugeTreesAreRefused) {
  auto chain = [](int links) {
    std::string urdf = "<robot name=\"chain\">\n";
    for (int i = 0; i < links; ++i) urdf += "<link name=\"l" + std::to_string(i) + "\"/>\n";
    for (int i = 1; i < links; ++i) {
      urdf += "<joint name=\"j" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"l" + std::to_string(i - 1) +
              "\"/><child link=\"l" + std::to_string(i) +
              "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
    }
    const std::string path = ::testing::TempDir() + "fg_chain_" + std::to_string(links) + ".urdf";
    std::ofstream(path) << urdf << "</robot>\n";
    return path;
  };
  const KinematicModel model = LoadUrdf(chain(2000));
  EXPECT_EQ(model.num_dofs(), 1999);
  ExpectLoadError(chain(4097), {"4097 links", "more than the 4096"});
}

// The ROS convention of a root link "world" (no mass, no shapes) fixing the robot: it is the
// model's world, its child hangs from it by its own joint; a link named like a body the model
// has already is refused naming it (it was "duplicate body name").
TEST(UrdfLoaderTest, RootLinkWorldIsTheWorldAndNameClashesAreNamed) {
  const std::string path = ::testing::TempDir() + "fg_world_root.urdf";
  std::ofstream(path) << R"(<robot name="fixed_arm">
  <link name="world"/>
  <link name="base"/>
  <link name="upper"/>
  <joint name="bolted" type="fixed"><parent link="world"/><child link="base"/><origin xyz="0.5 0 0.2"/></joint>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)";
  const KinematicModel model = LoadUrdf(path);
  EXPECT_EQ(model.num_dofs(), 1);
  const int base = model.FindBody("base");
  ASSERT_GT(base, 0);
  EXPECT_EQ(model.body(base).parent, 0) << "base hangs from the world";
  KinematicState state(model);
  state.Update(Eigen::VectorXd::Zero(1));
  EXPECT_TRUE(state.X_WB(base).translation().isApprox(Eigen::Vector3d(0.5, 0, 0.2)));
  const std::string clash = ::testing::TempDir() + "fg_world_clash.urdf";
  std::ofstream(clash) << R"(<robot name="clash">
  <link name="base"/>
  <link name="world"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="fixed"><parent link="base"/><child link="world"/></joint>
</robot>)";
  ExpectLoadError(clash, {"<link name=\"world\"> is named like the body \"world\"", "prefix"});
}

// Values a URDF may hold that no robot has are refused at load, naming the link or joint: a
// mesh vertex that is not finite, a mesh scaled by 0 or beyond ±1000, joint limits beyond ±1e6,
// an axis too large to normalize.
TEST(UrdfLoaderTest, MeshesScalesLimitsAndAxesBeyondSenseAreRefused) {
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + "fg_nan.obj") << "v nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
  std::ofstream(dir + "fg_tetra.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
  auto urdf = [&](const std::string& name, const std::string& mesh, const std::string& scale, const std::string& limit,
                  const std::string& axis) {
    const std::string path = dir + "fg_" + name + ".urdf";
    std::ofstream(path) << "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"><collision><geometry><mesh filename=\"" +
                               mesh + "\" scale=\"" + scale + "\"/></geometry></collision></link>"
                           "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"" +
                               axis + "\"/><limit lower=\"-" + limit + "\" upper=\"" + limit +
                               "\" effort=\"1\" velocity=\"1\"/></joint></robot>";
    return path;
  };
  EXPECT_NO_THROW(LoadUrdf(urdf("fine", "fg_tetra.obj", "1 1 1", "1", "0 0 1")));
  ExpectLoadError(urdf("nan", "fg_nan.obj", "1 1 1", "1", "0 0 1"), {"<link name=\"b\">", "vertex 0 that is not finite"});
  ExpectLoadError(urdf("flat", "fg_tetra.obj", "0 0 0", "1", "0 0 1"), {"<link name=\"b\">", "scale (0, 0, 0)"});
  ExpectLoadError(urdf("huge", "fg_tetra.obj", "1e300 1 1", "1", "0 0 1"), {"within ±1000"});
  ExpectLoadError(urdf("limits", "fg_tetra.obj", "1 1 1", "1e308", "0 0 1"), {"<joint name=\"j\">", "beyond ±1e6"});
  ExpectLoadError(urdf("axis", "fg_tetra.obj", "1 1 1", "1", "1e200 1e200 0"), {"<joint name=\"j\">", "<axis>"});
}

TEST(UrdfLoaderTest, HumanoidHasThePapersStructure) {
  UrdfOptions options;
  options.floating_base = true;
  const KinematicModel model = LoadUrdf(ModelPath("humanoid"), options);
  // floating base 6 + legs 2×6 + arms 2×5 + head 2 + one coupled finger DoF per hand
  EXPECT_EQ(model.num_dofs(), 6 + 12 + 10 + 2 + 2);
  EXPECT_EQ(model.num_mimic_joints(), 2 * 5);
  EXPECT_GT(model.total_mass(), 45.0);
  EXPECT_LT(model.total_mass(), 55.0);
  for (const char* name : {"torso", "r_palm", "l_palm", "r_sole", "l_sole", "camera", "head",
                           "r_thumb_distal", "r_index_distal", "r_middle_distal"}) {
    EXPECT_GE(model.FindBody(name), 0) << name;
  }
  for (const char* name : {"base_x", "base_roll", "r_shoulder_pitch", "l_knee_pitch",
                           "head_pan", "head_tilt", "r_index_proximal_joint"}) {
    EXPECT_GE(model.FindDof(name), 0) << name;
  }
  EXPECT_EQ(model.FindDof("r_thumb_proximal_joint"), -1) << "mimic joints have no DoF of their own";
  int capsules = 0;
  for (const Body& b : model.bodies()) {
    for (const Shape& s : b.collision) capsules += s.type == ShapeType::kCapsule;
  }
  EXPECT_GE(capsules, 10);
  // Standing at zero: head above 1.1 m over the soles.
  KinematicState state(model);
  state.Update(model.NeutralConfiguration());
  const double height = state.X_WB(model.BodyIndex("head")).translation().z() -
                        state.X_WB(model.BodyIndex("r_sole")).translation().z();
  EXPECT_GT(height, 1.0);
  EXPECT_LT(height, 1.3);
}

TEST(UrdfLoaderTest, Arm7HasSevenJointsAndACoupledHand) {
  const KinematicModel model = LoadUrdf(ModelPath("arm7"));
  EXPECT_EQ(model.num_dofs(), 8);
  EXPECT_EQ(model.num_mimic_joints(), 5);
  for (int i = 1; i <= 7; ++i) EXPECT_GE(model.FindDof("joint" + std::to_string(i)), 0);
  EXPECT_GE(model.FindBody("palm"), 0);
}

TEST(UrdfLoaderTest, ObjectsAreRigidWithCollisionGeometry) {
  for (const char* name : {"table", "basket", "mug", "box", "cylinder"}) {
    const KinematicModel model = LoadUrdf(ModelPath(name));
    EXPECT_EQ(model.num_dofs(), 0) << name;
    EXPECT_GT(model.num_shapes(), 0) << name;
    EXPECT_GT(model.total_mass(), 0.0) << name;
  }
  const KinematicModel basket = LoadUrdf(ModelPath("basket"));
  for (const char* bar : {"handle_top", "handle_left", "handle_right"}) {
    EXPECT_GE(basket.FindBody(bar), 0) << bar;
  }
}

TEST(UrdfLoaderTest, SceneOfSeveralUrdfsWithPrefixAndPose) {
  ModelBuilder builder;
  UrdfOptions robot;
  robot.floating_base = true;
  AddUrdf(ModelPath("humanoid"), robot, &builder);
  UrdfOptions table;
  table.X_PR.translation() << 0.5, 0, 0;
  AddUrdf(ModelPath("table"), table, &builder);
  UrdfOptions second;
  second.prefix = "other_";
  second.X_PR.translation() << 0.5, 0.3, 0.7;
  AddUrdf(ModelPath("box"), second, &builder);
  AddUrdf(ModelPath("box"), UrdfOptions{}, &builder);
  const KinematicModel model = std::move(builder).Build();
  EXPECT_GE(model.FindBody("other_box"), 0);
  EXPECT_GE(model.FindBody("box"), 0);
  KinematicState state(model);
  EXPECT_TRUE(state.X_WB(model.BodyIndex("other_box"))
                  .translation()
                  .isApprox(Eigen::Vector3d(0.5, 0.3, 0.7)));
  // The same URDF twice without a prefix clashes, and the message says which name.
  ModelBuilder twice;
  AddUrdf(ModelPath("box"), UrdfOptions{}, &twice);
  try {
    AddUrdf(ModelPath("box"), UrdfOptions{}, &twice);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("box"), std::string::npos);
  }
}

TEST(UrdfLoaderTest, SubtreeOfALink) {
  UrdfOptions options;
  options.floating_base = true;
  options.root_link = "r_hand";
  const KinematicModel hand = LoadUrdf(ModelPath("humanoid"), options);
  EXPECT_EQ(hand.num_dofs(), 6 + 1);  // the floating base and the coupled finger DoF
  EXPECT_EQ(hand.num_mimic_joints(), 5);
  EXPECT_GE(hand.FindBody("r_palm"), 0);
  EXPECT_EQ(hand.FindBody("torso"), -1);
  options.root_link = "no_such_link";
  try {
    LoadUrdf(ModelPath("humanoid"), options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_link"), std::string::npos);
  }
}

TEST(UrdfLoaderTest, MeshesFromPackageAndRelativePaths) {
  const KinematicModel model = LoadUrdf(kData + "/urdf/mesh_robot.urdf", TestPackages());
  int meshes = 0;
  size_t triangles = 0;
  for (const Body& b : model.bodies()) {
    for (const Shape& s : b.collision) {
      if (s.type != ShapeType::kMesh) continue;
      ++meshes;
      ASSERT_NE(s.mesh, nullptr);
      triangles += s.mesh->triangles.size();
      for (const Eigen::Vector3i& t : s.mesh->triangles) {
        ASSERT_LT(t.maxCoeff(), static_cast<int>(s.mesh->vertices.size()));
      }
    }
  }
  EXPECT_EQ(meshes, 4);  // STL, OBJ, DAE (scaled), STL (scaled)
  EXPECT_EQ(triangles, 12u + 4u + 8u + 12u);
  EXPECT_EQ(model.num_dofs(), 3);
}

TEST(UrdfLoaderTest, PackageSearchPathAndEnvironment) {
  UrdfOptions options;
  options.package_search_path = {kData + "/.."};  // …/tests/fg_test does not exist
  ExpectLoadError(kData + "/urdf/mesh_robot.urdf", {"mesh_robot.urdf", "fg_test", "not found"},
                  options);
  // A search path holding a directory named after the package resolves it.
  UrdfOptions found;
  found.package_search_path = {kData + "/packages"};
  EXPECT_NO_THROW(LoadUrdf(kData + "/urdf/mesh_robot.urdf", found));
}

TEST(UrdfLoaderTest, MimicChainAndJointTypes) {
  const KinematicModel model = LoadUrdf(kData + "/urdf/mimic_chain.urdf", TestPackages());
  EXPECT_EQ(model.num_mimic_joints(), 1);
  bool continuous = false, prismatic = false, fixed = false, mimic = false;
  for (const Body& b : model.bodies()) {
    continuous |= b.joint_type == JointType::kContinuous;
    prismatic |= b.joint_type == JointType::kPrismatic;
    fixed |= b.joint_type == JointType::kFixed && b.parent > 0;
    if (b.dof >= 0 && b.multiplier != 1.0) {
      mimic = true;
      EXPECT_DOUBLE_EQ(b.multiplier, -0.5);
      EXPECT_DOUBLE_EQ(b.offset, 0.1);
    }
  }
  EXPECT_TRUE(continuous && prismatic && fixed && mimic);
  for (const Dof& d : model.dofs()) {
    if (model.body(d.body).joint_type == JointType::kContinuous) {
      EXPECT_FALSE(d.limited);
    }
  }
}

TEST(UrdfLoaderTest, MissingFile) {
  ExpectLoadError(kData + "/urdf/no_such_robot.urdf", {"no_such_robot.urdf", "no such file"});
}

TEST(UrdfLoaderTest, MalformedXml) {
  ExpectLoadError(kData + "/urdf/malformed.urdf", {"malformed.urdf", "malformed XML", "line"});
}

TEST(UrdfLoaderTest, UnknownJointType) {
  ExpectLoadError(kData + "/urdf/unknown_joint_type.urdf",
                  {"unknown_joint_type.urdf", "<joint", "unknown type", "screw"});
}

TEST(UrdfLoaderTest, MissingMesh) {
  ExpectLoadError(kData + "/urdf/missing_mesh.urdf",
                  {"missing_mesh.urdf", "<link", "does_not_exist.stl", "not found"});
}

TEST(UrdfLoaderTest, Loop) {
  ExpectLoadError(kData + "/urdf/loop.urdf", {"loop.urdf", "loop"});
}

TEST(UrdfLoaderTest, NoSingleRoot) {
  ExpectLoadError(kData + "/urdf/no_root.urdf", {"no_root.urdf", "root links"});
}

TEST(UrdfLoaderTest, NoLinks) {
  ExpectLoadError(kData + "/urdf/empty_robot.urdf", {"empty_robot.urdf", "no <link>"});
}

TEST(UrdfLoaderTest, MimicOfMissingJoint) {
  const std::string xml = R"(<robot name="r">
    <link name="a"/><link name="b"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="ghost"/></joint>
  </robot>)";
  ModelBuilder builder;
  try {
    AddUrdfString(xml, "inline.urdf", ".", UrdfOptions{}, &builder);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ghost"), std::string::npos) << e.what();
  }
}

// Values urdfdom cannot read (it logs an error and returns the model without the element):
// refused naming the link, not loaded without its mass and shapes.
TEST(UrdfLoaderTest, UnreadableValuesAreRefusedNotDropped) {
  for (const auto& [value, shown] : {std::pair{std::string("nan"), std::string("nan")},
                                     std::pair{std::string("heavy"), std::string("heavy")},
                                     std::pair{std::string("1e999"), std::string("1e999")}}) {
    const std::string xml = R"(<robot name="r"><link name="base"><inertial><mass value=")" + value +
                            R"("/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
      <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link></robot>)";
    ModelBuilder builder;
    try {
      AddUrdfString(xml, "inline.urdf", ".", UrdfOptions{}, &builder);
      ADD_FAILURE() << "mass " << value << " loaded";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("inline.urdf"), std::string::npos) << m;
      EXPECT_NE(m.find(shown), std::string::npos) << m;
      EXPECT_NE(m.find("base"), std::string::npos) << m;
    }
  }
}

TEST(UrdfLoaderTest, UnknownModelNameListsKnownOnes) {
  try {
    ModelPath("robot9000");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("humanoid"), std::string::npos);
  }
}

}  // namespace
}  // namespace fg::models
