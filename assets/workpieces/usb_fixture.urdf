<robot name="usb_fixture">
  <link name="usb_fixture">
    <visual><origin xyz="0.012075 0 -0.0064" rpy="0 0 0"/><geometry><box size="0.012 0.02865 0.0122"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.012075 0 -0.0064" rpy="0 0 0"/><geometry><box size="0.012 0.02865 0.0122"/></geometry></collision>
    <visual><origin xyz="0.012225 0 -0.00015" rpy="0 0 0"/><geometry><box size="0.0117 0.02865 0.0003"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.012225 0 -0.00015" rpy="0 0 0"/><geometry><box size="0.0117 0.02865 0.0003"/></geometry></collision>
    <visual><origin xyz="0.006375 0 -0.0003" rpy="0 0.785398163 0"/><geometry><box size="0.000424264 0.02865 0.000424264"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.006375 0 -0.0003" rpy="0 0.785398163 0"/><geometry><box size="0.000424264 0.02865 0.000424264"/></geometry></collision>
    <visual><origin xyz="5.09759e-19 0.008325 -0.0064" rpy="0 0 1.57079633"/><geometry><box size="0.012 0.03615 0.0122"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="5.09759e-19 0.008325 -0.0064" rpy="0 0 1.57079633"/><geometry><box size="0.012 0.03615 0.0122"/></geometry></collision>
    <visual><origin xyz="5.18944e-19 0.008475 -0.00015" rpy="0 0 1.57079633"/><geometry><box size="0.0117 0.03615 0.0003"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="5.18944e-19 0.008475 -0.00015" rpy="0 0 1.57079633"/><geometry><box size="0.0117 0.03615 0.0003"/></geometry></collision>
    <visual><origin xyz="1.60735e-19 0.002625 -0.0003" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.000424264 0.03615 0.000424264"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="1.60735e-19 0.002625 -0.0003" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.000424264 0.03615 0.000424264"/></geometry></collision>
    <visual><origin xyz="-0.012075 1.47876e-18 -0.0064" rpy="0 0 3.14159265"/><geometry><box size="0.012 0.02865 0.0122"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.012075 1.47876e-18 -0.0064" rpy="0 0 3.14159265"/><geometry><box size="0.012 0.02865 0.0122"/></geometry></collision>
    <visual><origin xyz="-0.012225 1.49713e-18 -0.00015" rpy="0 0 3.14159265"/><geometry><box size="0.0117 0.02865 0.0003"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.012225 1.49713e-18 -0.00015" rpy="0 0 3.14159265"/><geometry><box size="0.0117 0.02865 0.0003"/></geometry></collision>
    <visual><origin xyz="-0.006375 7.80712e-19 -0.0003" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.000424264 0.02865 0.000424264"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.006375 7.80712e-19 -0.0003" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.000424264 0.02865 0.000424264"/></geometry></collision>
    <visual><origin xyz="-1.52928e-18 -0.008325 -0.0064" rpy="0 -0 -1.57079633"/><geometry><box size="0.012 0.03615 0.0122"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-1.52928e-18 -0.008325 -0.0064" rpy="0 -0 -1.57079633"/><geometry><box size="0.012 0.03615 0.0122"/></geometry></collision>
    <visual><origin xyz="-1.55683e-18 -0.008475 -0.00015" rpy="0 -0 -1.57079633"/><geometry><box size="0.0117 0.03615 0.0003"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-1.55683e-18 -0.008475 -0.00015" rpy="0 -0 -1.57079633"/><geometry><box size="0.0117 0.03615 0.0003"/></geometry></collision>
    <visual><origin xyz="-4.82205e-19 -0.002625 -0.0003" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.000424264 0.03615 0.000424264"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-4.82205e-19 -0.002625 -0.0003" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.000424264 0.03615 0.000424264"/></geometry></collision>
    <visual><origin xyz="0 0 -0.0175" rpy="0 0 0"/><geometry><box size="0.06 0.05 0.01"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0175" rpy="0 0 0"/><geometry><box size="0.06 0.05 0.01"/></geometry></collision>
  </link>
</robot>
