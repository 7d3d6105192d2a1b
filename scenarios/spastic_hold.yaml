# A spastic subject holding the neutral working posture while brief pushes on the forearm
# stretch the elbow muscles: the stretch reflex fires (human_model ReflexParams, enabled in the
# subject file) and the cuffs see the reflex bursts. A transparent exo lets the arm be pushed and
# recover as it would alone; a stiff or chattering controller adds stretch and so more reflex.
# Units SI. Every key and its default: docs/scenario_reference.md.
name: spastic_hold
description: >
  Spastic subject (male50 with a strong velocity-dependent stretch reflex) holding the neutral
  posture; 0.15 s pushes on the forearm at 1 s (down) and 3 s (up) stretch the elbow muscles.
duration: 5.0
subject: {file: subjects/spastic_male50.yaml}   # relative to this file
initial_state:
  neutral: [0.5, 0.3, 0.0, 1.57, 0.0]   # rad
  qdot: [0, 0, 0, 0, 0]                 # rad/s
task:
  - hold: 5.0                           # s: the intended posture is q(0) throughout
disturbances:
  - body: human_forearm
    point: [0, -0.2, 0]                 # m, in the forearm frame (segment along -y): near the wrist
    frame: ground
    # pulse(x, w) = 1 for 0 <= x < w: 20 N down at 1 s (elbow extended: flexors stretched), 20 N up at 3 s.
    force: ["0", "-20*pulse(t-1, 0.15) + 20*pulse(t-3, 0.15)", "0"]
controllers: [none, gravity, smc, itsmc, passivity, aitsmc]
