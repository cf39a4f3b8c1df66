<robot name="usb_holder">
  <link name="usb_holder">
    <visual><origin xyz="0.0105 0 -0.007" rpy="0 0 0"/><geometry><box size="0.006 0.0195 0.014"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="0.0105 0 -0.007" rpy="0 0 0"/><geometry><box size="0.006 0.0195 0.014"/></geometry></collision>
    <visual><origin xyz="4.13318e-19 0.00675 -0.007" rpy="0 0 1.57079633"/><geometry><box size="0.006 0.027 0.014"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="4.13318e-19 0.00675 -0.007" rpy="0 0 1.57079633"/><geometry><box size="0.006 0.027 0.014"/></geometry></collision>
    <visual><origin xyz="-0.0105 1.28588e-18 -0.007" rpy="0 0 3.14159265"/><geometry><box size="0.006 0.0195 0.014"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="-0.0105 1.28588e-18 -0.007" rpy="0 0 3.14159265"/><geometry><box size="0.006 0.0195 0.014"/></geometry></collision>
    <visual><origin xyz="-1.23995e-18 -0.00675 -0.007" rpy="0 -0 -1.57079633"/><geometry><box size="0.006 0.027 0.014"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="-1.23995e-18 -0.00675 -0.007" rpy="0 -0 -1.57079633"/><geometry><box size="0.006 0.027 0.014"/></geometry></collision>
  </link>
</robot>
