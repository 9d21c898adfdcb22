env_id: exo_envs/ImpulsiveWalk-v0
env_kwargs:
  device: passive
  action_mode: velocity
  velocity_scale: 0.1
  obs_mode: relative
  fall_penalty: 5000.0
  reset_noise_max: 0.03
  step_noise_scale: 0.005
  step_offset:
  - 0.003320502
  - 0.003151075
  - 0.002841458
  - 0.002841458
  - -0.00722794
  - 0.017465367
  - 0.017476935
  - 0.019051822
  - 0.014523119
  - -0.047951899
  step_offset_spread: 1.0
seed: 1
timesteps: 600000
hyperparams:
  policy: MlpPolicy
  n_envs: 32
  vec_env: native
  n_steps: 64
  batch_size: 512
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.9
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  residual_scale: null
  shaping: null
  policy_kwargs:
    net_arch:
    - 128
    - 128
    log_std_init: -3.0
  normalize:
    norm_obs: false
    norm_reward: true
    clip_reward: 10.0
    gamma: 0.95
  env_kwargs:
    device: passive
    action_mode: velocity
    velocity_scale: 0.05
    obs_mode: relative
    fall_penalty: 5000.0
    reset_noise_max: 0.03
    step_noise_scale: 0.005
init: checkpoint 1762176 of run ImpulsiveWalk-v0_passive_s0_20261222-091420 (this folder's first version, commit 7209b27)
wall_clock_s: 1792.2
selected_checkpoint:
  env_steps: 384384
  source_run: ImpulsiveWalk-v0_passive_s1_20261222-110232
  validation:
  - noise 0.02
  - drift 0.3 %
  - bias 3 mrad
  - PyBullet 0.25 ms
model_card:
  nominal_W_J: 351.1
  optimum_W_J: 302.06
  measured: exact engine, nominal start, deterministic (tests/train/test_shipped_policies.py)
  training: python -m train.ppo --preset robust --env-kwargs velocity_scale=0.1 --offset-engine
    engine=pybullet time_step=5e-4 --offset-spread 1.0 --timesteps 2000000 --seed 0 (stopped at
    1 821 024 steps; checkpoint 1 762 176 chosen by train.select), then the same command with
    --init that checkpoint --timesteps 600000 --seed 1 (this checkpoint at 384 384 of those)
  training_wall_clock_min: 134
  selected: python -m train.select --episodes 3 over every fourth checkpoint, each stage (42,
    then 21 candidates; never the test set)
