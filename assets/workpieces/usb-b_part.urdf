<robot name="usb-b_part">
  <link name="usb-b_part">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
    <visual><origin xyz="0 0 0.006" rpy="0 0 0"/><geometry><box size="0.012 0.0045 0.012"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 0.006" rpy="0 0 0"/><geometry><box size="0.012 0.0045 0.012"/></geometry></collision>
    <visual><origin xyz="0 0 0.027" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.03"/></geometry><material name="c"><color rgba="0.76 0.6 0.42 1"/></material></visual>
    <collision><origin xyz="0 0 0.027" rpy="0 0 0"/><geometry><box size="0.02 0.02 0.03"/></geometry></collision>
  </link>
</robot>
