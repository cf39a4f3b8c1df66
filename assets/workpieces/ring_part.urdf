<robot name="ring_part">
  <link name="ring_part">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
    <visual><origin xyz="0.0126 0 0.0065" rpy="-0 0 0"/><geometry><box size="0.005 0.0127092 0.011"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0.0126 0 0.0065" rpy="-0 0 0"/><geometry><box size="0.005 0.0127092 0.011"/></geometry></collision>
    <visual><origin xyz="0.0131 0 0.0005" rpy="-0 0 0"/><geometry><box size="0.004 0.0127092 0.001"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0.0131 0 0.0005" rpy="-0 0 0"/><geometry><box size="0.004 0.0127092 0.001"/></geometry></collision>
    <visual><origin xyz="0.0111 0 0.001" rpy="-0 -0.785398163 0"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0.0111 0 0.001" rpy="-0 -0.785398163 0"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry></collision>
    <visual><origin xyz="0.00890955 0.00890955 0.0065" rpy="-0 0 0.785398163"/><geometry><box size="0.005 0.0127092 0.011"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0.00890955 0.00890955 0.0065" rpy="-0 0 0.785398163"/><geometry><box size="0.005 0.0127092 0.011"/></geometry></collision>
    <visual><origin xyz="0.0092631 0.0092631 0.0005" rpy="-0 0 0.785398163"/><geometry><box size="0.004 0.0127092 0.001"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0.0092631 0.0092631 0.0005" rpy="-0 0 0.785398163"/><geometry><box size="0.004 0.0127092 0.001"/></geometry></collision>
    <visual><origin xyz="0.00784889 0.00784889 0.001" rpy="-1.57009246e-16 -0.785398163 0.785398163"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0.00784889 0.00784889 0.001" rpy="-1.57009246e-16 -0.785398163 0.785398163"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry></collision>
    <visual><origin xyz="7.71527e-19 0.0126 0.0065" rpy="-0 0 1.57079633"/><geometry><box size="0.005 0.0127092 0.011"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="7.71527e-19 0.0126 0.0065" rpy="-0 0 1.57079633"/><geometry><box size="0.005 0.0127092 0.011"/></geometry></collision>
    <visual><origin xyz="8.02144e-19 0.0131 0.0005" rpy="-0 0 1.57079633"/><geometry><box size="0.004 0.0127092 0.001"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="8.02144e-19 0.0131 0.0005" rpy="-0 0 1.57079633"/><geometry><box size="0.004 0.0127092 0.001"/></geometry></collision>
    <visual><origin xyz="6.79679e-19 0.0111 0.001" rpy="1.57009246e-16 -0.785398163 1.57079633"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="6.79679e-19 0.0111 0.001" rpy="1.57009246e-16 -0.785398163 1.57079633"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry></collision>
    <visual><origin xyz="-0.00890955 0.00890955 0.0065" rpy="-0 0 2.35619449"/><geometry><box size="0.005 0.0127092 0.011"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-0.00890955 0.00890955 0.0065" rpy="-0 0 2.35619449"/><geometry><box size="0.005 0.0127092 0.011"/></geometry></collision>
    <visual><origin xyz="-0.0092631 0.0092631 0.0005" rpy="-0 0 2.35619449"/><geometry><box size="0.004 0.0127092 0.001"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-0.0092631 0.0092631 0.0005" rpy="-0 0 2.35619449"/><geometry><box size="0.004 0.0127092 0.001"/></geometry></collision>
    <visual><origin xyz="-0.00784889 0.00784889 0.001" rpy="1.57009246e-16 -0.785398163 2.35619449"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-0.00784889 0.00784889 0.001" rpy="1.57009246e-16 -0.785398163 2.35619449"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry></collision>
    <visual><origin xyz="-0.0126 1.54305e-18 0.0065" rpy="-0 0 3.14159265"/><geometry><box size="0.005 0.0127092 0.011"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-0.0126 1.54305e-18 0.0065" rpy="-0 0 3.14159265"/><geometry><box size="0.005 0.0127092 0.011"/></geometry></collision>
    <visual><origin xyz="-0.0131 1.60429e-18 0.0005" rpy="-0 0 3.14159265"/><geometry><box size="0.004 0.0127092 0.001"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-0.0131 1.60429e-18 0.0005" rpy="-0 0 3.14159265"/><geometry><box size="0.004 0.0127092 0.001"/></geometry></collision>
    <visual><origin xyz="-0.0111 1.35936e-18 0.001" rpy="8.71576399e-33 -0.785398163 3.14159265"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-0.0111 1.35936e-18 0.001" rpy="8.71576399e-33 -0.785398163 3.14159265"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry></collision>
    <visual><origin xyz="-0.00890955 -0.00890955 0.0065" rpy="0 0 -2.35619449"/><geometry><box size="0.005 0.0127092 0.011"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-0.00890955 -0.00890955 0.0065" rpy="0 0 -2.35619449"/><geometry><box size="0.005 0.0127092 0.011"/></geometry></collision>
    <visual><origin xyz="-0.0092631 -0.0092631 0.0005" rpy="0 0 -2.35619449"/><geometry><box size="0.004 0.0127092 0.001"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-0.0092631 -0.0092631 0.0005" rpy="0 0 -2.35619449"/><geometry><box size="0.004 0.0127092 0.001"/></geometry></collision>
    <visual><origin xyz="-0.00784889 -0.00784889 0.001" rpy="-7.85046229e-17 -0.785398163 -2.35619449"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-0.00784889 -0.00784889 0.001" rpy="-7.85046229e-17 -0.785398163 -2.35619449"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry></collision>
    <visual><origin xyz="-2.31458e-18 -0.0126 0.0065" rpy="0 0 -1.57079633"/><geometry><box size="0.005 0.0127092 0.011"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-2.31458e-18 -0.0126 0.0065" rpy="0 0 -1.57079633"/><geometry><box size="0.005 0.0127092 0.011"/></geometry></collision>
    <visual><origin xyz="-2.40643e-18 -0.0131 0.0005" rpy="0 0 -1.57079633"/><geometry><box size="0.004 0.0127092 0.001"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-2.40643e-18 -0.0131 0.0005" rpy="0 0 -1.57079633"/><geometry><box size="0.004 0.0127092 0.001"/></geometry></collision>
    <visual><origin xyz="-2.03904e-18 -0.0111 0.001" rpy="0 -0.785398163 -1.57079633"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="-2.03904e-18 -0.0111 0.001" rpy="0 -0.785398163 -1.57079633"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry></collision>
    <visual><origin xyz="0.00890955 -0.00890955 0.0065" rpy="0 0 -0.785398163"/><geometry><box size="0.005 0.0127092 0.011"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0.00890955 -0.00890955 0.0065" rpy="0 0 -0.785398163"/><geometry><box size="0.005 0.0127092 0.011"/></geometry></collision>
    <visual><origin xyz="0.0092631 -0.0092631 0.0005" rpy="0 0 -0.785398163"/><geometry><box size="0.004 0.0127092 0.001"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0.0092631 -0.0092631 0.0005" rpy="0 0 -0.785398163"/><geometry><box size="0.004 0.0127092 0.001"/></geometry></collision>
    <visual><origin xyz="0.00784889 -0.00784889 0.001" rpy="7.85046229e-17 -0.785398163 -0.785398163"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry><material name="c"><color rgba="0.7 0.72 0.75 1"/></material></visual>
    <collision><origin xyz="0.00784889 -0.00784889 0.001" rpy="7.85046229e-17 -0.785398163 -0.785398163"/><geometry><box size="0.00141421 0.0127092 0.00141421"/></geometry></collision>
  </link>
</robot>
