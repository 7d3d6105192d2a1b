# A shoulder-elevation reach: from the neutral working posture the human raises the arm forward
# (flexion +0.6 rad) and slightly sideways (abduction +0.2 rad) in 1.5 s (min-jerk), holds 1 s,
# returns in 1.5 s and holds. The exo should follow without being felt: effort and tracking
# ratios near 1, small cuff forces. Targets stay inside the exo's joint ranges.
name: shoulder_elevation_reach
description: Min-jerk shoulder elevation reach (flexion +0.6, abduction +0.2 rad) and return.
duration: 6.0
subject: male50
initial_state:
  neutral: [0.5, 0.3, 0.0, 1.57, 0.0]   # rad
  qdot: [0, 0, 0, 0, 0]                 # rad/s: at rest
task:
  - hold: 0.5                                                    # s
  - reach: {target: [1.1, 0.5, 0.0, 1.57, 0.0], duration: 1.5}   # rad, s
  - hold: 1.0
  - reach: {target: [0.5, 0.3, 0.0, 1.57, 0.0], duration: 1.5}
  - hold: 1.5
controllers: [none, gravity, smc, itsmc, passivity, aitsmc]
