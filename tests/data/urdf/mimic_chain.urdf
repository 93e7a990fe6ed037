<?xml version="1.0"?>
<!--
  fluentgrasp loader test: joint types and mimic. A small chain
    base_link -continuous(z)-> link1 -revolute(y)-> link2 -prismatic(x)-> link3 -fixed-> tool
  plus a branch link2 -revolute(z, mimic)-> follower, where
    q(joint_mimic) = -0.5 * q(joint_revolute) + 0.1.
  Independent DoF: joint_continuous, joint_revolute, joint_prismatic (3); joint_mimic is driven.
  Expected frames at joint zero (all axes parallel to base_link except tool):
    link1 (0, 0, 0.1); link2 (0, 0, 0.3); link3 (0.1, 0, 0.3); tool (0.15, 0, 0.3) turned +90 deg
    about z; follower (0, 0.1, 0.3) turned by the mimic value 0.1 rad about z.
  Collision primitives: box, sphere, cylinder and a capsule (<collision name="capsule"> with a
  cylinder, fluentgrasp convention).
-->
<robot name="mimic_chain">

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="2.0"/>
      <inertia ixx="0.0033333" ixy="0" ixz="0" iyy="0.0033333" iyz="0" izz="0.0033333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry>
        <box size="0.1 0.1 0.1"/>
      </geometry>
    </visual>
    <collision name="base_box">
      <origin xyz="0 0 0.05"/>
      <geometry>
        <box size="0.1 0.1 0.1"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint_continuous" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit effort="20" velocity="3"/>
  </joint>

  <link name="link1">
    <!-- capsule r 0.03 with segment z 0.03..0.17 (cylinder length 0.14 centred at z 0.1) -->
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0.5"/>
      <inertia ixx="0.0014821" ixy="0" ixz="0" iyy="0.0014821" iyz="0" izz="0.000215"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1"/>
      <geometry>
        <cylinder radius="0.03" length="0.14"/>
      </geometry>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.1"/>
      <geometry>
        <cylinder radius="0.03" length="0.14"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint_revolute" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="20" velocity="3"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000108" ixy="0" ixz="0" iyy="0.000108" iyz="0" izz="0.000108"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
    </visual>
    <collision name="joint_sphere">
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.03"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint_prismatic" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.1 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.15" effort="100" velocity="0.5"/>
  </joint>

  <link name="link3">
    <!-- plain cylinder r 0.02, length 0.08 along x -->
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="4e-05" ixy="0" ixz="0" iyy="0.0001267" iyz="0" izz="0.0001267"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.08"/>
      </geometry>
    </visual>
    <collision name="slider">
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry>
        <cylinder radius="0.02" length="0.08"/>
      </geometry>
    </collision>
  </link>

  <joint name="joint_fixed" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0.05 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>

  <link name="tool">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>

  <joint name="joint_mimic" type="revolute">
    <parent link="link2"/>
    <child link="follower"/>
    <origin xyz="0 0.1 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.7" effort="20" velocity="3"/>
    <mimic joint="joint_revolute" multiplier="-0.5" offset="0.1"/>
  </joint>

  <link name="follower">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="6.6667e-06" ixy="0" ixz="0" iyy="3.3333e-05" iyz="0" izz="3.3333e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0"/>
      <geometry>
        <box size="0.06 0.02 0.02"/>
      </geometry>
    </visual>
    <collision name="follower_box">
      <origin xyz="0.03 0 0"/>
      <geometry>
        <box size="0.06 0.02 0.02"/>
      </geometry>
    </collision>
  </link>

</robot>
