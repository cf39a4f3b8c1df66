<robot name="pipe_fixture">
  <link name="pipe_fixture">
    <visual><origin xyz="-0.042925 0 -0.0064" rpy="0 0 0"/><geometry><box size="0.012 0.02865 0.0122"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.042925 0 -0.0064" rpy="0 0 0"/><geometry><box size="0.012 0.02865 0.0122"/></geometry></collision>
    <visual><origin xyz="-0.042775 0 -0.00015" rpy="0 0 0"/><geometry><box size="0.0117 0.02865 0.0003"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.042775 0 -0.00015" rpy="0 0 0"/><geometry><box size="0.0117 0.02865 0.0003"/></geometry></collision>
    <visual><origin xyz="-0.048625 0 -0.0003" rpy="0 0.785398163 0"/><geometry><box size="0.000424264 0.02865 0.000424264"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.048625 0 -0.0003" rpy="0 0.785398163 0"/><geometry><box size="0.000424264 0.02865 0.000424264"/></geometry></collision>
    <visual><origin xyz="-0.055 0.008325 -0.0064" rpy="0 0 1.57079633"/><geometry><box size="0.012 0.03615 0.0122"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.055 0.008325 -0.0064" rpy="0 0 1.57079633"/><geometry><box size="0.012 0.03615 0.0122"/></geometry></collision>
    <visual><origin xyz="-0.055 0.008475 -0.00015" rpy="0 0 1.57079633"/><geometry><box size="0.0117 0.03615 0.0003"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.055 0.008475 -0.00015" rpy="0 0 1.57079633"/><geometry><box size="0.0117 0.03615 0.0003"/></geometry></collision>
    <visual><origin xyz="-0.055 0.002625 -0.0003" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.000424264 0.03615 0.000424264"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.055 0.002625 -0.0003" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.000424264 0.03615 0.000424264"/></geometry></collision>
    <visual><origin xyz="-0.067075 1.47876e-18 -0.0064" rpy="0 0 3.14159265"/><geometry><box size="0.012 0.02865 0.0122"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.067075 1.47876e-18 -0.0064" rpy="0 0 3.14159265"/><geometry><box size="0.012 0.02865 0.0122"/></geometry></collision>
    <visual><origin xyz="-0.067225 1.49713e-18 -0.00015" rpy="0 0 3.14159265"/><geometry><box size="0.0117 0.02865 0.0003"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.067225 1.49713e-18 -0.00015" rpy="0 0 3.14159265"/><geometry><box size="0.0117 0.02865 0.0003"/></geometry></collision>
    <visual><origin xyz="-0.061375 7.80712e-19 -0.0003" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.000424264 0.02865 0.000424264"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.061375 7.80712e-19 -0.0003" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.000424264 0.02865 0.000424264"/></geometry></collision>
    <visual><origin xyz="-0.055 -0.008325 -0.0064" rpy="0 -0 -1.57079633"/><geometry><box size="0.012 0.03615 0.0122"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.055 -0.008325 -0.0064" rpy="0 -0 -1.57079633"/><geometry><box size="0.012 0.03615 0.0122"/></geometry></collision>
    <visual><origin xyz="-0.055 -0.008475 -0.00015" rpy="0 -0 -1.57079633"/><geometry><box size="0.0117 0.03615 0.0003"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.055 -0.008475 -0.00015" rpy="0 -0 -1.57079633"/><geometry><box size="0.0117 0.03615 0.0003"/></geometry></collision>
    <visual><origin xyz="-0.055 -0.002625 -0.0003" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.000424264 0.03615 0.000424264"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.055 -0.002625 -0.0003" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.000424264 0.03615 0.000424264"/></geometry></collision>
    <visual><origin xyz="-0.055 0 -0.0165" rpy="0 0 0"/><geometry><box size="0.04 0.03 0.008"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.055 0 -0.0165" rpy="0 0 0"/><geometry><box size="0.04 0.03 0.008"/></geometry></collision>
    <visual><origin xyz="0.0131 0 -0.0105" rpy="0 0 0"/><geometry><box size="0.01 0.0151945 0.02"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.0131 0 -0.0105" rpy="0 0 0"/><geometry><box size="0.01 0.0151945 0.02"/></geometry></collision>
    <visual><origin xyz="0.01335 0 -0.00025" rpy="0 0 0"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.01335 0 -0.00025" rpy="0 0 0"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry></collision>
    <visual><origin xyz="0.0086 0 -0.0005" rpy="0 0.785398163 0"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.0086 0 -0.0005" rpy="0 0.785398163 0"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry></collision>
    <visual><origin xyz="0.0092631 0.0092631 -0.0105" rpy="0 0 0.785398163"/><geometry><box size="0.01 0.0151945 0.02"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.0092631 0.0092631 -0.0105" rpy="0 0 0.785398163"/><geometry><box size="0.01 0.0151945 0.02"/></geometry></collision>
    <visual><origin xyz="0.00943988 0.00943988 -0.00025" rpy="0 0 0.785398163"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.00943988 0.00943988 -0.00025" rpy="0 0 0.785398163"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry></collision>
    <visual><origin xyz="0.00608112 0.00608112 -0.0005" rpy="1.57009246e-16 0.785398163 0.785398163"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.00608112 0.00608112 -0.0005" rpy="1.57009246e-16 0.785398163 0.785398163"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry></collision>
    <visual><origin xyz="8.02144e-19 0.0131 -0.0105" rpy="0 0 1.57079633"/><geometry><box size="0.01 0.0151945 0.02"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="8.02144e-19 0.0131 -0.0105" rpy="0 0 1.57079633"/><geometry><box size="0.01 0.0151945 0.02"/></geometry></collision>
    <visual><origin xyz="8.17452e-19 0.01335 -0.00025" rpy="0 0 1.57079633"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="8.17452e-19 0.01335 -0.00025" rpy="0 0 1.57079633"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry></collision>
    <visual><origin xyz="5.26598e-19 0.0086 -0.0005" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="5.26598e-19 0.0086 -0.0005" rpy="-1.57009246e-16 0.785398163 1.57079633"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry></collision>
    <visual><origin xyz="-0.0092631 0.0092631 -0.0105" rpy="0 0 2.35619449"/><geometry><box size="0.01 0.0151945 0.02"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.0092631 0.0092631 -0.0105" rpy="0 0 2.35619449"/><geometry><box size="0.01 0.0151945 0.02"/></geometry></collision>
    <visual><origin xyz="-0.00943988 0.00943988 -0.00025" rpy="0 0 2.35619449"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.00943988 0.00943988 -0.00025" rpy="0 0 2.35619449"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry></collision>
    <visual><origin xyz="-0.00608112 0.00608112 -0.0005" rpy="-1.57009246e-16 0.785398163 2.35619449"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.00608112 0.00608112 -0.0005" rpy="-1.57009246e-16 0.785398163 2.35619449"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry></collision>
    <visual><origin xyz="-0.0131 1.60429e-18 -0.0105" rpy="0 0 3.14159265"/><geometry><box size="0.01 0.0151945 0.02"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.0131 1.60429e-18 -0.0105" rpy="0 0 3.14159265"/><geometry><box size="0.01 0.0151945 0.02"/></geometry></collision>
    <visual><origin xyz="-0.01335 1.6349e-18 -0.00025" rpy="0 0 3.14159265"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.01335 1.6349e-18 -0.00025" rpy="0 0 3.14159265"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry></collision>
    <visual><origin xyz="-0.0086 1.0532e-18 -0.0005" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.0086 1.0532e-18 -0.0005" rpy="-8.71576399e-33 0.785398163 3.14159265"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry></collision>
    <visual><origin xyz="-0.0092631 -0.0092631 -0.0105" rpy="0 -0 -2.35619449"/><geometry><box size="0.01 0.0151945 0.02"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.0092631 -0.0092631 -0.0105" rpy="0 -0 -2.35619449"/><geometry><box size="0.01 0.0151945 0.02"/></geometry></collision>
    <visual><origin xyz="-0.00943988 -0.00943988 -0.00025" rpy="0 -0 -2.35619449"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.00943988 -0.00943988 -0.00025" rpy="0 -0 -2.35619449"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry></collision>
    <visual><origin xyz="-0.00608112 -0.00608112 -0.0005" rpy="7.85046229e-17 0.785398163 -2.35619449"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-0.00608112 -0.00608112 -0.0005" rpy="7.85046229e-17 0.785398163 -2.35619449"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry></collision>
    <visual><origin xyz="-2.40643e-18 -0.0131 -0.0105" rpy="0 -0 -1.57079633"/><geometry><box size="0.01 0.0151945 0.02"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-2.40643e-18 -0.0131 -0.0105" rpy="0 -0 -1.57079633"/><geometry><box size="0.01 0.0151945 0.02"/></geometry></collision>
    <visual><origin xyz="-2.45236e-18 -0.01335 -0.00025" rpy="0 -0 -1.57079633"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-2.45236e-18 -0.01335 -0.00025" rpy="0 -0 -1.57079633"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry></collision>
    <visual><origin xyz="-1.57979e-18 -0.0086 -0.0005" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="-1.57979e-18 -0.0086 -0.0005" rpy="0 0.785398163 -1.57079633"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry></collision>
    <visual><origin xyz="0.0092631 -0.0092631 -0.0105" rpy="0 -0 -0.785398163"/><geometry><box size="0.01 0.0151945 0.02"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.0092631 -0.0092631 -0.0105" rpy="0 -0 -0.785398163"/><geometry><box size="0.01 0.0151945 0.02"/></geometry></collision>
    <visual><origin xyz="0.00943988 -0.00943988 -0.00025" rpy="0 -0 -0.785398163"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.00943988 -0.00943988 -0.00025" rpy="0 -0 -0.785398163"/><geometry><box size="0.0095 0.0151945 0.0005"/></geometry></collision>
    <visual><origin xyz="0.00608112 -0.00608112 -0.0005" rpy="-7.85046229e-17 0.785398163 -0.785398163"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry><material name="c"><color rgba="0.3 0.45 0.7 1"/></material></visual>
    <collision><origin xyz="0.00608112 -0.00608112 -0.0005" rpy="-7.85046229e-17 0.785398163 -0.785398163"/><geometry><box size="0.000707107 0.0151945 0.000707107"/></geometry></collision>
    <visual><origin xyz="0 0 -0.0255" rpy="0 0 0"/><geometry><box size="0.11 0.05 0.01"/></geometry><material name="c"><color rgba="0.55 0.55 0.5 1"/></material></visual>
    <collision><origin xyz="0 0 -0.0255" rpy="0 0 0"/><geometry><box size="0.11 0.05 0.01"/></geometry></collision>
  </link>
</robot>
