# The reference paper's second scenario (Mirzaee & Kazemi, section 4.2, Fig. 3, Table 2) as a
# co-simulation on the anatomical exo worn by the default subject (docs/architecture.md "The run path").
# Units SI: s, m, rad, rad/s, N. Keys and defaults: see paper_scenario1.yaml and docs/scenario_reference.md.
name: paper_scenario2
description: >
  Paper scenario 2: q(0) read as offsets from the neutral working posture and clipped into the
  exo joint ranges, q'(0) as printed (the paper prints q(0) twice; we use those numbers as rad/s,
  docs/architecture.md correction 8), the human aligned and holding q(0), the paper's F_e(t) on the human hand.
duration: 10.0
control_period: 0.001
policy_period: 0.010
seed: 1
integrator: {kind: midpoint, accuracy: 1.0e-3}
subject: male50
exo: {preset: anatomical}
# The controllers' nominal model and the sensors are the realistic defaults (docs/scenario_reference.md,
# docs/sensors_actuators_cuffs.md): nominal_model_errors {mass: -0.08, com: 0.05, friction: -0.3,
# armature: -0.1, upper_arm_length: 0.005, forearm_length: -0.005, joint_offset: 0.3-0.6 deg}; load
# cells with 0.06 N noise, a residual bias, drift, a 250 Hz filter and a 1 ms bus delay; 17-bit
# encoders, 1 ms delay. `nominal_model_errors: ideal` / `sensors: ideal` for studies.
initial_state:
  neutral: [0.5, 0.3, 0.0, 1.57, 0.0]     # rad
  q_offset: [-0.4, 0.8, 0.4, -1.7, 1.1]   # rad, the paper's q(0): neutral + offset =
                                          #   [0.1, 1.1, 0.4, -0.13, 1.1]; the elbow is clipped to 0
  qdot: [-0.4, 0.8, 0.4, -1.7, 1.1]       # rad/s, the printed "q(0)" repeated (docs/architecture.md correction 8)
  initial_velocity_scale: 1.0
task:
  - hold: 10.0
disturbances:
  - body: human_hand
    point: [0, 0, 0]
    frame: ground
    force: ["1.2*sin(t)*step(t)", "1.2*cos(t)*step(t-5)", "-1.5*cos(t)*step(t-4)"]   # N
controllers: [none, gravity, smc, itsmc, passivity, aitsmc]
paper_table:    # the paper's Table 2, for relative comparisons only (docs/architecture.md correction 8)
  name: Table 2
  rows:
    smc: {label: SMC, ISE: 27.9928, ITSE: 34.9739, CE: 355072.23, ACM: 2.8333e-1}
    itsmc: {label: ITSMC with exponential term, ISE: 27.4683, ITSE: 24.9798, CE: 18014.46, ACM: 1.2015e-1}
    passivity: {label: adaptive passivity-based (Khan et al. 2016), ISE: 13.7801, ITSE: 6.2462, CE: 16452.17, ACM: 4.6911e-2}
    aitsmc: {label: AITSMC with exponential term and PPO, ISE: 6.1631, ITSE: 1.4082, CE: 13461.64, ACM: 4.7691e-2}
