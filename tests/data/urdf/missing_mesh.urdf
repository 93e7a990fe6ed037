<!-- BROKEN (on purpose): link "arm" uses package://fg_test/meshes/does_not_exist.stl, which does not exist. -->
<robot name="missing_mesh">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0016667" ixy="0" ixz="0" iyy="0.0016667" iyz="0" izz="0.0016667"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://fg_test/meshes/cube.stl"/>
      </geometry>
    </visual>
    <collision name="base_cube">
      <geometry>
        <mesh filename="package://fg_test/meshes/cube.stl"/>
      </geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="arm"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <geometry>
        <mesh filename="package://fg_test/meshes/does_not_exist.stl"/>
      </geometry>
    </visual>
    <collision name="missing">
      <geometry>
        <mesh filename="package://fg_test/meshes/does_not_exist.stl"/>
      </geometry>
    </collision>
  </link>
</robot>
