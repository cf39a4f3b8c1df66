<robot name="put-down_fixture">
  <link name="put-down_fixture">
    <visual><origin xyz="0 0 -0.0005" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.001"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0005" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.001"/></geometry></collision>
  </link>
</robot>
