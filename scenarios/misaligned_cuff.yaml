# A misaligned exo: its shoulder centre sits 2 cm forward and 1.5 cm above the human's (a typical
# donning error), and its upper-arm link is 1.5 cm longer than the subject's humerus. The cuffs
# are strapped on at rest at the start posture, so misalignment loads them only as the arm moves:
# here an elbow sinusoid with a shoulder flexion sinusoid after it.
name: misaligned_cuff
description: Exo shoulder centre offset 2 cm forward, 1.5 cm up; upper-arm link 1.5 cm long.
duration: 8.0
subject: male50
exo:
  shoulder_offset: [0.02, 0.015, 0.0]   # m, ground frame (x forward, y up)
  upper_arm_length: 0.2967              # m: male50's 0.2817 + 0.015
initial_state:
  neutral: [0.5, 0.3, 0.0, 1.57, 0.0]   # rad
  qdot: [0, 0, 0, 0, 0]
task:
  - sinusoid: {joint: elbow_flexion, amplitude: 0.4, frequency: 0.5, duration: 4.0}
  - sinusoid: {joint: shoulder_flexion, amplitude: 0.3, frequency: 0.5, duration: 4.0}
controllers: [none, gravity, smc, itsmc, passivity, aitsmc]
