<?xml version="1.0"?>
<!-- Robonaut-2 reference hand for sinew. Provenance of every value: README.md beside this
     file. Values marked ESTIMATE or ASSUMED are not from the paper. SI units throughout. -->
<robot name="robonaut2_hand" xmlns:sinew="urn:sinew:tendon:1">
  <!-- Palm: a 90 x 80 x 25 mm, 0.30 kg box (ESTIMATE), the fixed base. -->
  <link name="palm">
    <inertial>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <mass value="0.30"/>
      <inertia ixx="0.0001756" ixy="0" ixz="0" iyy="0.0002181" iyz="0" izz="0.0003625"/>
    </inertial>
    <visual>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <geometry><box size="0.090 0.080 0.025"/></geometry>
    </visual>
  </link>

  <!-- ============ index finger (eq. 12) ============ -->
  <!-- Link lengths, masses and inertias: ESTIMATES (human-scale finger; uniform solid
       cylinders along +x, I_xx = m r^2 / 2, I_yy = I_zz = m (3 r^2 + L^2) / 12), then masses
       and inertias scaled by 0.8: ASSUMED, chosen by the sensitivity study
       (docs/reproduction.md, "Fig. 3 against the plant's unknowns") from inside the region
       where Fig. 3 and Fig. 4 hold with taut tendons. -->
  <link name="index_knuckle">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.004"/>
      <inertia ixx="1.28e-07" ixy="0" ixz="0" iyy="9.736e-08" iyz="0" izz="9.736e-08"/>
    </inertial>
  </link>
  <link name="index_proximal_link">
    <inertial>
      <origin xyz="0.0225 0 0" rpy="0 0 0"/>
      <mass value="0.016"/>
      <inertia ixx="6.48e-07" ixy="0" ixz="0" iyy="3.024e-06" iyz="0" izz="3.024e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
    </visual>
  </link>
  <link name="index_medial_link">
    <inertial>
      <origin xyz="0.0125 0 0" rpy="0 0 0"/>
      <mass value="0.008"/>
      <inertia ixx="2.56e-07" ixy="0" ixz="0" iyy="5.4464e-07" iyz="0" izz="5.4464e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0125 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.008" length="0.025"/></geometry>
    </visual>
  </link>
  <link name="index_distal_link">
    <inertial>
      <origin xyz="0.010 0 0" rpy="0 0 0"/>
      <mass value="0.0048"/>
      <inertia ixx="1.176e-07" ixy="0" ixz="0" iyy="2.188e-07" iyz="0" izz="2.188e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.010 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.007" length="0.020"/></geometry>
    </visual>
  </link>
  <!-- Fingertip frame (massless), 20 mm beyond the distal joint. -->
  <link name="index_tip"/>

  <!-- Yaw (abduction) about z, perpendicular to both pitch axes (y), as in Sec. IV.
       effort = 26 in-lbf = 2.9376 N m, the paper's maximum joint torque (Sec. II-D);
       limits, velocity, damping and friction: ESTIMATES; damping halved (0.001 and
       0.0005 N m s/rad instead of 0.002 and 0.001): ASSUMED, chosen by the same study. -->
  <joint name="index_yaw" type="revolute">
    <parent link="palm"/>
    <child link="index_knuckle"/>
    <origin xyz="0.090 0.020 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.35" upper="0.35" effort="2.9376" velocity="3.0"/>
    <dynamics damping="0.001" friction="0.001"/>
  </joint>
  <joint name="index_proximal" type="revolute">
    <parent link="index_knuckle"/>
    <child link="index_proximal_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.10" upper="1.60" effort="2.9376" velocity="3.0"/>
    <dynamics damping="0.001" friction="0.001"/>
  </joint>
  <joint name="index_medial" type="revolute">
    <parent link="index_proximal_link"/>
    <child link="index_medial_link"/>
    <origin xyz="0.045 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.60" effort="2.9376" velocity="3.0"/>
    <dynamics damping="0.0005" friction="0.0005"/>
  </joint>
  <!-- Distal joint: mechanically linked to the medial joint (Fig. 2 caption); the 1:1
       multiplier is an ESTIMATE, the paper gives no ratio. -->
  <joint name="index_distal" type="revolute">
    <parent link="index_medial_link"/>
    <child link="index_distal_link"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.60" effort="2.9376" velocity="3.0"/>
    <dynamics damping="0.0005" friction="0.0005"/>
    <mimic joint="index_medial" multiplier="1.0" offset="0"/>
  </joint>
  <joint name="index_tip_fixed" type="fixed">
    <parent link="index_distal_link"/>
    <child link="index_tip"/>
    <origin xyz="0.020 0 0" rpy="0 0 0"/>
  </joint>

  <!-- Tendon routing: R of eq. 12 (inches x 0.0254 = metres), tendons in eq. 12's column
       order; W as printed in eq. 12; bounds 2 lbf = 8.896443 N and 40 lbf = 177.928865 N
       (Sec. II-D). Tendon stiffness, damping, conduit friction and wrap angle: ASSUMED.
       tension_gauge="finger" (strain gauges between conduit and finger): ASSUMED; the paper
       says only "in the path of the transmission" (Sec. IV-A). -->
  <sinew:finger name="index" joints="index_yaw index_proximal index_medial" tension_gauge="finger">
    <sinew:tension min="8.896443" max="177.928865"/>
    <sinew:tendon name="index_t1" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="3.1416">
      <sinew:route joint="index_yaw" radius="0.00381"/>       <!--  0.15 in -->
      <sinew:route joint="index_proximal" radius="0.006731"/> <!--  0.265 in -->
    </sinew:tendon>
    <sinew:tendon name="index_t2" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="3.1416">
      <sinew:route joint="index_yaw" radius="0.00381"/>       <!--  0.15 in -->
      <sinew:route joint="index_proximal" radius="-0.004953"/><!-- -0.195 in -->
    </sinew:tendon>
    <sinew:tendon name="index_t3" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="3.1416">
      <sinew:route joint="index_yaw" radius="-0.00381"/>      <!-- -0.15 in -->
      <sinew:route joint="index_proximal" radius="0.006731"/> <!--  0.265 in -->
      <sinew:route joint="index_medial" radius="0.004953"/>   <!--  0.195 in -->
    </sinew:tendon>
    <sinew:tendon name="index_t4" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="3.1416">
      <sinew:route joint="index_yaw" radius="-0.00381"/>      <!-- -0.15 in -->
      <sinew:route joint="index_proximal" radius="-0.004953"/><!-- -0.195 in -->
      <sinew:route joint="index_medial" radius="-0.004953"/>  <!-- -0.195 in -->
    </sinew:tendon>
    <sinew:internal weights="0.195 0.367 0.281 0.281"/>
  </sinew:finger>

  <!-- ============ middle finger (ESTIMATE: a copy of the index finger; the paper models only the index finger) ============ -->
  <!-- Link lengths, masses and inertias: ESTIMATES (human-scale finger; uniform solid
       cylinders along +x, I_xx = m r^2 / 2, I_yy = I_zz = m (3 r^2 + L^2) / 12), then masses
       and inertias scaled by 0.8: ASSUMED, chosen by the sensitivity study
       (docs/reproduction.md, "Fig. 3 against the plant's unknowns") from inside the region
       where Fig. 3 and Fig. 4 hold with taut tendons. -->
  <link name="middle_knuckle">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.004"/>
      <inertia ixx="1.28e-07" ixy="0" ixz="0" iyy="9.736e-08" iyz="0" izz="9.736e-08"/>
    </inertial>
  </link>
  <link name="middle_proximal_link">
    <inertial>
      <origin xyz="0.0225 0 0" rpy="0 0 0"/>
      <mass value="0.016"/>
      <inertia ixx="6.48e-07" ixy="0" ixz="0" iyy="3.024e-06" iyz="0" izz="3.024e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0225 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.009" length="0.045"/></geometry>
    </visual>
  </link>
  <link name="middle_medial_link">
    <inertial>
      <origin xyz="0.0125 0 0" rpy="0 0 0"/>
      <mass value="0.008"/>
      <inertia ixx="2.56e-07" ixy="0" ixz="0" iyy="5.4464e-07" iyz="0" izz="5.4464e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.0125 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.008" length="0.025"/></geometry>
    </visual>
  </link>
  <link name="middle_distal_link">
    <inertial>
      <origin xyz="0.010 0 0" rpy="0 0 0"/>
      <mass value="0.0048"/>
      <inertia ixx="1.176e-07" ixy="0" ixz="0" iyy="2.188e-07" iyz="0" izz="2.188e-07"/>
    </inertial>
    <visual>
      <origin xyz="0.010 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.007" length="0.020"/></geometry>
    </visual>
  </link>
  <!-- Fingertip frame (massless), 20 mm beyond the distal joint. -->
  <link name="middle_tip"/>

  <!-- Yaw (abduction) about z, perpendicular to both pitch axes (y), as in Sec. IV.
       effort = 26 in-lbf = 2.9376 N m, the paper's maximum joint torque (Sec. II-D);
       limits, velocity, damping and friction: ESTIMATES; damping halved (0.001 and
       0.0005 N m s/rad instead of 0.002 and 0.001): ASSUMED, chosen by the same study. -->
  <joint name="middle_yaw" type="revolute">
    <parent link="palm"/>
    <child link="middle_knuckle"/>
    <origin xyz="0.090 -0.005 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.35" upper="0.35" effort="2.9376" velocity="3.0"/>
    <dynamics damping="0.001" friction="0.001"/>
  </joint>
  <joint name="middle_proximal" type="revolute">
    <parent link="middle_knuckle"/>
    <child link="middle_proximal_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.10" upper="1.60" effort="2.9376" velocity="3.0"/>
    <dynamics damping="0.001" friction="0.001"/>
  </joint>
  <joint name="middle_medial" type="revolute">
    <parent link="middle_proximal_link"/>
    <child link="middle_medial_link"/>
    <origin xyz="0.045 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.60" effort="2.9376" velocity="3.0"/>
    <dynamics damping="0.0005" friction="0.0005"/>
  </joint>
  <!-- Distal joint: mechanically linked to the medial joint (Fig. 2 caption); the 1:1
       multiplier is an ESTIMATE, the paper gives no ratio. -->
  <joint name="middle_distal" type="revolute">
    <parent link="middle_medial_link"/>
    <child link="middle_distal_link"/>
    <origin xyz="0.025 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.60" effort="2.9376" velocity="3.0"/>
    <dynamics damping="0.0005" friction="0.0005"/>
    <mimic joint="middle_medial" multiplier="1.0" offset="0"/>
  </joint>
  <joint name="middle_tip_fixed" type="fixed">
    <parent link="middle_distal_link"/>
    <child link="middle_tip"/>
    <origin xyz="0.020 0 0" rpy="0 0 0"/>
  </joint>

  <!-- Tendon routing: R of eq. 12 (inches x 0.0254 = metres), tendons in eq. 12's column
       order; W as printed in eq. 12; bounds 2 lbf = 8.896443 N and 40 lbf = 177.928865 N
       (Sec. II-D). Tendon stiffness, damping, conduit friction and wrap angle: ASSUMED.
       tension_gauge="finger" (strain gauges between conduit and finger): ASSUMED; the paper
       says only "in the path of the transmission" (Sec. IV-A). -->
  <sinew:finger name="middle" joints="middle_yaw middle_proximal middle_medial" tension_gauge="finger">
    <sinew:tension min="8.896443" max="177.928865"/>
    <sinew:tendon name="middle_t1" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="3.1416">
      <sinew:route joint="middle_yaw" radius="0.00381"/>       <!--  0.15 in -->
      <sinew:route joint="middle_proximal" radius="0.006731"/> <!--  0.265 in -->
    </sinew:tendon>
    <sinew:tendon name="middle_t2" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="3.1416">
      <sinew:route joint="middle_yaw" radius="0.00381"/>       <!--  0.15 in -->
      <sinew:route joint="middle_proximal" radius="-0.004953"/><!-- -0.195 in -->
    </sinew:tendon>
    <sinew:tendon name="middle_t3" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="3.1416">
      <sinew:route joint="middle_yaw" radius="-0.00381"/>      <!-- -0.15 in -->
      <sinew:route joint="middle_proximal" radius="0.006731"/> <!--  0.265 in -->
      <sinew:route joint="middle_medial" radius="0.004953"/>   <!--  0.195 in -->
    </sinew:tendon>
    <sinew:tendon name="middle_t4" stiffness="20000" damping="20" conduit_friction="0.1" wrap_angle="3.1416">
      <sinew:route joint="middle_yaw" radius="-0.00381"/>      <!-- -0.15 in -->
      <sinew:route joint="middle_proximal" radius="-0.004953"/><!-- -0.195 in -->
      <sinew:route joint="middle_medial" radius="-0.004953"/>  <!-- -0.195 in -->
    </sinew:tendon>
    <sinew:internal weights="0.195 0.367 0.281 0.281"/>
  </sinew:finger>
</robot>
