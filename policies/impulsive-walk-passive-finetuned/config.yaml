env_id: exo_envs/ImpulsiveWalk-v0
env_kwargs:
  device: passive
  action_mode: velocity
  velocity_scale: 0.05
  obs_mode: relative
  fall_penalty: 5000.0
  reset_noise_max: 0.03
  step_noise_scale: 0.005
  step_bias_angle: 0.002
  step_bias_rate: 0.012
  project_impulses: true
seed: 0
timesteps: 120000
hyperparams:
  policy: MlpPolicy
  n_envs: 32
  vec_env: native
  n_steps: 64
  batch_size: 512
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.9
  learning_rate: 0.0001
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
init: policies/impulsive-walk-passive-imitation
wall_clock_s: 831.1
model_card:
  nominal_W_J: 319.8
  optimum_W_J: 302.06
  measured: exact engine, nominal start, deterministic (tests/train/test_shipped_policies.py)
  training: python -m train.ppo --preset robust --init policies/impulsive-walk-passive-imitation
    --env-kwargs step_bias_angle=0.002 step_bias_rate=0.012 project_impulses=true
    --hyperparams learning_rate=1e-4 --timesteps 120000 --eval-freq 10000
  training_wall_clock_min: 13.9
