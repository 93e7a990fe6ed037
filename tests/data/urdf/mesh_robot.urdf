<?xml version="1.0"?>
<!--
  fluentgrasp loader test: mesh geometry. Four links (base_link and three moving links) in a chain of
  two revolute joints and one prismatic joint. Mesh files live in tests/data/meshes/; package
  "fg_test" maps to the directory tests/data, so package://fg_test/meshes/X = tests/data/meshes/X.
   - base_link: package://fg_test/meshes/cube.stl (0.1 m cube centred at the mesh origin), no scale
   - link1:     ../meshes/tetra.obj (path relative to this file's directory), no scale
   - link2:     package://fg_test/meshes/wedge.dae with scale="2 1 0.5" (0.2 x 0.1 x 0.05 m)
   - link3:     package://fg_test/meshes/cube.stl with scale="0.5 0.5 0.5" (0.05 m cube)
  Expected world-frame bounding boxes at joint zero (collision geometry):
   - base_link: x, y, z in [-0.05, 0.05]
   - link1 (frame at z 0.1):  x [0, 0.1], y [0, 0.1], z [0.1, 0.2]
   - link2 (frame at z 0.25): x [-0.1, 0.1], y [-0.05, 0.05], z [0.25, 0.30]
   - link3 (frame at z 0.35): x, y in [-0.025, 0.025], z [0.325, 0.375]
  Note: wedge.dae declares <up_axis>Z_UP</up_axis>, i.e. its vertices are already in the z-up link
  frame and must be used as they are. Assimp by default converts Z_UP assets to its y-up convention
  by a root-node rotation (x, y, z) -> (x, z, -y); a loader that applies node transforms must set
  AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION to get the boxes above.
-->
<robot name="mesh_robot">

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0016667" ixy="0" ixz="0" iyy="0.0016667" iyz="0" izz="0.0016667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://fg_test/meshes/cube.stl"/>
      </geometry>
    </visual>
    <collision name="base_cube">
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://fg_test/meshes/cube.stl"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="10" velocity="2"/>
  </joint>

  <link name="link1">
    <inertial>
      <!-- solid tetrahedron with legs a = 0.1: centroid (a/4, a/4, a/4); inertia about the
           centroid: diagonal 3 m a^2 / 40, products +m a^2 / 80 -->
      <origin xyz="0.025 0.025 0.025"/>
      <mass value="0.2"/>
      <inertia ixx="0.00015" ixy="2.5e-05" ixz="2.5e-05" iyy="0.00015" iyz="2.5e-05" izz="0.00015"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/tetra.obj"/>
      </geometry>
    </visual>
    <collision name="tetra">
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="../meshes/tetra.obj"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.15"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="2"/>
  </joint>

  <link name="link2">
    <inertial>
      <!-- approximated by a 0.2 x 0.1 x 0.05 box of 0.3 kg -->
      <origin xyz="-0.033 0 0.017"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003125" ixy="0" ixz="0" iyy="0.0010625" iyz="0" izz="0.00125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://fg_test/meshes/wedge.dae" scale="2 1 0.5"/>
      </geometry>
    </visual>
    <collision name="wedge">
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://fg_test/meshes/wedge.dae" scale="2 1 0.5"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint3" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.2" effort="50" velocity="0.5"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="4.1667e-05" ixy="0" ixz="0" iyy="4.1667e-05" iyz="0" izz="4.1667e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://fg_test/meshes/cube.stl" scale="0.5 0.5 0.5"/>
      </geometry>
    </visual>
    <collision name="small_cube">
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://fg_test/meshes/cube.stl" scale="0.5 0.5 0.5"/>
      </geometry>
    </collision>
  </link>

</robot>
