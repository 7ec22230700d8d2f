<?xml version="1.0"?>
<!-- A three-finger gripper on one palm: a two-joint finger ("left", the finger of
     planar_2dof.urdf), a one-joint hook ("hook", with a passive nail on a movable joint that no
     finger lists, so the simulator locks it and keeps its mass), and the four-joint thumb of
     thumb_4dof.urdf opposing them. Three tendon maps of different size in one hand file.
     ILLUSTRATIVE EXAMPLE: every number in this file (geometry, masses, inertias, limits,
     damping, friction, radii, bounds) is invented for the example, not measured. SI units. -->
<robot name="gripper_3finger" xmlns:sinew="urn:sinew:tendon:1">
  <link name="palm">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </link>
  <link name="left_mount"/>
  <joint name="left_mount_fixed" type="fixed">
    <parent link="palm"/>
    <child link="left_mount"/>
    <origin xyz="0.06 0.02 0" rpy="0 0 0"/>
  </joint>
  <link name="thumb_mount"/>
  <joint name="thumb_mount_fixed" type="fixed">
    <parent link="palm"/>
    <child link="thumb_mount"/>
    <origin xyz="0.02 -0.03 0" rpy="0 0 1.5707963"/>
  </joint>
  <link name="hook_mount"/>
  <joint name="hook_mount_fixed" type="fixed">
    <parent link="palm"/>
    <child link="hook_mount"/>
    <origin xyz="0.06 -0.02 0" rpy="0 0 0"/>
  </joint>
  <link name="left_link1">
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
  <link name="left_link2">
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
  <link name="left_tip"/>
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
  <link name="hook_link">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.012"/>
      <inertia ixx="3.6e-07" ixy="0" ixz="0" iyy="1.8e-06" iyz="0" izz="1.8e-06"/>
    </inertial>
  </link>
  <link name="hook_nail">
    <inertial>
      <origin xyz="0.004 0 0.004" rpy="0 0 0"/>
      <mass value="0.003"/>
      <inertia ixx="2e-08" ixy="0" ixz="0" iyy="2e-08" iyz="0" izz="2e-08"/>
    </inertial>
  </link>
  <joint name="left_joint1" type="revolute">
    <parent link="left_mount"/>
    <child link="left_link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="1.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="left_joint2" type="revolute">
    <parent link="left_link1"/>
    <child link="left_link2"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="1.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="left_tip_fixed" type="fixed">
    <parent link="left_link2"/>
    <child link="left_tip"/>
    <origin xyz="0.030 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="cmc_abduction" type="revolute">
    <parent link="thumb_mount"/>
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
  <joint name="hook_joint" type="revolute">
    <parent link="hook_mount"/>
    <child link="hook_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.3" upper="1.5" effort="1.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <!-- A passive nail on the hook: movable in the URDF, listed by no finger. -->
  <joint name="hook_nail_joint" type="revolute">
    <parent link="hook_link"/>
    <child link="hook_nail"/>
    <origin xyz="0.04 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.2" effort="0.1" velocity="1.0"/>
  </joint>
  <sinew:finger name="left" joints="left_joint1 left_joint2">
    <sinew:tension min="5.0" max="100.0"/>
    <sinew:tendon name="left_t1">
      <sinew:route joint="left_joint1" radius="0.01"/>
      <sinew:route joint="left_joint2" radius="0.008"/>
    </sinew:tendon>
    <sinew:tendon name="left_t2">
      <sinew:route joint="left_joint1" radius="-0.01"/>
      <sinew:route joint="left_joint2" radius="0.008"/>
    </sinew:tendon>
    <sinew:tendon name="left_t3">
      <sinew:route joint="left_joint2" radius="-0.012"/>
    </sinew:tendon>
  </sinew:finger>
  <!-- The hook: one joint, a flexor and an extensor of equal radius (balanced, eq. 11). -->
  <sinew:finger name="hook" joints="hook_joint">
    <sinew:tension min="4.0" max="80.0"/>
    <sinew:tendon name="hook_flexor">
      <sinew:route joint="hook_joint" radius="0.008"/>
    </sinew:tendon>
    <sinew:tendon name="hook_extensor">
      <sinew:route joint="hook_joint" radius="-0.008"/>
    </sinew:tendon>
  </sinew:finger>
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
