<robot name="ring_fixture">
  <link name="ring_fixture">
    <visual><origin xyz="0 0 -0.01" rpy="0 0 0"/><geometry><box size="0.02 0.00828427 0.02"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.01" rpy="0 0 0"/><geometry><box size="0.02 0.00828427 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 -0.01" rpy="0 0 0.785398163"/><geometry><box size="0.02 0.00828427 0.02"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.01" rpy="0 0 0.785398163"/><geometry><box size="0.02 0.00828427 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 -0.01" rpy="0 0 1.57079633"/><geometry><box size="0.02 0.00828427 0.02"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.01" rpy="0 0 1.57079633"/><geometry><box size="0.02 0.00828427 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 -0.01" rpy="0 0 2.35619449"/><geometry><box size="0.02 0.00828427 0.02"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0 0 -0.01" rpy="0 0 2.35619449"/><geometry><box size="0.02 0.00828427 0.02"/></geometry></collision>
    <visual><origin xyz="0 0 -0.035" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.03"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0 0 -0.035" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.03"/></geometry></collision>
  </link>
</robot>
