# The reference paper's first scenario (Mirzaee & Kazemi, section 4.1, Fig. 2, Table 1) replayed
# as printed on the seed-dh exo ALONE (docs/architecture.md "The run path"): no human, no straps; q(0) and q'(0)
# are the paper's numbers as joint angles of the seed-dh chain (eqs. 3-7 with the eq. 3 fix), and
# F_e(t) acts at the end effector in ground. The controllers see E = J(q)^T F_e (an ideal
# end-effector force sensor, no load-cell model), so E is set by the disturbance and the posture,
# which is why the paper's ISE hardly depends on the controller (docs/architecture.md correction 8).
# Units SI. Keys and defaults: docs/scenario_reference.md.
name: paper_scenario1_exo_only
description: >
  Paper scenario 1 on the seed-dh exo alone: q(0), q'(0) as printed, F_e(t) at the end effector.
mode: exo_only          # the exo alone (default cosim: the exo worn by a human)
duration: 10.0          # s
control_period: 0.001   # s
policy_period: 0.010    # s
seed: 1
integrator: {kind: midpoint, accuracy: 1.0e-3}
exo: {preset: seed-dh}  # the paper's DH chain (only in mode exo_only: it cannot be worn)
# nominal_model_errors and the encoders: the realistic defaults (docs/sensors_actuators_cuffs.md);
# `nominal_model_errors: ideal` for the exact model. The end-effector force F_e reaches the
# controller as E = J^T F_e without a load-cell model in exo-only mode (docs/limitations.md).
initial_state:
  neutral: [0, 0, 0, 0, 0]                # rad: the paper's q(0) is taken as printed
  q_offset: [0.4, 0.4, -0.1, -0.1, 0.1]   # rad, the paper's q(0) (seed-dh ranges are +-2.8 rad)
  qdot: [-0.4, 0.6, -1.5, -1.5, 1.0]      # rad/s, the paper's q'(0)
disturbances:
  - body: exo_end_effector                # the seed-dh end effector (eq. 7's frame origin)
    point: [0, 0, 0]
    frame: ground
    force: ["sin(t)*step(t-2)", "0.1*cos(t)*step(t-1)", "0.2*sin(t)*step(t)"]   # N, as printed
controllers: [none, gravity, smc, itsmc, passivity, aitsmc]
paper_table:            # the paper's Table 1, for relative comparisons only (docs/architecture.md correction 8)
  name: Table 1
  rows:
    smc: {label: SMC, ISE: 3.6057, ITSE: 4.4902, CE: 328947.46, ACM: 9.7446e-2}
    itsmc: {label: ITSMC with exponential term, ISE: 3.6318, ITSE: 3.3252, CE: 11887.85, ACM: 7.1734e-3}
    passivity: {label: Adaptive passivity-based (Khan et al. 2016), ISE: 1.7971, ITSE: 0.8160, CE: 9324.22, ACM: 5.1365e-3}
    aitsmc: {label: AITSMC with exponential term (and PPO), ISE: 0.9654, ITSE: 0.2343, CE: 6064.05, ACM: 4.6461e-3}
