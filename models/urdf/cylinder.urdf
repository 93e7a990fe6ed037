<?xml version="1.0"?>
<!--
  fluentgrasp cylinder object (written for the fluentgrasp project). Root link "cylinder": origin at
  the centre of the bottom face on the support surface, z up. Plain cylinder (not a capsule)
  r 0.035, h 0.20, centre at z = 0.10. Mass 0.5 kg.
-->
<robot name="cylinder">

  <material name="tin"><color rgba="0.7 0.72 0.75 1"/></material>
  <!-- root: origin at the centre of the bottom face -->
  <link name="cylinder">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="0.5"/>
      <inertia ixx="0.00181979" ixy="0" ixz="0" iyy="0.00181979" iyz="0" izz="0.00030625"/>
    </inertial>
    <visual name="cylinder">
      <origin xyz="0 0 0.1"/>
      <geometry>
        <cylinder radius="0.035" length="0.2"/>
      </geometry>
      <material name="tin"/>
    </visual>
    <collision name="cylinder">
      <origin xyz="0 0 0.1"/>
      <geometry>
        <cylinder radius="0.035" length="0.2"/>
      </geometry>
    </collision>
  </link>

</robot>
