# A drinking-like activity of daily living, twice: reach forward to a cup (shoulder flexion up,
# elbow opening), bring it to the mouth (elbow flexed, slight internal rotation and supination),
# back to the table, and rest. Postures are plausible, not measured: shoulder flexion 0.9 / 0.6,
# elbow 0.9 (reach) and 2.2 rad (mouth), all inside the exo's ranges. Each move is min-jerk.
name: drinking_adl
description: Drinking-like ADL sequence (reach cup, to mouth, back, rest), two repetitions.
duration: 12.0
subject: male50
initial_state:
  neutral: [0.5, 0.3, 0.0, 1.57, 0.0]   # rad
  qdot: [0, 0, 0, 0, 0]                 # rad/s
task:
  - hold: 0.5
  - reach: {target: [0.9, 0.25, 0.0, 0.9, 0.0], duration: 1.2}    # to the cup
  - hold: 0.5                                                     # grasp
  - reach: {target: [0.6, 0.35, 0.3, 2.2, -0.4], duration: 1.5}   # to the mouth
  - hold: 0.8                                                     # drink
  - reach: {target: [0.9, 0.25, 0.0, 0.9, 0.0], duration: 1.5}    # back to the table
  - reach: {target: [0.5, 0.3, 0.0, 1.57, 0.0], duration: 1.0}    # rest
  - reach: {target: [0.9, 0.25, 0.0, 0.9, 0.0], duration: 1.2}
  - hold: 0.5
  - reach: {target: [0.6, 0.35, 0.3, 2.2, -0.4], duration: 1.5}
  - hold: 0.8
  - reach: {target: [0.5, 0.3, 0.0, 1.57, 0.0], duration: 1.0}
controllers: [none, gravity, smc, itsmc, passivity, aitsmc]
