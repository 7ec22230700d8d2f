<?xml version="1.0"?>
<!-- A test hand for the Python tests: a planar two-joint finger whose first two tendons run
     through guide sites only (MuJoCo <spatial> tendons when exported) and whose third runs
     over pulleys only (a <fixed> tendon). The palm hangs from a root link `world` by a tilted
     fixed joint, and the last site of flex1 sits on `tip`, a link behind a rotated fixed
     joint, so that the export must place each site in its link's body. Every number is
     invented for the test, not measured. SI units. -->
<robot name="guided_sites" xmlns:sinew="urn:sinew:tendon:1">
  <link name="world"/>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.02"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="5e-06"/>
    </inertial>
  </link>
  <link name="p1">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.015"/>
      <inertia ixx="2.24e-06" ixy="0" ixz="0" iyy="2.24e-06" iyz="0" izz="4.8e-07"/>
    </inertial>
  </link>
  <link name="p2">
    <inertial>
      <origin xyz="0 0 0.015"/>
      <mass value="0.008"/>
      <inertia ixx="6.98e-07" ixy="0" ixz="0" iyy="6.98e-07" iyz="0" izz="1.96e-07"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="palm"/>
    <origin xyz="0.01 -0.02 0.1" rpy="0.3 -0.2 0.5"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="palm"/>
    <child link="p1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.4" effort="1.5" velocity="3.0"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="p1"/>
    <child link="p2"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5" effort="1.5" velocity="3.0"/>
  </joint>
  <joint name="tip_fixed" type="fixed">
    <parent link="p2"/>
    <child link="tip"/>
    <origin xyz="0 0 0.03" rpy="0.2 0 0"/>
  </joint>
  <!-- flex1 flexes both joints (+x side); flex2 extends j1 (−x side) and crosses to flex j2;
       ext2 extends both over pulleys. flex1's last site is (0.004, 0.00397, 0.0104) in p2. -->
  <sinew:finger name="finger" joints="j1 j2">
    <sinew:tension min="5.0" max="150.0"/>
    <sinew:tendon name="flex1" stiffness="20000">
      <sinew:site link="palm" xyz="0.004 0 -0.020"/>
      <sinew:site link="palm" xyz="0.004 0 -0.006"/>
      <sinew:site link="p1" xyz="0.004 0 0.006"/>
      <sinew:site link="p1" xyz="0.004 0 0.034"/>
      <sinew:site link="p2" xyz="0.004 0 0.006"/>
      <sinew:site link="tip" xyz="0.004 0 -0.020"/>
    </sinew:tendon>
    <sinew:tendon name="flex2" stiffness="15000" damping="4">
      <sinew:site link="palm" xyz="-0.006 0 -0.020"/>
      <sinew:site link="palm" xyz="-0.006 0 -0.002"/>
      <sinew:site link="p1" xyz="-0.006 0 0.002"/>
      <sinew:site link="p1" xyz="0.0045 0 0.034"/>
      <sinew:site link="p2" xyz="0.0045 0 0.006"/>
    </sinew:tendon>
    <sinew:tendon name="ext2" stiffness="20000">
      <sinew:route joint="j1" radius="-0.001"/>
      <sinew:route joint="j2" radius="-0.006"/>
    </sinew:tendon>
  </sinew:finger>
</robot>
