<?xml version="1.0"?>
<!-- The anatomical exo with a self-aligning forearm cuff, hand-written for exozero (docs/urdf.md
     "The shipped exos"). Six joints in series: the shoulder (shoulder_flexion, shoulder_abduction,
     shoulder_rotation) and elbow_flexion exactly as in exos/anatomical.urdf (joints, links and
     <inertial> copied from that export at the default lengths: upper arm 0.28 m, forearm 0.26 m),
     then two joints at the forearm cuff in place of pronation:
       forearm_cuff_slide  prismatic along the forearm's axis (+y of the forearm frame, wrist to
                           elbow), 0.16 m below the elbow at q = 0, range +/- 0.03 m;
       forearm_cuff_roll   revolute about the forearm's axis (+y), range +/- 1.4 rad (80 deg).
     The two cuff joints are meant to be PASSIVE (no actuator: effort 0); URDF cannot say so, the
     scenario's exo overlay does. They let the cuff follow the forearm along and about its axis, so
     the attachment is not hyperstatic (Jarrasse & Morel 2012).

     Frames: the root link 'base' is the exo's base frame (docs/conventions.md: origin at the
     wearer's shoulder centre, x anterior, y up, z lateral); every link frame is parallel to it at
     q = 0, along the hanging arm. Joint i carries link '<joint>_link'. Cuff mounts: 'upper_arm_cuff'
     on shoulder_rotation_link (0.14 m below the shoulder) and 'forearm_cuff' on
     forearm_cuff_roll_link (at its origin, on the forearm's axis), massless links on fixed joints.
     No handle: the hand is free.

     Sources and assumptions: the shoulder and elbow are the anatomical preset's
     (exo_model/exo_params.cpp). The cuff joints' parts are assumed, not any device's data: a
     0.15 kg linear-bearing carriage on a rail beside the forearm (solid cylinder 0.06 m x r 0.02 m
     along y, 4.5 cm lateral) and a 0.25 kg cuff ring around the forearm (thin ring r 0.045 m,
     width 0.05 m: I_axial = m r^2, I_transverse = m r^2 / 2 + m w^2 / 12). Their friction is of a
     small linear bearing (damping 2 N s/m, friction 0.5 N) and a plain ring bearing (damping
     0.02 N m s/rad, friction 0.05 N m); velocity limits 1 m/s and 6 rad/s (the safety layer's joint
     speed stop). -->
<robot name="anatomical_self_aligning">
  <link name="base"/>
  <joint name="shoulder_flexion" type="revolute">
    <parent link="base"/>
    <child link="shoulder_flexion_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="2.6" effort="40" velocity="6"/>
    <dynamics damping="0.2" friction="1"/>
  </joint>
  <link name="shoulder_flexion_link">
    <inertial>
      <origin xyz="0 0.04 0.1" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0020093750000000003" ixy="0" ixz="0" iyy="0.0020093750000000003" iyz="0" izz="0.0015187500000000001"/>
    </inertial>
  </link>
  <joint name="shoulder_abduction" type="revolute">
    <parent link="shoulder_flexion_link"/>
    <child link="shoulder_abduction_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.35" upper="1.4" effort="40" velocity="6"/>
    <dynamics damping="0.2" friction="1"/>
  </joint>
  <link name="shoulder_abduction_link">
    <inertial>
      <origin xyz="-0.08 0.04 0.06" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.00112" iyz="0" izz="0.00112"/>
    </inertial>
  </link>
  <joint name="shoulder_rotation" type="revolute">
    <parent link="shoulder_abduction_link"/>
    <child link="shoulder_rotation_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="40" velocity="6"/>
    <dynamics damping="0.2" friction="1"/>
  </joint>
  <link name="shoulder_rotation_link">
    <inertial>
      <origin xyz="0 -0.15120000000000003 0.06" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.013516666666666668" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.013516666666666668"/>
    </inertial>
  </link>
  <joint name="upper_arm_cuff_mount" type="fixed">
    <parent link="shoulder_rotation_link"/>
    <child link="upper_arm_cuff"/>
    <origin xyz="0 -0.14 0" rpy="0 0 0"/>
  </joint>
  <link name="upper_arm_cuff"/>
  <joint name="elbow_flexion" type="revolute">
    <parent link="shoulder_rotation_link"/>
    <child link="elbow_flexion_link"/>
    <origin xyz="0 -0.28 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.5" effort="25" velocity="6"/>
    <dynamics damping="0.1" friction="0.6"/>
  </joint>
  <link name="elbow_flexion_link">
    <inertial>
      <origin xyz="0 -0.117 0.05" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.0037615833333333342" ixy="0" ixz="0" iyy="0.00031250000000000006" iyz="0" izz="0.0037615833333333342"/>
    </inertial>
  </link>
  <joint name="forearm_cuff_slide" type="prismatic">
    <parent link="elbow_flexion_link"/>
    <child link="forearm_cuff_slide_link"/>
    <origin xyz="0 -0.16 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.03" upper="0.03" effort="0" velocity="1"/>
    <dynamics damping="2" friction="0.5"/>
  </joint>
  <link name="forearm_cuff_slide_link">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.00006" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.00006"/>
    </inertial>
  </link>
  <joint name="forearm_cuff_roll" type="revolute">
    <parent link="forearm_cuff_slide_link"/>
    <child link="forearm_cuff_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.4" upper="1.4" effort="0" velocity="6"/>
    <dynamics damping="0.02" friction="0.05"/>
  </joint>
  <link name="forearm_cuff_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000305" ixy="0" ixz="0" iyy="0.000506" iyz="0" izz="0.000305"/>
    </inertial>
  </link>
  <joint name="forearm_cuff_mount" type="fixed">
    <parent link="forearm_cuff_roll_link"/>
    <child link="forearm_cuff"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="forearm_cuff"/>
</robot>
