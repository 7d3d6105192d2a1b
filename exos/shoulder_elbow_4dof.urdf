<?xml version="1.0"?>
<!-- A 4-DOF shoulder-elbow exoskeleton, hand-written for exozero (docs/urdf.md "The shipped exos").
     Three shoulder joints in series whose axes do NOT meet at one point, as in a real exo's serial
     shoulder mechanism, plus an elbow; no pronation.

     Frames: the root link 'base' is the exo's base frame (docs/conventions.md: origin at the
     wearer's shoulder centre, x anterior, y up, z lateral); every link frame is parallel to it at
     q = 0, with the arm hanging (upper arm 0.28 m, forearm 0.26 m). At q = 0 the axes are
       shoulder_flexion    +z through (0.02, 0.03, *)   (2 cm anterior, 3 cm superior of the centre)
       shoulder_abduction  -x through (*, 0, 0.04)      (4 cm lateral)
       shoulder_rotation   +y through (0, *, 0)         (the humerus' long axis)
       elbow_flexion       +z through (0, -0.28, *)     (the elbow centre)
     so consecutive shoulder axes are 3 cm (flexion-abduction), 4 cm (abduction-rotation) and 2 cm
     (flexion-rotation) apart. Positive directions as the anatomical preset's. Joint i carries link
     '<joint>_link'. Cuff mounts: 'upper_arm_cuff' on shoulder_rotation_link (0.14 m below the
     shoulder), 'forearm_cuff' on elbow_flexion_link (0.16 m below the elbow), massless links on
     fixed joints.

     Sources and assumptions. No device publishes these numbers: the offsets are assumed, of the
     size of the misalignment real serial shoulder mechanisms show. Masses and inertias are of the
     same class as the anatomical preset's (exo_model/exo_params.cpp: solid cylinders of an
     ArmeoPower / Harmony / ANYexo class arm module): a 1.5 kg flexion bracket with the abduction
     motor (cylinder 0.10 m x r 0.045 m), a 1.2 kg abduction bracket with the rotation bearing
     (0.08 m x r 0.04 m, along x), a 2.0 kg upper-arm tube (0.28 m x r 0.03 m) and a 1.0 kg forearm
     tube (0.21 m x r 0.025 m), beside the arm (lateral). Total 5.7 kg. Ranges, torque limits
     (effort [N m]) and friction (damping [N m s/rad], friction [N m]) are the anatomical preset's;
     velocity [rad/s] is the safety layer's joint speed stop. -->
<robot name="shoulder_elbow_4dof">
  <link name="base"/>
  <joint name="shoulder_flexion" type="revolute">
    <parent link="base"/>
    <child link="shoulder_flexion_link"/>
    <origin xyz="0.02 0.03 0.12" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="2.6" effort="40" velocity="6"/>
    <dynamics damping="0.2" friction="1"/>
  </joint>
  <link name="shoulder_flexion_link">
    <inertial>
      <origin xyz="-0.05 -0.015 -0.04" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <joint name="shoulder_abduction" type="revolute">
    <parent link="shoulder_flexion_link"/>
    <child link="shoulder_abduction_link"/>
    <origin xyz="-0.11 -0.03 -0.08" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.35" upper="1.4" effort="40" velocity="6"/>
    <dynamics damping="0.2" friction="1"/>
  </joint>
  <link name="shoulder_abduction_link">
    <inertial>
      <origin xyz="0.05 -0.01 -0.02" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.00112" iyz="0" izz="0.00112"/>
    </inertial>
  </link>
  <joint name="shoulder_rotation" type="revolute">
    <parent link="shoulder_abduction_link"/>
    <child link="shoulder_rotation_link"/>
    <origin xyz="0.09 0 -0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" effort="40" velocity="6"/>
    <dynamics damping="0.2" friction="1"/>
  </joint>
  <link name="shoulder_rotation_link">
    <inertial>
      <origin xyz="0 -0.15 0.06" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0135" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.0135"/>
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
      <inertia ixx="0.0038" ixy="0" ixz="0" iyy="0.00031" iyz="0" izz="0.0038"/>
    </inertial>
  </link>
  <joint name="forearm_cuff_mount" type="fixed">
    <parent link="elbow_flexion_link"/>
    <child link="forearm_cuff"/>
    <origin xyz="0 -0.16 0" rpy="0 0 0"/>
  </joint>
  <link name="forearm_cuff"/>
</robot>
