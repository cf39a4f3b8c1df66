<robot name="pick-place_fixture">
  <link name="pick-place_fixture">
    <visual><origin xyz="0 0 -0.02" rpy="0 0 0"/><geometry><box size="0.08 0.08 0.04"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="0 0 -0.02" rpy="0 0 0"/><geometry><box size="0.08 0.08 0.04"/></geometry></collision>
  </link>
</robot>
