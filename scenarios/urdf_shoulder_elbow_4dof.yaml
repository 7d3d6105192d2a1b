# A URDF exo nobody here wrote into the code: exos/shoulder_elbow_4dof.urdf, a 4-DOF
# shoulder-elbow exo whose three shoulder axes do not meet at one point (as in a serial shoulder
# mechanism) and which has no pronation joint. Its two cuffs are mounted on the URDF's cuff links
# and placed on the human by segment and distance; the exo's initial posture is solved from the
# human's (summary.json: controllers.NAME.initial_posture). The task is misaligned_cuff's.
name: urdf_shoulder_elbow_4dof
description: 4-DOF URDF exo (offset shoulder axes, no pronation), two cuffs, elbow then shoulder sinusoid.
duration: 8.0
subject: male50
exo:
  urdf: ../exos/shoulder_elbow_4dof.urdf
cuffs:
  upper_arm: {exo_link: upper_arm_cuff, segment: upper_arm, distance: 0.14}
  forearm: {exo_link: forearm_cuff, segment: forearm, distance: 0.16}
  handle: none
initial_state:
  neutral: [0.5, 0.3, 0.0, 1.57, 0.0]   # rad, the human's posture
task:
  - sinusoid: {joint: elbow_flexion, amplitude: 0.4, frequency: 0.5, duration: 4.0}
  - sinusoid: {joint: shoulder_flexion, amplitude: 0.3, frequency: 0.5, duration: 4.0}
controllers: [none, gravity, smc, itsmc, passivity]
