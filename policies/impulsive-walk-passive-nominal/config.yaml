env_id: exo_envs/ImpulsiveWalk-v0
env_kwargs:
  device: passive
  action_mode: velocity
  velocity_scale: 0.05
  obs_mode: relative
  fall_penalty: 5000.0
seed: 0
timesteps: 1000000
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
selected_checkpoint:
  env_steps: 638976
  source_run: ImpulsiveWalk-v0_passive_s0_20261217-232541
  validation:
  - nominal
model_card:
  nominal_W_J: 329.8
  optimum_W_J: 302.06
  measured: exact engine, nominal start, deterministic (train.select --on nominal;
    tests/train/test_shipped_policies.py)
  training_wall_clock_h: 1.9
