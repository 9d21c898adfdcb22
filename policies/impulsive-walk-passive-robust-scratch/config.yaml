env_id: exo_envs/ImpulsiveWalk-v0
env_kwargs:
  device: passive
  action_mode: velocity
  velocity_scale: 0.1
  obs_mode: relative
  fall_penalty: 5000.0
  reset_noise_max: 0.03
  step_noise_scale: 0.005
  step_offset: &id001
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
  payload_spread: 0.15
  link_mass_spread: 0.15
seed: 1
timesteps: 3000000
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
    velocity_scale: 0.1
    obs_mode: relative
    fall_penalty: 5000.0
    reset_noise_max: 0.03
    step_noise_scale: 0.005
    step_offset: *id001
    step_offset_spread: 1.0
    payload_spread: 0.15
    link_mass_spread: 0.15
wall_clock_s: 484.0
selected_checkpoint:
  env_steps: 2249856
  source_run: ImpulsiveWalk-v0_passive_s1_20261224-005923
  validation:
  - noise 0.02
  - drift 0.3 %
  - bias 3 mrad
  - PyBullet 0.25 ms
model_card:
  nominal_W_J: 311.4
  optimum_W_J: 302.06
  measured: exact engine, nominal start, deterministic (tests/train/test_shipped_policies.py)
  training: python -m train.study --train --preset robust-scratch --seeds 0 1 2 3 4 --timesteps 3000000
    --select validation --baselines expert --episodes 10 --out study (47 min on 2 cores); seed 1,
    checkpoint 2 249 856 chosen on the validation conditions, best of the 5 seeds' chosen checkpoints
    by train.select's ranking (19.2 steps, 1050 J)
