<robot name="pick-place_part">
  <link name="pick-place_part">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.025"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
    <visual><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry><material name="c"><color rgba="0.76 0.6 0.42 1"/></material></visual>
    <collision><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.03"/></geometry></collision>
  </link>
</robot>
