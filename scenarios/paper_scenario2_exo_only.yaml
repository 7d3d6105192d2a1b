# The reference paper's second scenario (Mirzaee & Kazemi, section 4.2, Fig. 3, Table 2) replayed
# as printed on the seed-dh exo ALONE (docs/architecture.md "The run path"): no human; q(0) as printed (no
# clipping is needed: the seed-dh ranges are +-2.8 rad), q'(0) = the printed "q(0)" repeated, used
# as rad/s (docs/architecture.md correction 8), F_e(t) at the end effector in ground; the controllers see
# E = J(q)^T F_e. Units SI. Keys and defaults: docs/scenario_reference.md.
name: paper_scenario2_exo_only
description: >
  Paper scenario 2 on the seed-dh exo alone: q(0), q'(0) as printed, F_e(t) at the end effector.
mode: exo_only
duration: 10.0
control_period: 0.001
policy_period: 0.010
seed: 1
integrator: {kind: midpoint, accuracy: 1.0e-3}
exo: {preset: seed-dh}
# nominal_model_errors and the encoders: the realistic defaults (docs/sensors_actuators_cuffs.md);
# `nominal_model_errors: ideal` for the exact model. The end-effector force F_e reaches the
# controller as E = J^T F_e without a load-cell model in exo-only mode (docs/limitations.md).
initial_state:
  neutral: [0, 0, 0, 0, 0]                # rad
  q_offset: [-0.4, 0.8, 0.4, -1.7, 1.1]   # rad, the paper's q(0)
  qdot: [-0.4, 0.8, 0.4, -1.7, 1.1]       # rad/s, the printed "q(0)" repeated (docs/architecture.md correction 8)
disturbances:
  - body: exo_end_effector
    point: [0, 0, 0]
    frame: ground
    force: ["1.2*sin(t)*step(t)", "1.2*cos(t)*step(t-5)", "-1.5*cos(t)*step(t-4)"]   # N, as printed
controllers: [none, gravity, smc, itsmc, passivity, aitsmc]
paper_table:
  name: Table 2
  rows:
    smc: {label: SMC, ISE: 27.9928, ITSE: 34.9739, CE: 355072.23, ACM: 2.8333e-1}
    itsmc: {label: ITSMC with exponential term, ISE: 27.4683, ITSE: 24.9798, CE: 18014.46, ACM: 1.2015e-1}
    passivity: {label: adaptive passivity-based (Khan et al. 2016), ISE: 13.7801, ITSE: 6.2462, CE: 16452.17, ACM: 4.6911e-2}
    aitsmc: {label: AITSMC with exponential term and PPO, ISE: 6.1631, ITSE: 1.4082, CE: 13461.64, ACM: 4.7691e-2}
