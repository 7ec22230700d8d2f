<?xml version="1.0"?>
<!-- A grasping hand for sinew: a palm, two three-joint fingers ("index", "middle") side by
     side and a two-joint thumb ("thumb") facing them, each an n + 1 tendon finger with a
     balanced tendon map (eq. 11). Collision geometry on the palm and on every phalanx.
     Layout, frames and the list of estimates: README.md beside this file.
     ESTIMATE: every number in this file (geometry, masses, inertias, limits, damping,
     friction, radii, bounds, tendon parameters) is a design value chosen for a human-scale
     robot hand, not measured on hardware. SI units throughout.

     Palm frame: origin at the centre of the palm's front face, z out of the palm (the object
     sits at z > 0), x from the fingers' row toward the thumb, y = z × x. Every phalanx frame
     has its x along the phalanx (distal direction) and its y along the flexion axis; a
     positive joint angle flexes the phalanx toward the palm's centre line x = 0. -->
<robot name="grasp_hand" xmlns:sinew="urn:sinew:tendon:1">
  <material name="palm_grey"><color rgba="0.55 0.55 0.6 1"/></material>
  <material name="finger_blue"><color rgba="0.3 0.45 0.8 1"/></material>
  <material name="thumb_orange"><color rgba="0.85 0.5 0.25 1"/></material>

  <!-- Palm: a 110 x 60 x 25 mm box behind the front face (z from -25 mm to 0), 0.35 kg,
       inertia of a uniform box I_xx = m (b^2 + c^2) / 12 etc. (ESTIMATE). -->
  <link name="palm">
    <inertial>
      <origin xyz="0 0 -0.0125" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0001232" ixy="0" ixz="0" iyy="0.0003711" iyz="0" izz="0.0004579"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0125" rpy="0 0 0"/>
      <geometry><box size="0.110 0.060 0.025"/></geometry>
      <material name="palm_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0125" rpy="0 0 0"/>
      <geometry><box size="0.110 0.060 0.025"/></geometry>
    </collision>
  </link>

  <!-- ============ index finger (palm y = +11 mm) ============ -->
  <!-- Phalanges: uniform solid cylinders along +x from the joint, length L = joint spacing,
       radius r: I_xx = m r^2 / 2, I_yy = I_zz = m (3 r^2 + L^2) / 12 about the centre of
       mass at L / 2. Proximal 45 mm x r 9 mm, 20 g; medial 30 mm x r 8 mm, 12 g; distal
       25 mm x r 7 mm, 8 g (ESTIMATE). The collision shape is the same cylinder. -->
  <link name="index_proximal_link">
    <inertial>
      <origin xyz="0.0225 0 0" rpy="0 0 0"/>
      <mass value="0.020"/>
      <inertia ixx="8.1e-07" ixy="0" ixz="0" iyy="3.78e-06" iyz="0" izz="3.78e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
      <material name="finger_blue"/>
    </visual>
    <collision>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
    </collision>
  </link>
  <link name="index_medial_link">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.012"/>
      <inertia ixx="3.84e-07" ixy="0" ixz="0" iyy="1.092e-06" iyz="0" izz="1.092e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.008" length="0.030"/></geometry>
      <material name="finger_blue"/>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.008" length="0.030"/></geometry>
    </collision>
  </link>
  <link name="index_distal_link">
    <inertial>
      <origin xyz="0.0125 0 0" rpy="0 0 0"/>
      <mass value="0.008"/>
      <inertia ixx="1.96e-07" ixy="0" ixz="0" iyy="5.147e-07" iyz="0" izz="5.147e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0125 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.007" length="0.025"/></geometry>
      <material name="finger_blue"/>
    </visual>
    <collision>
      <origin xyz="0.0125 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.007" length="0.025"/></geometry>
    </collision>
  </link>
  <!-- Fingertip frame (massless), at the end of the distal phalanx. -->
  <link name="index_tip"/>

  <!-- MCP: on a 10 mm knuckle above the front face at x = -45 mm; rpy turns the link's +x to
       the palm's +z (the finger points out of the palm when straight) and keeps the flexion
       axis along the palm's +y, so flexion moves the finger toward +x (the thumb).
       effort: the torque the tension bounds allow the joint alone (README); limits,
       velocity, damping and friction: ESTIMATE. -->
  <joint name="index_mcp" type="revolute">
    <parent link="palm"/>
    <child link="index_proximal_link"/>
    <origin xyz="-0.045 0.011 0.010" rpy="0 -1.5707963 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.6" effort="0.444" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="index_pip" type="revolute">
    <parent link="index_proximal_link"/>
    <child link="index_medial_link"/>
    <origin xyz="0.045 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="0.370" velocity="3.0"/>
    <dynamics damping="0.001" friction="0.0005"/>
  </joint>
  <joint name="index_dip" type="revolute">
    <parent link="index_medial_link"/>
    <child link="index_distal_link"/>
    <origin xyz="0.030 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="0.296" velocity="3.0"/>
    <dynamics damping="0.001" friction="0.0005"/>
  </joint>
  <joint name="index_tip_fixed" type="fixed">
    <parent link="index_distal_link"/>
    <child link="index_tip"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ============ middle finger (palm y = -11 mm; a copy of the index finger) ============ -->
  <link name="middle_proximal_link">
    <inertial>
      <origin xyz="0.0225 0 0" rpy="0 0 0"/>
      <mass value="0.020"/>
      <inertia ixx="8.1e-07" ixy="0" ixz="0" iyy="3.78e-06" iyz="0" izz="3.78e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
      <material name="finger_blue"/>
    </visual>
    <collision>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
    </collision>
  </link>
  <link name="middle_medial_link">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.012"/>
      <inertia ixx="3.84e-07" ixy="0" ixz="0" iyy="1.092e-06" iyz="0" izz="1.092e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.008" length="0.030"/></geometry>
      <material name="finger_blue"/>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.008" length="0.030"/></geometry>
    </collision>
  </link>
  <link name="middle_distal_link">
    <inertial>
      <origin xyz="0.0125 0 0" rpy="0 0 0"/>
      <mass value="0.008"/>
      <inertia ixx="1.96e-07" ixy="0" ixz="0" iyy="5.147e-07" iyz="0" izz="5.147e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0125 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.007" length="0.025"/></geometry>
      <material name="finger_blue"/>
    </visual>
    <collision>
      <origin xyz="0.0125 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.007" length="0.025"/></geometry>
    </collision>
  </link>
  <link name="middle_tip"/>
  <joint name="middle_mcp" type="revolute">
    <parent link="palm"/>
    <child link="middle_proximal_link"/>
    <origin xyz="-0.045 -0.011 0.010" rpy="0 -1.5707963 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.6" effort="0.444" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="middle_pip" type="revolute">
    <parent link="middle_proximal_link"/>
    <child link="middle_medial_link"/>
    <origin xyz="0.045 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="0.370" velocity="3.0"/>
    <dynamics damping="0.001" friction="0.0005"/>
  </joint>
  <joint name="middle_dip" type="revolute">
    <parent link="middle_medial_link"/>
    <child link="middle_distal_link"/>
    <origin xyz="0.030 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="0.296" velocity="3.0"/>
    <dynamics damping="0.001" friction="0.0005"/>
  </joint>
  <joint name="middle_tip_fixed" type="fixed">
    <parent link="middle_distal_link"/>
    <child link="middle_tip"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ============ thumb (palm x = +45 mm, y = 0, facing the fingers) ============ -->
  <!-- Phalanges as above: proximal 45 mm x r 10 mm, 25 g; distal 40 mm x r 9 mm, 16 g
       (ESTIMATE). -->
  <link name="thumb_proximal_link">
    <inertial>
      <origin xyz="0.0225 0 0" rpy="0 0 0"/>
      <mass value="0.025"/>
      <inertia ixx="1.25e-06" ixy="0" ixz="0" iyy="4.844e-06" iyz="0" izz="4.844e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.010" length="0.045"/></geometry>
      <material name="thumb_orange"/>
    </visual>
    <collision>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.010" length="0.045"/></geometry>
    </collision>
  </link>
  <link name="thumb_distal_link">
    <inertial>
      <origin xyz="0.020 0 0" rpy="0 0 0"/>
      <mass value="0.016"/>
      <inertia ixx="6.48e-07" ixy="0" ixz="0" iyy="2.457e-06" iyz="0" izz="2.457e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.020 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.040"/></geometry>
      <material name="thumb_orange"/>
    </visual>
    <collision>
      <origin xyz="0.020 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.040"/></geometry>
    </collision>
  </link>
  <link name="thumb_tip"/>
  <!-- The thumb's mount is the fingers' turned by pi about the palm's z (yaw 3.1415927): its
       link +x along the palm's +z, its flexion axis along the palm's -y, so flexion moves it
       toward -x (the fingers). -->
  <joint name="thumb_mcp" type="revolute">
    <parent link="palm"/>
    <child link="thumb_proximal_link"/>
    <origin xyz="0.045 0 0.010" rpy="0 -1.5707963 3.1415927"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.6" effort="0.5" velocity="3.0"/>
    <dynamics damping="0.002" friction="0.001"/>
  </joint>
  <joint name="thumb_ip" type="revolute">
    <parent link="thumb_proximal_link"/>
    <child link="thumb_distal_link"/>
    <origin xyz="0.045 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="0.25" velocity="3.0"/>
    <dynamics damping="0.001" friction="0.0005"/>
  </joint>
  <joint name="thumb_tip_fixed" type="fixed">
    <parent link="thumb_distal_link"/>
    <child link="thumb_tip"/>
    <origin xyz="0.040 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ============ tendon routing (ESTIMATE: radii, bounds, tendon parameters) ============ -->
  <!-- Fingers: four tendons, R (mm)
                 t1    t2    t3    t4
          mcp  [ 6    -6     6    -6 ]
          pip  [ 5     5    -5    -5 ]
          dip  [ 4    -4    -4     4 ]
       Every tendon crosses every joint, on the flexor (+) or extensor (-) side: t1 flexes all
       three joints (the grasp flexor); t2, t3 and t4 each flex one joint and extend the other
       two. Every row sums to zero and the rows are orthogonal (a Hadamard sign pattern, as in
       examples/balanced_3dof.urdf): the null vector is (1, 1, 1, 1), so the finger is
       balanced (eq. 11) and eq. 9 asks only f_max >= f_min. At f_min = 3 N, f_max = 40 N each
       joint alone can be given 2 r (f_max - f_min): 0.444 N m (MCP), 0.370 N m (PIP),
       0.296 N m (DIP); all three flexing together (t1 at f_max, the others at f_min):
       r (f_max - f_min) = 0.222, 0.185, 0.148 N m. Tendon stiffness, damping, conduit friction
       and wrap angle: ASSUMED. -->
  <sinew:finger name="index" joints="index_mcp index_pip index_dip">
    <sinew:tension min="3.0" max="40.0"/>
    <sinew:tendon name="index_t1" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="index_mcp" radius="0.006"/>
      <sinew:route joint="index_pip" radius="0.005"/>
      <sinew:route joint="index_dip" radius="0.004"/>
    </sinew:tendon>
    <sinew:tendon name="index_t2" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="index_mcp" radius="-0.006"/>
      <sinew:route joint="index_pip" radius="0.005"/>
      <sinew:route joint="index_dip" radius="-0.004"/>
    </sinew:tendon>
    <sinew:tendon name="index_t3" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="index_mcp" radius="0.006"/>
      <sinew:route joint="index_pip" radius="-0.005"/>
      <sinew:route joint="index_dip" radius="-0.004"/>
    </sinew:tendon>
    <sinew:tendon name="index_t4" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="index_mcp" radius="-0.006"/>
      <sinew:route joint="index_pip" radius="-0.005"/>
      <sinew:route joint="index_dip" radius="0.004"/>
    </sinew:tendon>
  </sinew:finger>

  <sinew:finger name="middle" joints="middle_mcp middle_pip middle_dip">
    <sinew:tension min="3.0" max="40.0"/>
    <sinew:tendon name="middle_t1" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="middle_mcp" radius="0.006"/>
      <sinew:route joint="middle_pip" radius="0.005"/>
      <sinew:route joint="middle_dip" radius="0.004"/>
    </sinew:tendon>
    <sinew:tendon name="middle_t2" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="middle_mcp" radius="-0.006"/>
      <sinew:route joint="middle_pip" radius="0.005"/>
      <sinew:route joint="middle_dip" radius="-0.004"/>
    </sinew:tendon>
    <sinew:tendon name="middle_t3" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="middle_mcp" radius="0.006"/>
      <sinew:route joint="middle_pip" radius="-0.005"/>
      <sinew:route joint="middle_dip" radius="-0.004"/>
    </sinew:tendon>
    <sinew:tendon name="middle_t4" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="middle_mcp" radius="-0.006"/>
      <sinew:route joint="middle_pip" radius="-0.005"/>
      <sinew:route joint="middle_dip" radius="0.004"/>
    </sinew:tendon>
  </sinew:finger>

  <!-- Thumb: three tendons, R (mm)
                 t1    t2    t3
          mcp  [ 5     5   -10 ]
          ip   [ 5    -5     0 ]
       t3 extends the MCP over a 10 mm pulley and ends on the proximal phalanx. Rows sum to
       zero and are orthogonal: null vector (1, 1, 1), balanced. At f_max = 54 N,
       f_min = 4 N each joint alone can be given 2 * 5 mm * 50 N = 0.5 N m (MCP) and
       5 mm * 50 N = 0.25 N m (IP); the thumb opposes two fingers, so its MCP is the strongest
       joint of the hand. -->
  <sinew:finger name="thumb" joints="thumb_mcp thumb_ip">
    <sinew:tension min="4.0" max="54.0"/>
    <sinew:tendon name="thumb_t1" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="thumb_mcp" radius="0.005"/>
      <sinew:route joint="thumb_ip" radius="0.005"/>
    </sinew:tendon>
    <sinew:tendon name="thumb_t2" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="thumb_mcp" radius="0.005"/>
      <sinew:route joint="thumb_ip" radius="-0.005"/>
    </sinew:tendon>
    <sinew:tendon name="thumb_t3" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="1.5708">
      <sinew:route joint="thumb_mcp" radius="-0.010"/>
    </sinew:tendon>
  </sinew:finger>
</robot>
