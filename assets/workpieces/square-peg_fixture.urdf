<robot name="square-peg_fixture">
  <link name="square-peg_fixture">
    <visual><origin xyz="0.01775 0 -0.013" rpy="0 0 0"/><geometry><box size="0.015 0.0505 0.024"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.01775 0 -0.013" rpy="0 0 0"/><geometry><box size="0.015 0.0505 0.024"/></geometry></collision>
    <visual><origin xyz="0.01825 0 -0.0005" rpy="0 0 0"/><geometry><box size="0.014 0.0505 0.001"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.01825 0 -0.0005" rpy="0 0 0"/><geometry><box size="0.014 0.0505 0.001"/></geometry></collision>
    <visual><origin xyz="0.01125 0 -0.001" rpy="0 0.785398163 0"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.01125 0 -0.001" rpy="0 0.785398163 0"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry></collision>
    <visual><origin xyz="1.08687e-18 0.01775 -0.013" rpy="0 0 1.57079633"/><geometry><box size="0.015 0.0505 0.024"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="1.08687e-18 0.01775 -0.013" rpy="0 0 1.57079633"/><geometry><box size="0.015 0.0505 0.024"/></geometry></collision>
    <visual><origin xyz="1.11749e-18 0.01825 -0.0005" rpy="0 0 1.57079633"/><geometry><box size="0.014 0.0505 0.001"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="1.11749e-18 0.01825 -0.0005" rpy="0 0 1.57079633"/><geometry><box size="0.014 0.0505 0.001"/></geometry></collision>
    <visual><origin xyz="6.88864e-19 0.01125 -0.001" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="6.88864e-19 0.01125 -0.001" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry></collision>
    <visual><origin xyz="-0.01775 2.17375e-18 -0.013" rpy="0 0 3.14159265"/><geometry><box size="0.015 0.0505 0.024"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.01775 2.17375e-18 -0.013" rpy="0 0 3.14159265"/><geometry><box size="0.015 0.0505 0.024"/></geometry></collision>
    <visual><origin xyz="-0.01825 2.23498e-18 -0.0005" rpy="0 0 3.14159265"/><geometry><box size="0.014 0.0505 0.001"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.01825 2.23498e-18 -0.0005" rpy="0 0 3.14159265"/><geometry><box size="0.014 0.0505 0.001"/></geometry></collision>
    <visual><origin xyz="-0.01125 1.37773e-18 -0.001" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.01125 1.37773e-18 -0.001" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry></collision>
    <visual><origin xyz="-3.26062e-18 -0.01775 -0.013" rpy="0 -0 -1.57079633"/><geometry><box size="0.015 0.0505 0.024"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-3.26062e-18 -0.01775 -0.013" rpy="0 -0 -1.57079633"/><geometry><box size="0.015 0.0505 0.024"/></geometry></collision>
    <visual><origin xyz="-3.35247e-18 -0.01825 -0.0005" rpy="0 -0 -1.57079633"/><geometry><box size="0.014 0.0505 0.001"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-3.35247e-18 -0.01825 -0.0005" rpy="0 -0 -1.57079633"/><geometry><box size="0.014 0.0505 0.001"/></geometry></collision>
    <visual><origin xyz="-2.06659e-18 -0.01125 -0.001" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-2.06659e-18 -0.01125 -0.001" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry></collision>
    <visual><origin xyz="0.08775 0 -0.013" rpy="0 0 0"/><geometry><box size="0.015 0.0505 0.024"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.08775 0 -0.013" rpy="0 0 0"/><geometry><box size="0.015 0.0505 0.024"/></geometry></collision>
    <visual><origin xyz="0.08825 0 -0.0005" rpy="0 0 0"/><geometry><box size="0.014 0.0505 0.001"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.08825 0 -0.0005" rpy="0 0 0"/><geometry><box size="0.014 0.0505 0.001"/></geometry></collision>
    <visual><origin xyz="0.08125 0 -0.001" rpy="0 0.785398163 0"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.08125 0 -0.001" rpy="0 0.785398163 0"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry></collision>
    <visual><origin xyz="0.07 0.01775 -0.013" rpy="0 0 1.57079633"/><geometry><box size="0.015 0.0505 0.024"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.07 0.01775 -0.013" rpy="0 0 1.57079633"/><geometry><box size="0.015 0.0505 0.024"/></geometry></collision>
    <visual><origin xyz="0.07 0.01825 -0.0005" rpy="0 0 1.57079633"/><geometry><box size="0.014 0.0505 0.001"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.07 0.01825 -0.0005" rpy="0 0 1.57079633"/><geometry><box size="0.014 0.0505 0.001"/></geometry></collision>
    <visual><origin xyz="0.07 0.01125 -0.001" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.07 0.01125 -0.001" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry></collision>
    <visual><origin xyz="0.05225 2.17375e-18 -0.013" rpy="0 0 3.14159265"/><geometry><box size="0.015 0.0505 0.024"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.05225 2.17375e-18 -0.013" rpy="0 0 3.14159265"/><geometry><box size="0.015 0.0505 0.024"/></geometry></collision>
    <visual><origin xyz="0.05175 2.23498e-18 -0.0005" rpy="0 0 3.14159265"/><geometry><box size="0.014 0.0505 0.001"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.05175 2.23498e-18 -0.0005" rpy="0 0 3.14159265"/><geometry><box size="0.014 0.0505 0.001"/></geometry></collision>
    <visual><origin xyz="0.05875 1.37773e-18 -0.001" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.05875 1.37773e-18 -0.001" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry></collision>
    <visual><origin xyz="0.07 -0.01775 -0.013" rpy="0 -0 -1.57079633"/><geometry><box size="0.015 0.0505 0.024"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.07 -0.01775 -0.013" rpy="0 -0 -1.57079633"/><geometry><box size="0.015 0.0505 0.024"/></geometry></collision>
    <visual><origin xyz="0.07 -0.01825 -0.0005" rpy="0 -0 -1.57079633"/><geometry><box size="0.014 0.0505 0.001"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.07 -0.01825 -0.0005" rpy="0 -0 -1.57079633"/><geometry><box size="0.014 0.0505 0.001"/></geometry></collision>
    <visual><origin xyz="0.07 -0.01125 -0.001" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.07 -0.01125 -0.001" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.00141421 0.0505 0.00141421"/></geometry></collision>
    <visual><origin xyz="0.035 0 -0.03" rpy="0 0 0"/><geometry><box size="0.13 0.06 0.01"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="0.035 0 -0.03" rpy="0 0 0"/><geometry><box size="0.13 0.06 0.01"/></geometry></collision>
  </link>
</robot>
