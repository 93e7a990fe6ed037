<?xml version="1.0"?>
<!--
  fluentgrasp box object (written for the fluentgrasp project). Root link "box": origin at the centre
  of the bottom face on the support surface, z up. Box 0.06 (x) x 0.10 (y) x 0.16 (z) m, centre at
  z = 0.08. Mass 0.4 kg.
-->
<robot name="box">

  <material name="cardboard"><color rgba="0.8 0.65 0.4 1"/></material>
  <!-- root: origin at the centre of the bottom face -->
  <link name="box">
    <inertial>
      <origin xyz="0 0 0.08"/>
      <mass value="0.4"/>
      <inertia ixx="0.00118667" ixy="0" ixz="0" iyy="0.000973333" iyz="0" izz="0.000453333"/>
    </inertial>
    <visual name="box">
      <origin xyz="0 0 0.08"/>
      <geometry>
        <box size="0.06 0.1 0.16"/>
      </geometry>
      <material name="cardboard"/>
    </visual>
    <collision name="box">
      <origin xyz="0 0 0.08"/>
      <geometry>
        <box size="0.06 0.1 0.16"/>
      </geometry>
    </collision>
  </link>

</robot>
