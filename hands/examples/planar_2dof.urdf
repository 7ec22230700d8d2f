<?xml version="1.0"?>
<!-- A planar finger: two pitch joints, three tendons (n + 1 = 3).
     ILLUSTRATIVE EXAMPLE: every number in this file (geometry, masses, inertias, limits,
     damping, friction, radii, bounds) is invented for the example, not measured. SI units. -->
<robot name="planar_2dof" xmlns:sinew="urn:sinew:tendon:1">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="4.8e-07" ixy="0" ixz="0" iyy="2.24e-06" iyz="0" izz="2.24e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.008" length="0.04"/></geometry>
    </visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.008"/>
      <inertia ixx="1.96e-07" ixy="0" ixz="0" iyy="6.98e-07" iyz="0" izz="6.98e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.007" length="0.03"/></geometry>
    </visual>
  </link>
  <link name="tip"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="1.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="1.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="tip_fixed" type="fixed">
    <parent link="link2"/>
    <child link="tip"/>
    <origin xyz="0.030 0 0" rpy="0 0 0"/>
  </joint>
  <!-- Tendons 1 and 2 pull joint 1 both ways and both flex joint 2; tendon 3 extends
       joint 2. Null vector of R: (1, 1, 4/3) up to scale, so the finger is tendon-controllable
       but not balanced (eq. 9 factor 4/3). W defaults to the null vector. -->
  <sinew:finger name="finger" joints="joint1 joint2">
    <sinew:tension min="5.0" max="100.0"/>
    <sinew:tendon name="planar_t1">
      <sinew:route joint="joint1" radius="0.01"/>
      <sinew:route joint="joint2" radius="0.008"/>
    </sinew:tendon>
    <sinew:tendon name="planar_t2">
      <sinew:route joint="joint1" radius="-0.01"/>
      <sinew:route joint="joint2" radius="0.008"/>
    </sinew:tendon>
    <sinew:tendon name="planar_t3">
      <sinew:route joint="joint2" radius="-0.012"/>
    </sinew:tendon>
  </sinew:finger>
</robot>
