<?xml version="1.0"?>
<!-- A thumb: CMC abduction (z) and flexion (y), MCP and IP flexion (y); five tendons.
     ILLUSTRATIVE EXAMPLE: every number in this file (geometry, masses, inertias, limits,
     damping, friction, radii, bounds) is invented for the example, not measured. SI units. -->
<robot name="thumb_4dof" xmlns:sinew="urn:sinew:tendon:1">
  <link name="base"/>
  <link name="trapezium">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.004"/>
      <inertia ixx="1.28e-07" ixy="0" ixz="0" iyy="6.4e-08" iyz="0" izz="6.4e-08"/>
    </inertial>
  </link>
  <link name="metacarpal">
    <inertial>
      <origin xyz="0.0225 0 0" rpy="0 0 0"/>
      <mass value="0.025"/>
      <inertia ixx="1.25e-06" ixy="0" ixz="0" iyy="4.844e-06" iyz="0" izz="4.844e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.01" length="0.045"/></geometry>
    </visual>
  </link>
  <link name="proximal_phalanx">
    <inertial>
      <origin xyz="0.016 0 0" rpy="0 0 0"/>
      <mass value="0.012"/>
      <inertia ixx="4.86e-07" ixy="0" ixz="0" iyy="1.267e-06" iyz="0" izz="1.267e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.016 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.032"/></geometry>
    </visual>
  </link>
  <link name="distal_phalanx">
    <inertial>
      <origin xyz="0.0125 0 0" rpy="0 0 0"/>
      <mass value="0.007"/>
      <inertia ixx="2.24e-07" ixy="0" ixz="0" iyy="4.766e-07" iyz="0" izz="4.766e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0125 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.008" length="0.025"/></geometry>
    </visual>
  </link>
  <joint name="cmc_abduction" type="revolute">
    <parent link="base"/>
    <child link="trapezium"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="cmc_flexion" type="revolute">
    <parent link="trapezium"/>
    <child link="metacarpal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="1.0" effort="2.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="mcp" type="revolute">
    <parent link="metacarpal"/>
    <child link="proximal_phalanx"/>
    <origin xyz="0.045 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.2" effort="2.0" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="ip" type="revolute">
    <parent link="proximal_phalanx"/>
    <child link="distal_phalanx"/>
    <origin xyz="0.032 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.4" effort="1.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <!-- Five tendons for four joints; R was built so that its null vector is proportional
       to (1, 1.2, 0.9, 1.1, 1), all positive (tendon-controllable, eq. 9 factor 4/3). -->
  <sinew:finger name="thumb" joints="cmc_abduction cmc_flexion mcp ip">
    <sinew:tension min="3.0" max="120.0"/>
    <sinew:tendon name="thumb_t1">
      <sinew:route joint="cmc_abduction" radius="0.007"/>
      <sinew:route joint="cmc_flexion" radius="0.009"/>
      <sinew:route joint="mcp" radius="0.006"/>
      <sinew:route joint="ip" radius="0.003"/>
    </sinew:tendon>
    <sinew:tendon name="thumb_t2">
      <sinew:route joint="cmc_abduction" radius="-0.007"/>
      <sinew:route joint="cmc_flexion" radius="0.009"/>
      <sinew:route joint="mcp" radius="-0.006"/>
      <sinew:route joint="ip" radius="-0.003"/>
    </sinew:tendon>
    <sinew:tendon name="thumb_t3">
      <sinew:route joint="cmc_abduction" radius="0.005"/>
      <sinew:route joint="cmc_flexion" radius="-0.008"/>
      <sinew:route joint="mcp" radius="-0.006"/>
      <sinew:route joint="ip" radius="0.004"/>
    </sinew:tendon>
    <sinew:tendon name="thumb_t4">
      <sinew:route joint="cmc_abduction" radius="-0.005"/>
      <sinew:route joint="cmc_flexion" radius="-0.008"/>
      <sinew:route joint="mcp" radius="0.006"/>
    </sinew:tendon>
    <sinew:tendon name="thumb_t5">
      <sinew:route joint="cmc_abduction" radius="0.0024"/>
      <sinew:route joint="cmc_flexion" radius="-0.0038"/>
      <sinew:route joint="ip" radius="-0.003"/>
    </sinew:tendon>
  </sinew:finger>
</robot>
