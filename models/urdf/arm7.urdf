<?xml version="1.0"?>
<!--
  fluentgrasp arm7: an industrial 7-DoF arm on a fixed base with a three-finger hand.
  Written for the fluentgrasp project; proportions of a KUKA LBR iiwa 14 class arm (no vendor data).
  SI units, z up. Root link base_link is fixed to the world (no world link, no floating base).

  Kinematics at joint zero: the arm stands straight up along +z. Joint axes alternate z, y, z, y, z, y, z
  (each about its own link frame; link frames are parallel to base_link at zero). Joint heights above the
  base: joint1 0.16, joint2 0.36, joint3 0.57, joint4 0.78, joint5 0.97, joint6 1.18, joint7 1.26,
  flange 1.305 (reach from joint2 to the flange 0.945 m; 0.82 m from joint2 to the wrist centre at joint6).
  Positive joint2/4/6 angles tilt the arm towards +x (right-handed rotation about +y).

  Hand (child of the fixed flange): palm cylinder r 0.06, h 0.05 on the flange.
   - palm frame: centre of the palm's top face (0.05 above the flange), +z = approach direction (flange
     z, out of the palm), +x = towards finger 1, y = z cross x.
   - three fingers, proximal 0.05 m + distal 0.04 m (capsules r 0.01), roots on a 0.05 m circle on the
     palm face at 0, 120 and 240 deg about the palm z axis (finger_1 on +x). Each root frame is turned
     by the finger's azimuth and tilted 1.0 rad outward (rpy = 0 1.0 azimuth), so at joint zero the
     open fingers splay outward: finger tips 0.126 m from the palm axis, 0.049 m above the palm face.
     Each finger joint turns about -y of its root frame: a positive angle curls the finger towards
     the palm axis.
   - master DoF finger_1_proximal_joint in [0, 1.4]; finger_2/3_proximal mimic it with multiplier 1.0,
     the distal joints with 0.3 (offset 0). The proximal segments are vertical at 1.0 rad; closing
     empty, the three finger-tip caps touch each other near the palm axis (0.08 m above the palm
     face) at 1.28 rad, and at the upper limit 1.4 rad the tip points reach the axis (the caps then
     overlap by about 1 cm): an object is normally gripped well below 1.28 rad.

  Collision model: base cylinder, capsules on link1..link7 and on every finger segment
  (<collision name="capsule"> with a <cylinder> = sphere-swept segment along the cylinder's local z,
  segment length = cylinder length, plus hemispherical caps), palm cylinder. Non-adjacent links do
  not touch at joint zero.
  Total mass (all links): 25.02 kg.
-->
<robot name="fluentgrasp_arm7">

  <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.18 1"/></material>

  <!-- base: cylinder r 0.10, h 0.16 on the floor; joint1 on its top face -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.08"/>
      <mass value="6"/>
      <inertia ixx="0.0278" ixy="0" ixz="0" iyy="0.0278" iyz="0" izz="0.03"/>
    </inertial>
    <visual name="base">
      <origin xyz="0 0 0.08"/>
      <geometry>
        <cylinder radius="0.1" length="0.16"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="base">
      <origin xyz="0 0 0.08"/>
      <geometry>
        <cylinder radius="0.1" length="0.16"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.16"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="320" velocity="1.5"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.115"/>
      <mass value="4.3"/>
      <inertia ixx="0.0308854" ixy="0" ixz="0" iyy="0.0308854" iyz="0" izz="0.00978822"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.115"/>
      <geometry>
        <cylinder radius="0.07" length="0.17"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.03"/>
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.2"/>
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.115"/>
      <geometry>
        <cylinder radius="0.07" length="0.17"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="320" velocity="1.5"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.065"/>
      <mass value="4"/>
      <inertia ixx="0.0221749" ixy="0" ixz="0" iyy="0.0221749" iyz="0" izz="0.0089809"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.065"/>
      <geometry>
        <cylinder radius="0.07" length="0.13"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.13"/>
      <geometry>
        <sphere radius="0.07"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.065"/>
      <geometry>
        <cylinder radius="0.07" length="0.13"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.21"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="176" velocity="1.7"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.105"/>
      <mass value="3"/>
      <inertia ixx="0.0256768" ixy="0" ixz="0" iyy="0.0256768" iyz="0" izz="0.00596722"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.105"/>
      <geometry>
        <cylinder radius="0.065" length="0.21"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.065"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.21"/>
      <geometry>
        <sphere radius="0.065"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.105"/>
      <geometry>
        <cylinder radius="0.065" length="0.21"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.21"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="176" velocity="1.3"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.065"/>
      <mass value="2.7"/>
      <inertia ixx="0.0126936" ixy="0" ixz="0" iyy="0.0126936" iyz="0" izz="0.00448971"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.065"/>
      <geometry>
        <cylinder radius="0.06" length="0.13"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.13"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.065"/>
      <geometry>
        <cylinder radius="0.06" length="0.13"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.19"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="110" velocity="2.2"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.095"/>
      <mass value="1.7"/>
      <inertia ixx="0.0113182" ixy="0" ixz="0" iyy="0.0113182" iyz="0" izz="0.00242804"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.095"/>
      <geometry>
        <cylinder radius="0.055" length="0.19"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.19"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.095"/>
      <geometry>
        <cylinder radius="0.055" length="0.19"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.21"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="40" velocity="2.3"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.015"/>
      <mass value="1.8"/>
      <inertia ixx="0.0030579" ixy="0" ixz="0" iyy="0.0030579" iyz="0" izz="0.00233608"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015"/>
      <geometry>
        <cylinder radius="0.055" length="0.03"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.03"/>
      <geometry>
        <sphere radius="0.055"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.015"/>
      <geometry>
        <cylinder radius="0.055" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.08"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" effort="40" velocity="2.3"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.0075"/>
      <mass value="0.4"/>
      <inertia ixx="0.000214935" ixy="0" ixz="0" iyy="0.000214935" iyz="0" izz="0.000200742"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0075"/>
      <geometry>
        <cylinder radius="0.035" length="0.005"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.005"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.01"/>
      <geometry>
        <sphere radius="0.035"/>
      </geometry>
      <material name="orange"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.0075"/>
      <geometry>
        <cylinder radius="0.035" length="0.005"/>
      </geometry>
    </collision>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.045"/>
  </joint>
  <!-- tool flange: 0.045 above joint7, z along the last axis -->
  <link name="flange">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>

  <!-- ======================= three-finger hand ======================= -->
  <joint name="hand_joint" type="fixed">
    <parent link="flange"/>
    <child link="hand"/>
    <origin xyz="0 0 0"/>
  </joint>
  <!-- palm: cylinder r 0.06, h 0.05 on the flange -->
  <link name="hand">
    <inertial>
      <origin xyz="0 0 0.025"/>
      <mass value="0.8"/>
      <inertia ixx="0.000886667" ixy="0" ixz="0" iyy="0.000886667" iyz="0" izz="0.00144"/>
    </inertial>
    <visual name="palm">
      <origin xyz="0 0 0.025"/>
      <geometry>
        <cylinder radius="0.06" length="0.05"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="palm">
      <origin xyz="0 0 0.025"/>
      <geometry>
        <cylinder radius="0.06" length="0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="palm_joint" type="fixed">
    <parent link="hand"/>
    <child link="palm"/>
    <origin xyz="0 0 0.05"/>
  </joint>
  <!-- palm frame: +z approach (out of the palm), +x towards finger 1 -->
  <link name="palm">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>
  <!-- master finger DoF -->
  <joint name="finger_1_proximal_joint" type="revolute">
    <parent link="hand"/>
    <child link="finger_1_proximal"/>
    <origin xyz="0.05 0 0.05" rpy="0 1 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.4" effort="5" velocity="2"/>
  </joint>
  <link name="finger_1_proximal">
    <inertial>
      <origin xyz="0 0 0.025"/>
      <mass value="0.06"/>
      <inertia ixx="2.18211e-05" ixy="0" ixz="0" iyy="2.18211e-05" iyz="0" izz="2.87368e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025"/>
      <geometry>
        <cylinder radius="0.01" length="0.05"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.025"/>
      <geometry>
        <cylinder radius="0.01" length="0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="finger_1_distal_joint" type="revolute">
    <parent link="finger_1_proximal"/>
    <child link="finger_1_distal"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.42" effort="3" velocity="1.4"/>
    <mimic joint="finger_1_proximal_joint" multiplier="0.3" offset="0"/>
  </joint>
  <link name="finger_1_distal">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.04"/>
      <inertia ixx="1.065e-05" ixy="0" ixz="0" iyy="1.065e-05" iyz="0" izz="1.9e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.02"/>
      <geometry>
        <cylinder radius="0.01" length="0.04"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.04"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.02"/>
      <geometry>
        <cylinder radius="0.01" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <joint name="finger_2_proximal_joint" type="revolute">
    <parent link="hand"/>
    <child link="finger_2_proximal"/>
    <origin xyz="-0.025 0.0433013 0.05" rpy="0 1 2.0943951"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.4" effort="5" velocity="2"/>
    <mimic joint="finger_1_proximal_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_2_proximal">
    <inertial>
      <origin xyz="0 0 0.025"/>
      <mass value="0.06"/>
      <inertia ixx="2.18211e-05" ixy="0" ixz="0" iyy="2.18211e-05" iyz="0" izz="2.87368e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025"/>
      <geometry>
        <cylinder radius="0.01" length="0.05"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.025"/>
      <geometry>
        <cylinder radius="0.01" length="0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="finger_2_distal_joint" type="revolute">
    <parent link="finger_2_proximal"/>
    <child link="finger_2_distal"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.42" effort="3" velocity="1.4"/>
    <mimic joint="finger_1_proximal_joint" multiplier="0.3" offset="0"/>
  </joint>
  <link name="finger_2_distal">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.04"/>
      <inertia ixx="1.065e-05" ixy="0" ixz="0" iyy="1.065e-05" iyz="0" izz="1.9e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.02"/>
      <geometry>
        <cylinder radius="0.01" length="0.04"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.04"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.02"/>
      <geometry>
        <cylinder radius="0.01" length="0.04"/>
      </geometry>
    </collision>
  </link>
  <joint name="finger_3_proximal_joint" type="revolute">
    <parent link="hand"/>
    <child link="finger_3_proximal"/>
    <origin xyz="-0.025 -0.0433013 0.05" rpy="0 1 4.1887902"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.4" effort="5" velocity="2"/>
    <mimic joint="finger_1_proximal_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_3_proximal">
    <inertial>
      <origin xyz="0 0 0.025"/>
      <mass value="0.06"/>
      <inertia ixx="2.18211e-05" ixy="0" ixz="0" iyy="2.18211e-05" iyz="0" izz="2.87368e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025"/>
      <geometry>
        <cylinder radius="0.01" length="0.05"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.05"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.025"/>
      <geometry>
        <cylinder radius="0.01" length="0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="finger_3_distal_joint" type="revolute">
    <parent link="finger_3_proximal"/>
    <child link="finger_3_distal"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.42" effort="3" velocity="1.4"/>
    <mimic joint="finger_1_proximal_joint" multiplier="0.3" offset="0"/>
  </joint>
  <link name="finger_3_distal">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.04"/>
      <inertia ixx="1.065e-05" ixy="0" ixz="0" iyy="1.065e-05" iyz="0" izz="1.9e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.02"/>
      <geometry>
        <cylinder radius="0.01" length="0.04"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.04"/>
      <geometry>
        <sphere radius="0.01"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 0.02"/>
      <geometry>
        <cylinder radius="0.01" length="0.04"/>
      </geometry>
    </collision>
  </link>

</robot>
