<?xml version="1.0"?>
<!--
  fluentgrasp table (written for the fluentgrasp project), sized for the 1.3 m humanoid: the top
  surface is at 0.60 m, just below the robot's hip height (0.62 m), so a basket handle on it is
  within reach of the 0.42 m arm.
  Root link "table": origin on the support surface (floor) below the centre of the top, z up.
   - top: box 1.2 (x) x 0.8 (y) x 0.04 m, centre z = 0.58, top surface z = 0.60 m;
   - four legs: boxes 0.05 x 0.05 x 0.56 m at x = +-0.55, y = +-0.35, from the floor to the underside.
   - fixed frame link "table_top" at (0, 0, 0.60): the centre of the top surface.
  Mass 20 kg (top 16 kg, legs 1 kg each); inertia of the composite about its centre of mass.
-->
<robot name="table">

  <material name="wood"><color rgba="0.62 0.45 0.3 1"/></material>
  <!-- root: origin on the floor below the centre of the top -->
  <link name="table">
    <inertial>
      <origin xyz="0 0 0.52"/>
      <mass value="20"/>
      <inertia ixx="1.7385" ixy="0" ixz="0" iyy="3.5251" iyz="0" izz="4.475"/>
    </inertial>
    <visual name="top">
      <origin xyz="0 0 0.58"/>
      <geometry>
        <box size="1.2 0.8 0.04"/>
      </geometry>
      <material name="wood"/>
    </visual>
    <visual name="leg_1">
      <origin xyz="0.55 0.35 0.28"/>
      <geometry>
        <box size="0.05 0.05 0.56"/>
      </geometry>
      <material name="wood"/>
    </visual>
    <visual name="leg_2">
      <origin xyz="0.55 -0.35 0.28"/>
      <geometry>
        <box size="0.05 0.05 0.56"/>
      </geometry>
      <material name="wood"/>
    </visual>
    <visual name="leg_3">
      <origin xyz="-0.55 0.35 0.28"/>
      <geometry>
        <box size="0.05 0.05 0.56"/>
      </geometry>
      <material name="wood"/>
    </visual>
    <visual name="leg_4">
      <origin xyz="-0.55 -0.35 0.28"/>
      <geometry>
        <box size="0.05 0.05 0.56"/>
      </geometry>
      <material name="wood"/>
    </visual>
    <collision name="top">
      <origin xyz="0 0 0.58"/>
      <geometry>
        <box size="1.2 0.8 0.04"/>
      </geometry>
    </collision>
    <collision name="leg_1">
      <origin xyz="0.55 0.35 0.28"/>
      <geometry>
        <box size="0.05 0.05 0.56"/>
      </geometry>
    </collision>
    <collision name="leg_2">
      <origin xyz="0.55 -0.35 0.28"/>
      <geometry>
        <box size="0.05 0.05 0.56"/>
      </geometry>
    </collision>
    <collision name="leg_3">
      <origin xyz="-0.55 0.35 0.28"/>
      <geometry>
        <box size="0.05 0.05 0.56"/>
      </geometry>
    </collision>
    <collision name="leg_4">
      <origin xyz="-0.55 -0.35 0.28"/>
      <geometry>
        <box size="0.05 0.05 0.56"/>
      </geometry>
    </collision>
  </link>
  <joint name="table_top_joint" type="fixed">
    <parent link="table"/>
    <child link="table_top"/>
    <origin xyz="0 0 0.6"/>
  </joint>
  <!-- frame at the centre of the top surface (z = 0.70 m), axes as table -->
  <link name="table_top">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>

</robot>
