<robot name="pipe_part">
  <link name="pipe_part">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
    <visual><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><box size="0.016 0.00662742 0.02"/></geometry><material name="c"><color rgba="0.85 0.85 0.8 1"/></material></visual>
    <collision><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><box size="0.016 0.00662742 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 0.01" rpy="0 0 0.785398163"/><geometry><box size="0.016 0.00662742 0.02"/></geometry><material name="c"><color rgba="0.85 0.85 0.8 1"/></material></visual>
    <collision><origin xyz="0 0 0.01" rpy="0 0 0.785398163"/><geometry><box size="0.016 0.00662742 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 0.01" rpy="0 0 1.57079633"/><geometry><box size="0.016 0.00662742 0.02"/></geometry><material name="c"><color rgba="0.85 0.85 0.8 1"/></material></visual>
    <collision><origin xyz="0 0 0.01" rpy="0 0 1.57079633"/><geometry><box size="0.016 0.00662742 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 0.01" rpy="0 0 2.35619449"/><geometry><box size="0.016 0.00662742 0.02"/></geometry><material name="c"><color rgba="0.85 0.85 0.8 1"/></material></visual>
    <collision><origin xyz="0 0 0.01" rpy="0 0 2.35619449"/><geometry><box size="0.016 0.00662742 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 0.0325" rpy="0 0 0"/><geometry><box size="0.025 0.025 0.025"/></geometry><material name="c"><color rgba="0.76 0.6 0.42 1"/></material></visual>
    <collision><origin xyz="0 0 0.0325" rpy="0 0 0"/><geometry><box size="0.025 0.025 0.025"/></geometry></collision>
  </link>
</robot>
