<!-- BROKEN (on purpose): malformed XML, the <visual> element of link "a" is never closed. -->
<robot name="malformed">
  <link name="a">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <geometry>
        <box size="0.1 0.1 0.1"/>
      </geometry>
  </link>
</robot>
