<?xml version="1.0"?>
<!--
  fluentgrasp mug (written for the fluentgrasp project). Root link "mug": origin at the centre of the
  base on the support surface, z up. Body: cylinder r 0.04, h 0.10 (z 0..0.10, modelled solid).
  Handle on the +x side from three boxes: handle_upper / handle_lower 0.035 x 0.012 x 0.01 at
  z = 0.08 / 0.02 reaching from x = 0.035 (5 mm into the body) to x = 0.07, and the vertical
  handle_grip 0.01 x 0.012 x 0.07 at x = 0.075 (x 0.07..0.08, z 0.015..0.085); the finger opening
  between body and grip is 0.03 x 0.05 m. Mass 0.30 kg.
-->
<robot name="mug">

  <material name="ceramic"><color rgba="0.9 0.9 0.85 1"/></material>
  <!-- root: origin at the centre of the mug's base -->
  <link name="mug">
    <inertial>
      <origin xyz="0.0041 0 0.05"/>
      <mass value="0.3"/>
      <inertia ixx="0.00035974" ixy="0" ixz="0" iyy="0.000433824" iyz="0" izz="0.000298564"/>
    </inertial>
    <visual name="body">
      <origin xyz="0 0 0.05"/>
      <geometry>
        <cylinder radius="0.04" length="0.1"/>
      </geometry>
      <material name="ceramic"/>
    </visual>
    <visual name="handle_upper">
      <origin xyz="0.0525 0 0.08"/>
      <geometry>
        <box size="0.035 0.012 0.01"/>
      </geometry>
      <material name="ceramic"/>
    </visual>
    <visual name="handle_lower">
      <origin xyz="0.0525 0 0.02"/>
      <geometry>
        <box size="0.035 0.012 0.01"/>
      </geometry>
      <material name="ceramic"/>
    </visual>
    <visual name="handle_grip">
      <origin xyz="0.075 0 0.05"/>
      <geometry>
        <box size="0.01 0.012 0.07"/>
      </geometry>
      <material name="ceramic"/>
    </visual>
    <collision name="body">
      <origin xyz="0 0 0.05"/>
      <geometry>
        <cylinder radius="0.04" length="0.1"/>
      </geometry>
    </collision>
    <collision name="handle_upper">
      <origin xyz="0.0525 0 0.08"/>
      <geometry>
        <box size="0.035 0.012 0.01"/>
      </geometry>
    </collision>
    <collision name="handle_lower">
      <origin xyz="0.0525 0 0.02"/>
      <geometry>
        <box size="0.035 0.012 0.01"/>
      </geometry>
    </collision>
    <collision name="handle_grip">
      <origin xyz="0.075 0 0.05"/>
      <geometry>
        <box size="0.01 0.012 0.07"/>
      </geometry>
    </collision>
  </link>

</robot>
