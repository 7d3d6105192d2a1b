# Transparency during motion: the human flexes and extends the elbow as a 0.5 Hz sinusoid of
# 0.4 rad amplitude about the neutral posture, no external force. 1.0 effort and tracking ratios
# would mean the exo is not felt.
name: elbow_sinusoid_0p5hz
description: Elbow sinusoid 0.5 Hz, 0.4 rad, from the neutral posture; no disturbance.
duration: 10.0
subject: male50
initial_state:
  neutral: [0.5, 0.3, 0.0, 1.57, 0.0]   # rad
  q_offset: [0, 0, 0, 0, 0]             # rad: start at the neutral posture
  qdot: [0, 0, 0, 0, 0]                 # rad/s: at rest
task:
  - sinusoid: {joint: elbow_flexion, amplitude: 0.4, frequency: 0.5, duration: 10.0}   # rad, Hz, s
controllers: [none, gravity, smc, itsmc, passivity, aitsmc]
