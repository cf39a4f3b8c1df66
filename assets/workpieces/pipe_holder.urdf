<robot name="pipe_holder">
  <link name="pipe_holder">
    <visual><origin xyz="0.0125 0 -0.011" rpy="0 0 0"/><geometry><box size="0.006 0.0130406 0.022"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="0.0125 0 -0.011" rpy="0 0 0"/><geometry><box size="0.006 0.0130406 0.022"/></geometry></collision>
    <visual><origin xyz="0.00883883 0.00883883 -0.011" rpy="0 0 0.785398163"/><geometry><box size="0.006 0.0130406 0.022"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="0.00883883 0.00883883 -0.011" rpy="0 0 0.785398163"/><geometry><box size="0.006 0.0130406 0.022"/></geometry></collision>
    <visual><origin xyz="7.65404e-19 0.0125 -0.011" rpy="0 0 1.57079633"/><geometry><box size="0.006 0.0130406 0.022"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="7.65404e-19 0.0125 -0.011" rpy="0 0 1.57079633"/><geometry><box size="0.006 0.0130406 0.022"/></geometry></collision>
    <visual><origin xyz="-0.00883883 0.00883883 -0.011" rpy="0 0 2.35619449"/><geometry><box size="0.006 0.0130406 0.022"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="-0.00883883 0.00883883 -0.011" rpy="0 0 2.35619449"/><geometry><box size="0.006 0.0130406 0.022"/></geometry></collision>
    <visual><origin xyz="-0.0125 1.53081e-18 -0.011" rpy="0 0 3.14159265"/><geometry><box size="0.006 0.0130406 0.022"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="-0.0125 1.53081e-18 -0.011" rpy="0 0 3.14159265"/><geometry><box size="0.006 0.0130406 0.022"/></geometry></collision>
    <visual><origin xyz="-0.00883883 -0.00883883 -0.011" rpy="0 -0 -2.35619449"/><geometry><box size="0.006 0.0130406 0.022"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="-0.00883883 -0.00883883 -0.011" rpy="0 -0 -2.35619449"/><geometry><box size="0.006 0.0130406 0.022"/></geometry></collision>
    <visual><origin xyz="-2.29621e-18 -0.0125 -0.011" rpy="0 -0 -1.57079633"/><geometry><box size="0.006 0.0130406 0.022"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="-2.29621e-18 -0.0125 -0.011" rpy="0 -0 -1.57079633"/><geometry><box size="0.006 0.0130406 0.022"/></geometry></collision>
    <visual><origin xyz="0.00883883 -0.00883883 -0.011" rpy="0 -0 -0.785398163"/><geometry><box size="0.006 0.0130406 0.022"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="0.00883883 -0.00883883 -0.011" rpy="0 -0 -0.785398163"/><geometry><box size="0.006 0.0130406 0.022"/></geometry></collision>
  </link>
</robot>
