<?xml version="1.0"?>
<!-- A planar three-joint finger with a balanced tendon map (eq. 11), four tendons.
     ILLUSTRATIVE EXAMPLE: every number in this file (geometry, masses, inertias, limits,
     damping, friction, radii, bounds) is invented for the example, not measured. SI units. -->
<robot name="balanced_3dof" xmlns:sinew="urn:sinew:tendon:1">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.0225 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="8.1e-07" ixy="0" ixz="0" iyy="3.78e-06" iyz="0" izz="3.78e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
    </visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.0125 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="3.2e-07" ixy="0" ixz="0" iyy="6.808e-07" iyz="0" izz="6.808e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0125 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.008" length="0.025"/></geometry>
    </visual>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <mass value="0.006"/>
      <inertia ixx="1.47e-07" ixy="0" ixz="0" iyy="2.735e-07" iyz="0" izz="2.735e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.01 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.007" length="0.02"/></geometry>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="1.6" effort="2.0" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.045 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="2.0" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="2.0" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <!-- Every row of R sums to zero (eq. 11), so equal tensions give no torque: a balanced
       configuration, a = all equal, and the paper's algorithm needs no iteration. -->
  <sinew:finger name="finger" joints="joint1 joint2 joint3">
    <sinew:tension min="2.0" max="60.0"/>
    <sinew:tendon name="balanced_t1">
      <sinew:route joint="joint1" radius="0.008"/>
      <sinew:route joint="joint2" radius="0.006"/>
      <sinew:route joint="joint3" radius="0.005"/>
    </sinew:tendon>
    <sinew:tendon name="balanced_t2">
      <sinew:route joint="joint1" radius="-0.008"/>
      <sinew:route joint="joint2" radius="0.006"/>
      <sinew:route joint="joint3" radius="-0.005"/>
    </sinew:tendon>
    <sinew:tendon name="balanced_t3">
      <sinew:route joint="joint1" radius="0.008"/>
      <sinew:route joint="joint2" radius="-0.006"/>
      <sinew:route joint="joint3" radius="-0.005"/>
    </sinew:tendon>
    <sinew:tendon name="balanced_t4">
      <sinew:route joint="joint1" radius="-0.008"/>
      <sinew:route joint="joint2" radius="-0.006"/>
      <sinew:route joint="joint3" radius="0.005"/>
    </sinew:tendon>
  </sinew:finger>
</robot>
