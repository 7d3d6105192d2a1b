# Ablation (issue 16 item 5): our-reward configuration with a memoryless network (an MLP on the
# last frame only) instead of the LSTM + attention over 8 frames; everything else the same.
# Derived from ablation_our_reward.train.yaml (our reward), this one change:
#   exozero train policies/ablation_memoryless.train.yaml --out runs/ablations/train_memoryless
# Every key, its unit and default: README "Training". Paths are relative to this file.
seed: 1
# The task set: each episode picks one of these (its task, disturbances, initial state).
# shoulder_elevation_reach.yaml is left out: with sampled subjects the fixed-gain itsmc trips the
# protective stop there (shoulder rotation > 6 rad/s near the gimbal's singular posture) in 5 of 6
# subjects (exozero sweep ... --subjects 6 --seed 1000 --controllers itsmc --duration 3), and those
# episodes, whose ISE is ~1000x the others', drowned the learning signal of earlier runs.
scenarios:
  - ../scenarios/paper_scenario1.yaml
  - ../scenarios/paper_scenario2.yaml
  - ../scenarios/elbow_sinusoid_0p5hz.yaml
episode_duration: 3.0          # [s], the first 3 s of the picked scenario
action_layout: shared          # shared: [K1, K2, K3] on all joints | per_joint: 15 gains
# The aitsmc parameters (registry defaults = the itsmc tuned by scripts/tune_baselines.sh under the
# realistic defaults); the fixed gains k1, k2, k3 are the centre of the action ranges, so the
# untrained policy is the tuned itsmc.
controller: {name: aitsmc, params: {}}
# Training subjects: PopulationSampler(seed), a fresh subject every episode. Evaluation uses
# other seeds and the four presets.
population: {seed: 1000, pool: 0}
randomization:
  cuff_stiffness: [0.67, 1.5]   # factor on each cuff's translational stiffness, log-uniform
  cuff_shift: 0.02              # [m] cuff centres moved along their links
  shoulder_offset: 0.01         # [m] per axis, exo shoulder centre vs the human's
  link_length_mismatch: 0.01    # [m] exo link lengths vs the subject's
  mass_error: 0.2               # nominal-model mass error in +-0.2
  com_error: 0.1
  force_noise_max: 0.5          # [N] load-cell force noise sd in [0, 0.5]
  torque_noise_max: 0.02        # [N m]
  load_cell_delay_max: 0.002    # [s]
  disturbance_force_max: 4.0    # [N] extra sinusoidal hand force per axis
  disturbance_frequency_max: 1.0  # [Hz]
# Reward (issue 16 item 2; README "Reward"): ISE + w_F sum over cuffs of |F|^2 dt + w_N |null-space
# cuff load|^2 dt + w_CE CE + w_ch chattering. Under this randomisation (misaligned joints, 4 N
# hand disturbances) the tuned itsmc's episodes have RMS tau_int ~0.3 N m and RMS cuff force
# ~2 N: w_F = w_N = 0.02 m^2 makes the cuff terms about twice the ISE rather than 100x (0.2 and 1,
# sized on the aligned evaluation runs, drowned the ISE: validation J 38.7 vs itsmc 38.8).
# w_ch = 1e-5 N m s prices the itsmc's chattering (~500 N m/s) at ~10 % of its ISE over a 3 s
# episode, so the policy cannot buy ISE with chattering for free; w_CE = 0 (CE is set by gravity
# and barely depends on the gains).
reward: {kind: ours, ce_weight: 0, chattering_weight: 1.0e-5, cuff_weight: 0.02, null_space_weight: 0.02,
         failure_penalty: 0.3}
network: {trunk: last_frame_mlp, window: 1, lstm_hidden: 32, dense: [32], init_log_std: -1.0}
ppo:
  workers: 2
  steps_per_worker: 300         # = one 3 s episode per worker per update
  updates: 600
  epochs: 5
  minibatch: 100
  learning_rate: 3.0e-4
  gamma: 0.98
  gae_lambda: 0.95
  clip: 0.2
  target_kl: 0.02
  reward_scale: 100.0
  # eq. 37 cost beta (|s|^2/2 + lambda |s|_1) on s_{t+1}, per policy step: beta = 1e-4 keeps it a
  # shaping term (~3% of the ISE term); at 0.01 it outweighed the ISE term 2.5:1 and the second
  # training run drifted to a higher validation ISE.
  lyapunov_beta: 1.0e-4
  lyapunov_lambda: 0.1
checkpoint_every: 10
validation: {episodes: 4, seed: 5000, every: 10}
