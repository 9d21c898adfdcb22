env_id: exo_envs/ImpulsiveWalk-v0
env_kwargs:
  device: passive
  action_mode: velocity
  velocity_scale: 0.1
  obs_mode: relative
  fall_penalty: 5000.0
  reset_noise_max: 0.03
  step_noise_scale: 0.005
  step_bias_angle: 0.002
  step_bias_rate: 0.012
  payload_spread: 0.2
  link_mass_spread: 0.075
  step_length_spread: 0.075
  model_grid: 4
  observe_model: true
  project_impulses: true
seed: 0
timesteps: 1752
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
imitation:
  algorithm: DAgger
  teacher: expert
  iterations: 5
  episodes: 20
  epochs: 2000
  offset_engine:
    engine: pybullet
    time_step: 0.0005
  offset:
  - - 0.00332050231379262
    - 0.003151075080301019
    - 0.002841458163627475
    - 0.0028414581636220957
    - -0.00722793951894044
  - - 0.017465366569203257
    - 0.017476934787100707
    - 0.019051822339696378
    - 0.014523119315382749
    - -0.04795189855501233
  - 0.5
wall_clock_s: 342.7
model_card:
  nominal_W_J: 304.0
  optimum_W_J: 302.06
  measured: exact engine, nominal start, deterministic (tests/train/test_shipped_policies.py)
  training: python -m train.imitate --env-kwargs step_bias_angle=0.002 step_bias_rate=0.012
    payload_spread=0.2 link_mass_spread=0.075 step_length_spread=0.075 model_grid=4
    observe_model=true velocity_scale=0.1 --offset-engine engine=pybullet time_step=5e-4
    --iterations 5 --episodes 20 --seed 0 (DAgger, 1752 expert labels)
  training_wall_clock_min: 5.7
  selected: ranked first by train.select's validation conditions (never the test set) of
    seven runs at velocity_scale 0.1 (seeds 0-4; seeds 0 and 1 with --teacher adaptive_expert)
  deployed_with: 'project_impulses=True: the network''s impulse targets moved to the
    nearest admissible ones'
