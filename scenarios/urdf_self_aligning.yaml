# The anatomical exo's shoulder and elbow with a self-aligning forearm cuff
# (exos/anatomical_self_aligning.urdf): a passive slide along the forearm and a passive roll about
# it carry the forearm cuff, so the cuff follows the forearm instead of squeezing it when the exo's
# joints and the wearer's are not aligned (Jarrasse & Morel 2012). The exo sits 2 cm forward and
# 1.5 cm above the human shoulder, as in misaligned_cuff.yaml.
name: urdf_self_aligning
description: Anatomical shoulder + elbow with a passive forearm slide and roll, exo base 2 cm forward, 1.5 cm up.
duration: 8.0
subject: male50
exo:
  urdf: ../exos/anatomical_self_aligning.urdf
  base: {xyz: [0.02, 0.015, 0.0]}        # m, ground frame (x forward, y up)
  joints:
    forearm_cuff_slide: {passive: {stiffness: 0, damping: 5.0, friction: 0.5}}   # N/m, N s/m, N
    forearm_cuff_roll: {passive: {stiffness: 0, damping: 0.05, friction: 0.05}}  # N m/rad, N m s/rad, N m
cuffs:
  upper_arm: {exo_link: upper_arm_cuff, segment: upper_arm, distance: 0.14}
  forearm: {exo_link: forearm_cuff, segment: forearm, distance: 0.16}
  handle: none
initial_state:
  neutral: [0.5, 0.3, 0.0, 1.57, 0.0]
task:
  - sinusoid: {joint: elbow_flexion, amplitude: 0.4, frequency: 0.5, duration: 4.0}
  - sinusoid: {joint: shoulder_flexion, amplitude: 0.3, frequency: 0.5, duration: 4.0}
controllers:
  - none
  - gravity
  - smc
  - itsmc
  # passivity's per-joint defaults are the anatomical exo's: the two cuff joints need theirs (their
  # command is dropped: they have no actuator).
  - {name: passivity, params: {kd: [3.9466, 3.9466, 3.9466, 1.9733, 0, 0]}}
