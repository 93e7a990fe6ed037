<?xml version="1.0"?>
<!--
  fluentgrasp basket (written for the fluentgrasp project): the paper's basket with a U-shaped handle.
  Root link "basket": origin at the centre of the bottom face, on the support surface, z up.
  Open box 0.30 (x) x 0.20 (y) x 0.12 m (height), five plates 5 mm thick:
   - bottom 0.30 x 0.20 x 0.005 (z 0..0.005);
   - long walls wall_left (+y) / wall_right (-y): 0.30 x 0.005 x 0.115 at y = +-0.0975, z 0.005..0.12;
   - short walls wall_front (+x) / wall_back (-x): 0.005 x 0.19 x 0.115 at x = +-0.1475, z 0.005..0.12.
  U-shaped handle spanning the basket's short (y) axis over the middle (x = 0), bars r 0.012
  whose collisions are capsules (collision names "capsule_<link>": the sphere-swept segment of
  the cylinder's axis, the paper's primitive and the fast analytic distance path); link frames are parallel to the
  basket frame with their origins at the bar centres:
   - handle_left: vertical bar, axis x = 0, y = +0.10, from the rim z = 0.12 to z = 0.30 (origin z 0.21);
   - handle_right: vertical bar, axis x = 0, y = -0.10, from z = 0.12 to z = 0.30 (origin z 0.21);
   - handle_top: horizontal bar along y from y = -0.10 to +0.10 at z = 0.30 (origin (0, 0, 0.30)),
     i.e. joining the upper ends of the side bars; highest point of the handle z = 0.312.
  Mass 0.80 kg (basket 0.62 kg, side bars 0.055 kg each, top bar 0.07 kg).
-->
<robot name="basket">

  <material name="wicker"><color rgba="0.76 0.6 0.38 1"/></material>
  <material name="handle"><color rgba="0.35 0.22 0.12 1"/></material>
  <!-- root: origin at the centre of the basket's bottom face (on the support surface) -->
  <link name="basket">
    <inertial>
      <origin xyz="0 0 0.0416546"/>
      <mass value="0.62"/>
      <inertia ixx="0.00449769" ixy="0" ixz="0" iyy="0.0078393" iyz="0" izz="0.0104322"/>
    </inertial>
    <visual name="bottom">
      <origin xyz="0 0 0.0025"/>
      <geometry>
        <box size="0.3 0.2 0.005"/>
      </geometry>
      <material name="wicker"/>
    </visual>
    <visual name="wall_left">
      <origin xyz="0 0.0975 0.0625"/>
      <geometry>
        <box size="0.3 0.005 0.115"/>
      </geometry>
      <material name="wicker"/>
    </visual>
    <visual name="wall_right">
      <origin xyz="0 -0.0975 0.0625"/>
      <geometry>
        <box size="0.3 0.005 0.115"/>
      </geometry>
      <material name="wicker"/>
    </visual>
    <visual name="wall_front">
      <origin xyz="0.1475 0 0.0625"/>
      <geometry>
        <box size="0.005 0.19 0.115"/>
      </geometry>
      <material name="wicker"/>
    </visual>
    <visual name="wall_back">
      <origin xyz="-0.1475 0 0.0625"/>
      <geometry>
        <box size="0.005 0.19 0.115"/>
      </geometry>
      <material name="wicker"/>
    </visual>
    <collision name="bottom">
      <origin xyz="0 0 0.0025"/>
      <geometry>
        <box size="0.3 0.2 0.005"/>
      </geometry>
    </collision>
    <collision name="wall_left">
      <origin xyz="0 0.0975 0.0625"/>
      <geometry>
        <box size="0.3 0.005 0.115"/>
      </geometry>
    </collision>
    <collision name="wall_right">
      <origin xyz="0 -0.0975 0.0625"/>
      <geometry>
        <box size="0.3 0.005 0.115"/>
      </geometry>
    </collision>
    <collision name="wall_front">
      <origin xyz="0.1475 0 0.0625"/>
      <geometry>
        <box size="0.005 0.19 0.115"/>
      </geometry>
    </collision>
    <collision name="wall_back">
      <origin xyz="-0.1475 0 0.0625"/>
      <geometry>
        <box size="0.005 0.19 0.115"/>
      </geometry>
    </collision>
  </link>
  <joint name="handle_left_joint" type="fixed">
    <parent link="basket"/>
    <child link="handle_left"/>
    <origin xyz="0 0.1 0.21"/>
  </joint>
  <!-- left side bar: vertical cylinder r 0.012 from z 0.12 to 0.30, frame at its centre -->
  <link name="handle_left">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="0.00015048" ixy="0" ixz="0" iyy="0.00015048" iyz="0" izz="3.96e-06"/>
    </inertial>
    <visual name="handle_left">
      <origin xyz="0 0 0"/>
      <geometry>
        <cylinder radius="0.012" length="0.18"/>
      </geometry>
      <material name="handle"/>
    </visual>
    <collision name="capsule_handle_left">
      <origin xyz="0 0 0"/>
      <geometry>
        <cylinder radius="0.012" length="0.18"/>
      </geometry>
    </collision>
  </link>
  <joint name="handle_right_joint" type="fixed">
    <parent link="basket"/>
    <child link="handle_right"/>
    <origin xyz="0 -0.1 0.21"/>
  </joint>
  <!-- right side bar: vertical cylinder r 0.012 from z 0.12 to 0.30, frame at its centre -->
  <link name="handle_right">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.055"/>
      <inertia ixx="0.00015048" ixy="0" ixz="0" iyy="0.00015048" iyz="0" izz="3.96e-06"/>
    </inertial>
    <visual name="handle_right">
      <origin xyz="0 0 0"/>
      <geometry>
        <cylinder radius="0.012" length="0.18"/>
      </geometry>
      <material name="handle"/>
    </visual>
    <collision name="capsule_handle_right">
      <origin xyz="0 0 0"/>
      <geometry>
        <cylinder radius="0.012" length="0.18"/>
      </geometry>
    </collision>
  </link>
  <joint name="handle_top_joint" type="fixed">
    <parent link="basket"/>
    <child link="handle_top"/>
    <origin xyz="0 0 0.3"/>
  </joint>
  <!-- top bar: cylinder r 0.012 along y, y -0.10..0.10 at z 0.30, frame at its centre -->
  <link name="handle_top">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="0.000235853" ixy="0" ixz="0" iyy="5.04e-06" iyz="0" izz="0.000235853"/>
    </inertial>
    <visual name="handle_top">
      <origin xyz="0 0 0" rpy="1.57079633 0 0"/>
      <geometry>
        <cylinder radius="0.012" length="0.2"/>
      </geometry>
      <material name="handle"/>
    </visual>
    <collision name="capsule_handle_top">
      <origin xyz="0 0 0" rpy="1.57079633 0 0"/>
      <geometry>
        <cylinder radius="0.012" length="0.2"/>
      </geometry>
    </collision>
  </link>

</robot>
