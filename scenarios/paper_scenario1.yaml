# The reference paper's first scenario (Mirzaee & Kazemi, section 4.1, Fig. 2, Table 1) as a
# co-simulation on the anatomical exo worn by the default subject (docs/architecture.md "The run path").
# Units SI: s, m, rad, rad/s, N. Every key is optional; defaults are given in the comments and in
# docs/scenario_reference.md.
name: paper_scenario1
description: >
  Paper scenario 1: q(0) read as offsets from the neutral working posture, q'(0) as printed,
  the human aligned with the exo and intending to hold q(0), the paper's F_e(t) applied to the
  human hand as a ground-frame force.
duration: 10.0          # s, the length of the paper's figures (default 10)
control_period: 0.001   # s, zero-order hold of every input (default 0.001)
policy_period: 0.010    # s, aitsmc gain-policy period (default 0.010)
seed: 1                 # sensor-noise stream (default 1)
integrator: {kind: midpoint, accuracy: 1.0e-3}    # midpoint | heun | rk-merson | rk3 | rk-feldberg | verlet | semi-explicit-euler2 | arkode-heun
subject: male50         # human_model preset: male50 | female50 | female05 | male95 (default male50)
exo:
  preset: anatomical    # the only preset that can be worn (seed-dh has no elbow axis)
  # upper_arm_length / forearm_length [m] default to the subject's segment lengths (aligned);
  # shoulder_offset [m] (ground frame, default [0,0,0]) misaligns the exo shoulder centre.
# The controllers' nominal model and the sensors are the realistic defaults (docs/scenario_reference.md,
# docs/sensors_actuators_cuffs.md): nominal_model_errors {mass: -0.08, com: 0.05, friction: -0.3,
# armature: -0.1, upper_arm_length: 0.005, forearm_length: -0.005, joint_offset: 0.3-0.6 deg}; load
# cells with 0.06 N noise, a residual bias, drift, a 250 Hz filter and a 1 ms bus delay; 17-bit
# encoders, 1 ms delay. `nominal_model_errors: ideal` / `sensors: ideal` for studies.
initial_state:
  neutral: [0.5, 0.3, 0.0, 1.57, 0.0]     # rad, neutral working posture (docs/architecture.md "The run path")
  q_offset: [0.4, 0.4, -0.1, -0.1, 0.1]   # rad, the paper's q(0); q(0) = clip(neutral + offset)
                                          #   into the exo joint ranges -> [0.9, 0.7, -0.1, 1.47, 0.1]
  qdot: [-0.4, 0.6, -1.5, -1.5, 1.0]      # rad/s, the paper's q'(0) as printed
  initial_velocity_scale: 1.0             # q'(0) = scale x qdot; 1 = the paper's numbers (default 1)
task:                                     # the human's intended motion, from q(0)
  - hold: 10.0                            # s: hold q(0) (empty task = hold for the whole run)
disturbances:
  - body: human_hand                      # human_hand | human_forearm | human_upper_arm | exo_handle | exo_link0..4
    point: [0, 0, 0]                      # m, in the body frame (the wrist centre)
    frame: ground                         # the force components are in ground (x fwd, y up, z lateral)
    # F_e(t) of the paper in N; step(x) = 1 for x >= 0 is the paper's unit step u(t - t0).
    force: ["sin(t)*step(t-2)", "0.1*cos(t)*step(t-1)", "0.2*sin(t)*step(t)"]
controllers:                              # compared in this order; params/safety: registry keys
  - none                                  # u = 0 (reference)
  - gravity                               # u = G^(q) (reference)
  - smc
  - itsmc
  - passivity
  - aitsmc                                # gains from policies/aitsmc_default.policy (PPO); policy: fixed for the fixed gains
# The paper's Table 1, for relative comparisons only: its absolute values are NOT comparable
# with ours (docs/architecture.md correction 8).
paper_table:
  name: Table 1
  rows:
    smc: {label: SMC, ISE: 3.6057, ITSE: 4.4902, CE: 328947.46, ACM: 9.7446e-2}
    itsmc: {label: ITSMC with exponential term, ISE: 3.6318, ITSE: 3.3252, CE: 11887.85, ACM: 7.1734e-3}
    passivity: {label: Adaptive passivity-based (Khan et al. 2016), ISE: 1.7971, ITSE: 0.8160, CE: 9324.22, ACM: 5.1365e-3}
    aitsmc: {label: AITSMC with exponential term (and PPO), ISE: 0.9654, ITSE: 0.2343, CE: 6064.05, ACM: 4.6461e-3}
