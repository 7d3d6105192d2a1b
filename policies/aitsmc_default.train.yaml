# Training configuration of the shipped policy policies/aitsmc_default.policy (its best.policy):
#   exozero train policies/aitsmc_default.train.yaml --out runs/ablations/train_paper_reward
# Trained on the reference paper's signal, the eq. 37 Lyapunov cost on s alone (reward kind
# paper, lyapunov_beta 1, lambda 0.1). Of the four variants trained with the same budget
# (scripts/ablations.sh: this one, our reward, our reward with a memoryless network, our reward
# with per-joint gains) it has the best validation J (1.5073 vs the fixed-gain itsmc's 1.5342;
# our reward 1.5303), so it ships; README "Ablations".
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
# Reward: kind paper, no task cost; the weights below only define the validation objective J
# (ISE + w_F cuff_sq + w_N null_sq + w_ch chattering) by which best.policy is chosen, the same
# for every variant. See ablation_our_reward.train.yaml for our reward's weights and reasons.
reward: {kind: paper, ce_weight: 0, chattering_weight: 1.0e-5, cuff_weight: 0.02, null_space_weight: 0.02,
         failure_penalty: 0.3}
network: {trunk: lstm_attention, window: 8, lstm_hidden: 32, dense: [32], init_log_std: -1.0}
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
  precision: fp32               # the optimisation's scalars (default fp32; fp64 for studies); rollouts act in fp64
  reward_scale: 100.0
  # eq. 37 cost beta (|s|^2/2 + lambda |s|_1) on s_{t+1}, per policy step: the whole training
  # signal here.
  lyapunov_beta: 1.0
  lyapunov_lambda: 0.1
checkpoint_every: 10
validation: {episodes: 4, seed: 5000, every: 10}
