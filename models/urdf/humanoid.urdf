<?xml version="1.0"?>
<!--
  fluentgrasp humanoid: an ASIMO-class biped (after the robot model of Gienger et al., Humanoids 2008).
  Written for the fluentgrasp project. SI units, z up, the robot faces +x, left = +y.

  Size and mass (computed from this file): standing height 1.30 m (sole bottom to head top),
  total mass 50.37 kg over all links (fixed frame links included at 0.01 kg each).

  Root link: torso (upper body incl. pelvis). Its origin is the pelvis centre at hip height: the hip
  joint axes of both legs pass through z = 0 of the torso frame, and at joint zero the soles lie at
  z = -0.62 in the torso frame. The program adds the 6-DoF floating base itself (no floating joint here).

  Joint zero: standing upright, legs straight, arms hanging along the body with the palms facing the
  thighs (palm normals point medially), head looking along +x, hand open.

  Independent joints (26; 32 with the floating base): per leg hip_yaw(z) hip_roll(x) hip_pitch(y)
  knee_pitch(y) ankle_pitch(y) ankle_roll(x); per arm shoulder_pitch(y) shoulder_roll(x)
  shoulder_yaw(z) elbow_pitch(y) wrist_yaw(z); head_pan(z) head_tilt(y); per hand one master finger
  DoF {s}_index_proximal_joint that drives the other five finger joints of that hand through
  <mimic> (10 mimic joints in all).
  Sign conventions (right-handed rotations about +x/+y/+z of the parent frame):
   - pitch < 0 swings a hanging limb forward/up (shoulder, hip); knee > 0 bends the shank backwards;
     elbow < 0 bends the forearm forward/up; ankle_pitch > 0 lowers the toes; head_tilt > 0 looks down.
   - roll > 0 moves a limb towards +y: outward for the left side, inward for the right side.

  Frames used by the planner:
   - {s}_sole: centre of the bottom face of the foot box, axes parallel to the torso at zero.
   - {s}_palm: centre of the inner palm surface; +z = palm normal (approach direction, out of the
     palm towards a grasped object), +x = along the fingers (towards the finger tips), y = z cross x.
     At zero: r_palm z = +y (torso), l_palm z = -y, both x = -z; r_palm y = -x, l_palm y = +x.
   - camera: eye position 2 mm in front of the head sphere, optical frame: +z = viewing axis
     (= torso +x at zero head joints), +x = image right (= torso -y), +y = image down (= torso -z).

  Collision model (shape primitives, after the paper's collision model):
   - capsules are written as <collision name="capsule"> with <cylinder>: sphere-swept segment along the
     cylinder's local z axis, segment length = cylinder length, plus hemispherical caps of the radius.
   - torso: boxes "body" and "backpack"; head: sphere; thighs, shanks, upper arms, forearms, all finger
     segments: capsules; feet and hands (palms): boxes.
   - legs/arms/body are laid out so that at joint zero non-adjacent bodies do not touch.

  Hand (both sides the same design, mirrored): palm box 0.08 (along the fingers) x 0.07 (across) x
  0.025 (thick). Three digits of two segments each (0.035 m joint-to-joint, capsule radius 0.009 m),
  all in the palm frame ({s}_palm, x along the fingers, z out of the palm):
   - index and middle finger roots at x = +0.04 (distal palm edge), across-palm offset +-0.018 m,
     pointing +x at zero (straight, open hand);
   - thumb root at x = -0.04 (proximal palm edge, at the wrist), 0.055 m to the radial side (the side
     that faces forward at zero), pointing -x at zero, i.e. folded back along the forearm beside it
     (radial clearance 6 mm to the forearm capsule), so an open hand leaves the palm face free.
  Every digit joint turns about -y of its own frame (the frame's x = the digit direction at zero,
  its z = the palm normal), so a positive angle curls the digit up out of the palm plane.
  The fingers curl from the distal edge and the thumb, mirrored, from the proximal edge: the thumb
  closes opposite to the fingers and the two sides meet over a bar lying across the palm (along the
  palm y axis). Coupling: master {s}_index_proximal_joint in [0, 1.6]; middle and thumb proximal
  mimic it with multiplier 1.0, all three distal joints with multiplier 1.2 (offset 0), so the distal
  segments wrap further than the proximal ones.
  Checked geometrically (2-D section, bar axis along palm y, bar resting on the palm):
   - bar of 2.5 cm diameter centred on the palm: both distal segments (finger and thumb) touch the bar
     at master angle 1.33 rad; 2.0 cm bar: 1.39 rad; 3.0 cm bar: 1.28 rad;
   - a 2.5 cm bar shifted +-1 cm along palm x is first touched at 1.27 rad on the near side and at
     1.44 rad on the far side (still within the range); the bar is then caged by palm, fingers and thumb;
   - fully closed (1.6 rad) without an object the finger tips stop 0.6 mm above the palm surface, and
     fingers and thumb move in different planes (across-palm offsets 0.018 and 0.055 m), so they pass
     each other without touching.
-->
<robot name="fluentgrasp_humanoid">

  <material name="white"><color rgba="0.92 0.92 0.92 1"/></material>
  <material name="grey"><color rgba="0.45 0.45 0.48 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.18 1"/></material>
  <material name="visor"><color rgba="0.05 0.05 0.08 1"/></material>

  <!-- root: upper body incl. pelvis; origin = pelvis centre at hip height -->
  <link name="torso">
    <inertial>
      <origin xyz="-0.0261538 0 0.227692"/>
      <mass value="19.5"/>
      <inertia ixx="0.378646" ixy="0" ixz="0.0215769" iyy="0.432958" iyz="0" izz="0.232712"/>
    </inertial>
    <visual name="body">
      <origin xyz="0 0 0.22"/>
      <geometry>
        <box size="0.22 0.24 0.44"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual name="backpack">
      <origin xyz="-0.17 0 0.27"/>
      <geometry>
        <box size="0.12 0.2 0.26"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="body">
      <origin xyz="0 0 0.22"/>
      <geometry>
        <box size="0.22 0.24 0.44"/>
      </geometry>
    </collision>
    <collision name="backpack">
      <origin xyz="-0.17 0 0.27"/>
      <geometry>
        <box size="0.12 0.2 0.26"/>
      </geometry>
    </collision>
  </link>

  <!-- ======================= left leg ======================= -->
  <joint name="l_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.09 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.7" effort="80" velocity="4"/>
  </joint>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.8"/>
      <inertia ixx="0.00056" ixy="0" ixz="0" iyy="0.00056" iyz="0" izz="0.00064"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03"/>
      <geometry>
        <cylinder radius="0.04" length="0.06"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.6" effort="120" velocity="4"/>
  </joint>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0010125" ixy="0" ixz="0" iyy="0.00103958" iyz="0" izz="0.00103958"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.08"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="0.5" effort="150" velocity="5"/>
  </joint>
  <!-- thigh: capsule r 0.06, segment z -0.07..-0.21 (surface -0.01..-0.27); knee at z -0.28 -->
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.14"/>
      <mass value="4"/>
      <inertia ixx="0.0202521" ixy="0" ixz="0" iyy="0.0202521" iyz="0" izz="0.00667636"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.14"/>
      <geometry>
        <cylinder radius="0.06" length="0.14"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.21"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.07"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 -0.14"/>
      <geometry>
        <cylinder radius="0.06" length="0.14"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_knee_pitch" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.28"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.4" effort="150" velocity="6"/>
  </joint>
  <!-- shank: capsule r 0.05, segment z -0.06..-0.22 (surface -0.01..-0.27); ankle at z -0.28 -->
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.14"/>
      <mass value="2.5"/>
      <inertia ixx="0.0125147" ixy="0" ixz="0" iyy="0.0125147" iyz="0" izz="0.00294118"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.14"/>
      <geometry>
        <cylinder radius="0.05" length="0.16"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.22"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 -0.14"/>
      <geometry>
        <cylinder radius="0.05" length="0.16"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_link"/>
    <origin xyz="0 0 -0.28"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7" upper="1" effort="100" velocity="5"/>
  </joint>
  <link name="l_ankle_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0002625" ixy="0" ixz="0" iyy="0.000225" iyz="0" izz="0.0002625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.57079633 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.06"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="80" velocity="5"/>
  </joint>
  <!-- foot box 0.22 x 0.12 x 0.04, bottom face 0.06 below the ankle axes -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0.015 0 -0.04"/>
      <mass value="1.2"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.00628"/>
    </inertial>
    <visual name="foot">
      <origin xyz="0.015 0 -0.04"/>
      <geometry>
        <box size="0.22 0.12 0.04"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="foot">
      <origin xyz="0.015 0 -0.04"/>
      <geometry>
        <box size="0.22 0.12 0.04"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_sole_joint" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0.015 0 -0.06"/>
  </joint>
  <!-- sole frame: centre of the bottom face of the foot; controlled by the planner -->
  <link name="l_sole">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>

  <!-- ======================= right leg ======================= -->
  <joint name="r_hip_yaw" type="revolute">
    <parent link="torso"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.09 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.5" effort="80" velocity="4"/>
  </joint>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.8"/>
      <inertia ixx="0.00056" ixy="0" ixz="0" iyy="0.00056" iyz="0" izz="0.00064"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03"/>
      <geometry>
        <cylinder radius="0.04" length="0.06"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.35" effort="120" velocity="4"/>
  </joint>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0010125" ixy="0" ixz="0" iyy="0.00103958" iyz="0" izz="0.00103958"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.08"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="0.5" effort="150" velocity="5"/>
  </joint>
  <!-- thigh: capsule r 0.06, segment z -0.07..-0.21 (surface -0.01..-0.27); knee at z -0.28 -->
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.14"/>
      <mass value="4"/>
      <inertia ixx="0.0202521" ixy="0" ixz="0" iyy="0.0202521" iyz="0" izz="0.00667636"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.14"/>
      <geometry>
        <cylinder radius="0.06" length="0.14"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.21"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.07"/>
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 -0.14"/>
      <geometry>
        <cylinder radius="0.06" length="0.14"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_knee_pitch" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.28"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.4" effort="150" velocity="6"/>
  </joint>
  <!-- shank: capsule r 0.05, segment z -0.06..-0.22 (surface -0.01..-0.27); ankle at z -0.28 -->
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.14"/>
      <mass value="2.5"/>
      <inertia ixx="0.0125147" ixy="0" ixz="0" iyy="0.0125147" iyz="0" izz="0.00294118"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.14"/>
      <geometry>
        <cylinder radius="0.05" length="0.16"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.22"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.06"/>
      <geometry>
        <sphere radius="0.05"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 -0.14"/>
      <geometry>
        <cylinder radius="0.05" length="0.16"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_link"/>
    <origin xyz="0 0 -0.28"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.7" upper="1" effort="100" velocity="5"/>
  </joint>
  <link name="r_ankle_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0002625" ixy="0" ixz="0" iyy="0.000225" iyz="0" izz="0.0002625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.57079633 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.06"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="80" velocity="5"/>
  </joint>
  <!-- foot box 0.22 x 0.12 x 0.04, bottom face 0.06 below the ankle axes -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0.015 0 -0.04"/>
      <mass value="1.2"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.00628"/>
    </inertial>
    <visual name="foot">
      <origin xyz="0.015 0 -0.04"/>
      <geometry>
        <box size="0.22 0.12 0.04"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="foot">
      <origin xyz="0.015 0 -0.04"/>
      <geometry>
        <box size="0.22 0.12 0.04"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_sole_joint" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0.015 0 -0.06"/>
  </joint>
  <!-- sole frame: centre of the bottom face of the foot; controlled by the planner -->
  <link name="r_sole">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>

  <!-- ======================= left arm ======================= -->
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder_pitch_link"/>
    <origin xyz="0 0.19 0.4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="1.2" effort="40" velocity="4"/>
  </joint>
  <link name="l_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00048375" ixy="0" ixz="0" iyy="0.0006075" iyz="0" izz="0.00048375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.57079633 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.06"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_pitch_link"/>
    <child link="l_shoulder_roll_link"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="1.6" effort="40" velocity="4"/>
  </joint>
  <link name="l_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.000404167" iyz="0" izz="0.000404167"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.07"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="l_shoulder_yaw" type="revolute">
    <parent link="l_shoulder_roll_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8" upper="1.8" effort="20" velocity="4"/>
  </joint>
  <!-- upper arm: capsule r 0.045, segment z -0.05..-0.17; elbow at z -0.22 -->
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.11"/>
      <mass value="1.6"/>
      <inertia ixx="0.005252" ixy="0" ixz="0" iyy="0.005252" iyz="0" izz="0.001512"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.11"/>
      <geometry>
        <cylinder radius="0.045" length="0.12"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.17"/>
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.05"/>
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 -0.11"/>
      <geometry>
        <cylinder radius="0.045" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_elbow_pitch" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.22"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="0.05" effort="30" velocity="5"/>
  </joint>
  <!-- forearm: capsule r 0.04, segment z -0.04..-0.15; wrist at z -0.20 -->
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.095"/>
      <mass value="1"/>
      <inertia ixx="0.00268398" ixy="0" ixz="0" iyy="0.00268398" iyz="0" izz="0.000747755"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.095"/>
      <geometry>
        <cylinder radius="0.04" length="0.11"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.15"/>
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.04"/>
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 -0.095"/>
      <geometry>
        <cylinder radius="0.04" length="0.11"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_wrist_yaw" type="revolute">
    <parent link="l_forearm"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8" upper="1.8" effort="8" velocity="5"/>
  </joint>
  <!-- palm: box 0.07 (x) x 0.025 (y, thickness) x 0.08 (z, along the fingers) below the wrist -->
  <link name="l_hand">
    <inertial>
      <origin xyz="0 0 -0.045"/>
      <mass value="0.35"/>
      <inertia ixx="0.000204896" ixy="0" ixz="0" iyy="0.000329583" iyz="0" izz="0.000161146"/>
    </inertial>
    <visual name="palm">
      <origin xyz="0 0 -0.045"/>
      <geometry>
        <box size="0.07 0.025 0.08"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="palm">
      <origin xyz="0 0 -0.045"/>
      <geometry>
        <box size="0.07 0.025 0.08"/>
      </geometry>
    </collision>
  </link>

  <!-- ======================= right arm ======================= -->
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.19 0.4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="1.2" effort="40" velocity="4"/>
  </joint>
  <link name="r_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00048375" ixy="0" ixz="0" iyy="0.0006075" iyz="0" izz="0.00048375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.57079633 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.06"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="0.3" effort="40" velocity="4"/>
  </joint>
  <link name="r_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.000404167" iyz="0" izz="0.000404167"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.07"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8" upper="1.8" effort="20" velocity="4"/>
  </joint>
  <!-- upper arm: capsule r 0.045, segment z -0.05..-0.17; elbow at z -0.22 -->
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.11"/>
      <mass value="1.6"/>
      <inertia ixx="0.005252" ixy="0" ixz="0" iyy="0.005252" iyz="0" izz="0.001512"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.11"/>
      <geometry>
        <cylinder radius="0.045" length="0.12"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.17"/>
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.05"/>
      <geometry>
        <sphere radius="0.045"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 -0.11"/>
      <geometry>
        <cylinder radius="0.045" length="0.12"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_elbow_pitch" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.22"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="0.05" effort="30" velocity="5"/>
  </joint>
  <!-- forearm: capsule r 0.04, segment z -0.04..-0.15; wrist at z -0.20 -->
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.095"/>
      <mass value="1"/>
      <inertia ixx="0.00268398" ixy="0" ixz="0" iyy="0.00268398" iyz="0" izz="0.000747755"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.095"/>
      <geometry>
        <cylinder radius="0.04" length="0.11"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.15"/>
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <material name="white"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.04"/>
      <geometry>
        <sphere radius="0.04"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0 0 -0.095"/>
      <geometry>
        <cylinder radius="0.04" length="0.11"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_wrist_yaw" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8" upper="1.8" effort="8" velocity="5"/>
  </joint>
  <!-- palm: box 0.07 (x) x 0.025 (y, thickness) x 0.08 (z, along the fingers) below the wrist -->
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 -0.045"/>
      <mass value="0.35"/>
      <inertia ixx="0.000204896" ixy="0" ixz="0" iyy="0.000329583" iyz="0" izz="0.000161146"/>
    </inertial>
    <visual name="palm">
      <origin xyz="0 0 -0.045"/>
      <geometry>
        <box size="0.07 0.025 0.08"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision name="palm">
      <origin xyz="0 0 -0.045"/>
      <geometry>
        <box size="0.07 0.025 0.08"/>
      </geometry>
    </collision>
  </link>

  <!-- ======================= head ======================= -->
  <joint name="head_pan" type="revolute">
    <parent link="torso"/>
    <child link="neck"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.4" upper="1.4" effort="5" velocity="4"/>
  </joint>
  <link name="neck">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.3"/>
      <inertia ixx="0.000181875" ixy="0" ixz="0" iyy="0.000181875" iyz="0" izz="0.00018375"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03"/>
      <geometry>
        <cylinder radius="0.035" length="0.06"/>
      </geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="head_tilt" type="revolute">
    <parent link="neck"/>
    <child link="head"/>
    <origin xyz="0 0 0.06"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="1" effort="5" velocity="4"/>
  </joint>
  <!-- head: sphere r 0.11 centred 0.01 above the tilt axis; head top 1.30 m above the soles -->
  <link name="head">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="2"/>
      <inertia ixx="0.00968" ixy="0" ixz="0" iyy="0.00968" iyz="0" izz="0.00968"/>
    </inertial>
    <visual name="head">
      <origin xyz="0 0 0.01"/>
      <geometry>
        <sphere radius="0.11"/>
      </geometry>
      <material name="white"/>
    </visual>
    <collision name="head">
      <origin xyz="0 0 0.01"/>
      <geometry>
        <sphere radius="0.11"/>
      </geometry>
    </collision>
  </link>
  <joint name="camera_joint" type="fixed">
    <parent link="head"/>
    <child link="camera"/>
    <origin xyz="0.112 0 0.01" rpy="-1.57079633 0 -1.57079633"/>
  </joint>
  <!-- camera optical frame: +z view axis, +x image right, +y image down -->
  <link name="camera">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>

  <!-- ======================= left hand: palm frame and fingers ======================= -->
  <joint name="l_palm_joint" type="fixed">
    <parent link="l_hand"/>
    <child link="l_palm"/>
    <origin xyz="0 -0.0125 -0.045" rpy="0 1.57079633 -1.57079633"/>
  </joint>
  <!-- palm frame: +z approach (out of the palm), +x along the fingers -->
  <link name="l_palm">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>
  <!-- master finger DoF of the left hand -->
  <joint name="l_index_proximal_joint" type="revolute">
    <parent link="l_hand"/>
    <child link="l_index_proximal"/>
    <origin xyz="0.018 0 -0.085" rpy="0 1.57079633 -1.57079633"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="1.5" velocity="3"/>
  </joint>
  <link name="l_index_proximal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.53728e-06" ixy="0" ixz="0" iyy="8.30891e-06" iyz="0" izz="8.30891e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_index_distal_joint" type="revolute">
    <parent link="l_index_proximal"/>
    <child link="l_index_distal"/>
    <origin xyz="0.035 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.92" effort="1" velocity="3.6"/>
    <mimic joint="l_index_proximal_joint" multiplier="1.2" offset="0"/>
  </joint>
  <link name="l_index_distal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="1.15296e-06" ixy="0" ixz="0" iyy="6.23168e-06" iyz="0" izz="6.23168e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_middle_proximal_joint" type="revolute">
    <parent link="l_hand"/>
    <child link="l_middle_proximal"/>
    <origin xyz="-0.018 0 -0.085" rpy="0 1.57079633 -1.57079633"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="1.5" velocity="3"/>
    <mimic joint="l_index_proximal_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="l_middle_proximal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.53728e-06" ixy="0" ixz="0" iyy="8.30891e-06" iyz="0" izz="8.30891e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_middle_distal_joint" type="revolute">
    <parent link="l_middle_proximal"/>
    <child link="l_middle_distal"/>
    <origin xyz="0.035 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.92" effort="1" velocity="3.6"/>
    <mimic joint="l_index_proximal_joint" multiplier="1.2" offset="0"/>
  </joint>
  <link name="l_middle_distal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="1.15296e-06" ixy="0" ixz="0" iyy="6.23168e-06" iyz="0" izz="6.23168e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_thumb_proximal_joint" type="revolute">
    <parent link="l_hand"/>
    <child link="l_thumb_proximal"/>
    <origin xyz="0.055 0 -0.005" rpy="0 -1.57079633 1.57079633"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="1.5" velocity="3"/>
    <mimic joint="l_index_proximal_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="l_thumb_proximal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.53728e-06" ixy="0" ixz="0" iyy="8.30891e-06" iyz="0" izz="8.30891e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_thumb_distal_joint" type="revolute">
    <parent link="l_thumb_proximal"/>
    <child link="l_thumb_distal"/>
    <origin xyz="0.035 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.92" effort="1" velocity="3.6"/>
    <mimic joint="l_index_proximal_joint" multiplier="1.2" offset="0"/>
  </joint>
  <link name="l_thumb_distal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="1.15296e-06" ixy="0" ixz="0" iyy="6.23168e-06" iyz="0" izz="6.23168e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>

  <!-- ======================= right hand: palm frame and fingers ======================= -->
  <joint name="r_palm_joint" type="fixed">
    <parent link="r_hand"/>
    <child link="r_palm"/>
    <origin xyz="0 0.0125 -0.045" rpy="0 1.57079633 1.57079633"/>
  </joint>
  <!-- palm frame: +z approach (out of the palm), +x along the fingers -->
  <link name="r_palm">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>
  <!-- master finger DoF of the right hand -->
  <joint name="r_index_proximal_joint" type="revolute">
    <parent link="r_hand"/>
    <child link="r_index_proximal"/>
    <origin xyz="0.018 0 -0.085" rpy="0 1.57079633 1.57079633"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="1.5" velocity="3"/>
  </joint>
  <link name="r_index_proximal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.53728e-06" ixy="0" ixz="0" iyy="8.30891e-06" iyz="0" izz="8.30891e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_index_distal_joint" type="revolute">
    <parent link="r_index_proximal"/>
    <child link="r_index_distal"/>
    <origin xyz="0.035 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.92" effort="1" velocity="3.6"/>
    <mimic joint="r_index_proximal_joint" multiplier="1.2" offset="0"/>
  </joint>
  <link name="r_index_distal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="1.15296e-06" ixy="0" ixz="0" iyy="6.23168e-06" iyz="0" izz="6.23168e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_middle_proximal_joint" type="revolute">
    <parent link="r_hand"/>
    <child link="r_middle_proximal"/>
    <origin xyz="-0.018 0 -0.085" rpy="0 1.57079633 1.57079633"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="1.5" velocity="3"/>
    <mimic joint="r_index_proximal_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="r_middle_proximal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.53728e-06" ixy="0" ixz="0" iyy="8.30891e-06" iyz="0" izz="8.30891e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_middle_distal_joint" type="revolute">
    <parent link="r_middle_proximal"/>
    <child link="r_middle_distal"/>
    <origin xyz="0.035 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.92" effort="1" velocity="3.6"/>
    <mimic joint="r_index_proximal_joint" multiplier="1.2" offset="0"/>
  </joint>
  <link name="r_middle_distal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="1.15296e-06" ixy="0" ixz="0" iyy="6.23168e-06" iyz="0" izz="6.23168e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_thumb_proximal_joint" type="revolute">
    <parent link="r_hand"/>
    <child link="r_thumb_proximal"/>
    <origin xyz="0.055 0 -0.005" rpy="0 -1.57079633 -1.57079633"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="1.5" velocity="3"/>
    <mimic joint="r_index_proximal_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="r_thumb_proximal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.53728e-06" ixy="0" ixz="0" iyy="8.30891e-06" iyz="0" izz="8.30891e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_thumb_distal_joint" type="revolute">
    <parent link="r_thumb_proximal"/>
    <child link="r_thumb_distal"/>
    <origin xyz="0.035 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.92" effort="1" velocity="3.6"/>
    <mimic joint="r_index_proximal_joint" multiplier="1.2" offset="0"/>
  </joint>
  <link name="r_thumb_distal">
    <inertial>
      <origin xyz="0.0175 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="1.15296e-06" ixy="0" ixz="0" iyy="6.23168e-06" iyz="0" izz="6.23168e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0"/>
      <geometry>
        <sphere radius="0.009"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision name="capsule">
      <origin xyz="0.0175 0 0" rpy="0 1.57079633 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>

</robot>
