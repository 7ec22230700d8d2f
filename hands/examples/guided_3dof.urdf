<?xml version="1.0"?>
<!-- A planar finger whose four tendons run through guide sites (eyelets fixed on the links), so
     that every moment arm changes with the posture (docs/hand-format.md, "Guide sites").
     The finger extends along +z from the palm; its three pitch joints (mcp, pip, dip) flex
     about +y, towards +x (the palmar side, where flexor sites sit at x > 0).
     ESTIMATES: every number in this file (geometry, site positions, masses, inertias, limits,
     damping, stiffness, bounds) is invented for the example, not measured on a hand. SI units.
     Over the joint box the arms vary by 16-55 % (`sinew check` prints the ranges) and eq. 9
     needs f_max >= 3.7 f_min at the worst posture. -->
<robot name="guided_3dof" xmlns:sinew="urn:sinew:tendon:1">
  <link name="palm"/>
  <link name="proximal">
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.020"/>
      <inertia ixx="3.7e-06" ixy="0" ixz="0" iyy="3.7e-06" iyz="0" izz="6.4e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.045"/></geometry>
    </visual>
  </link>
  <link name="medial">
    <inertial>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <mass value="0.012"/>
      <inertia ixx="1.05e-06" ixy="0" ixz="0" iyy="1.05e-06" iyz="0" izz="2.94e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.007" length="0.030"/></geometry>
    </visual>
  </link>
  <link name="distal">
    <inertial>
      <origin xyz="0 0 0.011" rpy="0 0 0"/>
      <mass value="0.008"/>
      <inertia ixx="3.95e-07" ixy="0" ixz="0" iyy="3.95e-07" iyz="0" izz="1.44e-07"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.011" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.022"/></geometry>
    </visual>
  </link>
  <joint name="mcp" type="revolute">
    <parent link="palm"/>
    <child link="proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.9" effort="1.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="pip" type="revolute">
    <parent link="proximal"/>
    <child link="medial"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.0" effort="1.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="dip" type="revolute">
    <parent link="medial"/>
    <child link="distal"/>
    <origin xyz="0 0 0.030" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.9" effort="1.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <!-- Each joint a tendon crosses has a site 6 mm (flexors, palmar) or 2 mm (extensors, dorsal)
       before it and one as far after it, at the tendon's offset from the axis. At q = 0:
       R = [[5, 5, -13, 3], [3, 9, 0, -12], [4, 0, 0, -4]] mm, null vector (1, 1, 1, 1)
       (balanced); flexing a joint lengthens its flexors' arms and shortens its extensors'. -->
  <sinew:finger name="finger" joints="mcp pip dip">
    <sinew:tension min="3.0" max="60.0"/>
    <!-- Deep flexor: palmar over all three joints. -->
    <sinew:tendon name="fdp" stiffness="20000">
      <sinew:site link="palm" xyz="0.005 0 -0.015"/>
      <sinew:site link="palm" xyz="0.005 0 -0.006"/>
      <sinew:site link="proximal" xyz="0.005 0 0.006"/>
      <sinew:site link="proximal" xyz="0.003 0 0.039"/>
      <sinew:site link="medial" xyz="0.003 0 0.006"/>
      <sinew:site link="medial" xyz="0.004 0 0.024"/>
      <sinew:site link="distal" xyz="0.004 0 0.006"/>
    </sinew:tendon>
    <!-- Superficial flexor: palmar over mcp and pip, ends on the medial phalanx. -->
    <sinew:tendon name="fds" stiffness="20000">
      <sinew:site link="palm" xyz="0.005 0 -0.015"/>
      <sinew:site link="palm" xyz="0.005 0 -0.006"/>
      <sinew:site link="proximal" xyz="0.005 0 0.006"/>
      <sinew:site link="proximal" xyz="0.009 0 0.039"/>
      <sinew:site link="medial" xyz="0.009 0 0.006"/>
    </sinew:tendon>
    <!-- Extensor of the proximal phalanx: dorsal over mcp. -->
    <sinew:tendon name="ext_mcp" stiffness="20000">
      <sinew:site link="palm" xyz="-0.013 0 -0.015"/>
      <sinew:site link="palm" xyz="-0.013 0 -0.002"/>
      <sinew:site link="proximal" xyz="-0.013 0 0.002"/>
    </sinew:tendon>
    <!-- Lumbrical-like: palmar over mcp, then dorsal over pip and dip to the tip. -->
    <sinew:tendon name="ext_tip" stiffness="20000">
      <sinew:site link="palm" xyz="0.003 0 -0.015"/>
      <sinew:site link="palm" xyz="0.003 0 -0.006"/>
      <sinew:site link="proximal" xyz="0.003 0 0.006"/>
      <sinew:site link="proximal" xyz="-0.012 0 0.043"/>
      <sinew:site link="medial" xyz="-0.012 0 0.002"/>
      <sinew:site link="medial" xyz="-0.004 0 0.028"/>
      <sinew:site link="distal" xyz="-0.004 0 0.002"/>
    </sinew:tendon>
  </sinew:finger>
</robot>
