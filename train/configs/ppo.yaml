# PPO hyper-parameters keyed by env id (RL Zoo convention); override any with --hyperparams k=v.
#
# Why these values (measured, docs/training.md): the ballistic gait is a knife
# edge. The expert plus 0.03 N m s of action noise walks, plus 0.1 N m s falls within a step
# (benchmarks/impulse_precision.py), and the feedback that keeps it walking has gains up to
# 3600 N m s per rad (benchmarks/linear_feedback.py). PPO does not find that feedback by
# Gaussian exploration (docs/training.md: what was tried). So actions are residuals of at most
# residual_scale N m s around a base controller (train/residual.py): 'linear_expert', the
# expert's feedback linearised at the simulated periodic state (it walks on its own), or
# 'nominal', the periodic gait's constant impulses (PPO must then learn all the feedback;
# it does not). Exploration exp(log_std_init) * residual_scale = 0.03 N m s, updates held to
# target_kl, and a potential-based shaping towards the nominal pre-impact state
# (train/shaping.py; it leaves the optimal policy unchanged).
exo_envs/ImpulsiveWalk-v0:
  policy: MlpPolicy
  n_envs: 2
  vec_env: subproc      # one env process per core ('dummy': all in this process)
  n_steps: 256          # gait steps per env per rollout (an episode is at most 20)
  batch_size: 128
  n_epochs: 10
  gamma: 0.95           # about a 20-step horizon, the episode length
  gae_lambda: 0.9
  learning_rate: 1.0e-4
  target_kl: 0.02
  clip_range: 0.2
  ent_coef: 0.0
  residual_scale: 1.0   # N m s around the base; null: the env's full action range, no base
  residual_base: linear_expert   # or 'nominal'
  shaping: {weight: 50.0}   # J per unit of scaled distance to the nominal state; null: none
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.5}
  normalize: {norm_obs: true, norm_reward: true, clip_reward: 10.0, gamma: 0.95}
  env_kwargs: {device: passive}

# PPO from scratch (train.ppo --preset scratch): no expert, no linearisation, no base
# controller. Velocity actions (the next step's start rates and impulse targets, exo_envs
# action_mode 'velocity') of 0.05 rad/s per unit, observations relative to the gait (zero
# there, so an untrained network with zero biases does not push the gait off; no
# VecNormalize of observations, which would move that zero), 32 envs in one native vector
# env (train/vec_env.py). docs/training.md: with absolute, normalised observations PPO survived 2-4
# steps after 400 000; with these, 18 of 20.
scratch:
  env_id: exo_envs/ImpulsiveWalk-v0
  policy: MlpPolicy
  n_envs: 32
  vec_env: native
  n_steps: 64
  batch_size: 512
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.9
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  residual_scale: null
  shaping: null
  policy_kwargs: {net_arch: [128, 128], log_std_init: -3.0}
  normalize: {norm_obs: false, norm_reward: true, clip_reward: 10.0, gamma: 0.95}
  # fall_penalty above any walking policy's cost per step: the zero action's least-norm
  # impulses cost 1509 J per step, so at the env's default 1000 J per unwalked step falling
  # at once is the cheapest policy (seen: PPO learned to fall at step 1)
  env_kwargs: {device: passive, action_mode: velocity, velocity_scale: 0.05, obs_mode: relative, fall_penalty: 5000.0}

# robust (train.ppo --preset robust): the scratch preset trained under domain randomisation:
# each episode's reset noise drawn from U(0, 0.03) (the study's test conditions are 0.01 and
# 0.03) and 0.5 % noise on the joint rates after every single support (an engine's drift; the
# value is a first choice, not fitted to PyBullet's). The checkpoint to ship is chosen on
# validation conditions apart from the test set (docs/training.md).
robust:
  env_id: exo_envs/ImpulsiveWalk-v0
  policy: MlpPolicy
  n_envs: 32
  vec_env: native
  n_steps: 64
  batch_size: 512
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.9
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  residual_scale: null
  shaping: null
  policy_kwargs: {net_arch: [128, 128], log_std_init: -3.0}
  normalize: {norm_obs: false, norm_reward: true, clip_reward: 10.0, gamma: 0.95}
  env_kwargs: {device: passive, action_mode: velocity, velocity_scale: 0.05, obs_mode: relative, fall_penalty: 5000.0,
               reset_noise_max: 0.03, step_noise_scale: 0.005}

# Soliman et al.'s 3-D exoskeleton (exo_envs/ExoWalk3D-v0): residual joint targets of at most
# action_scale = 0.1 rad around the balanced walker (the plan's inverse dynamics through the
# torque servo, step timing by the capture point), which walks 10 s under 5 mrad of target
# noise (docs/results.md, Soliman et al.). Exploration exp(-2.5) x 0.1 rad = 8 mrad; the policy's
# initial mean is ~0 (SB3's small-gain action head), so training starts from the expert.
exo_envs/ExoWalk3D-v0: &exo3d
  policy: MlpPolicy
  n_envs: 2
  vec_env: subproc
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 1.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  target_kl: 0.02
  residual_scale: null
  shaping: null
  policy_kwargs: {net_arch: [128, 128], log_std_init: -2.5}
  normalize: {norm_obs: true, norm_reward: true, clip_reward: 10.0, gamma: 0.99}
  env_kwargs: {action_mode: residual}

# The residual trained under disturbances: 2-10 N s pelvis pushes every ~2 s and 2 mrad of
# target noise (the balanced walker survives 12 N s sideways at its weakest phase).
exo3d-pushes:
  <<: *exo3d
  env_id: exo_envs/ExoWalk3D-v0
  env_kwargs: {action_mode: residual, push_min: 2.0, push_max: 10.0, push_interval: 2.0, target_noise: 0.002}

# From scratch: absolute joint targets over each joint's range (no expert under the policy);
# the torque servo's feedforward still follows the plan's clock.
exo3d-scratch:
  <<: *exo3d
  env_id: exo_envs/ExoWalk3D-v0
  policy_kwargs: {net_arch: [128, 128], log_std_init: -1.0}
  env_kwargs: {action_mode: absolute}

# AssistWalk-v0 (Aoustin 2015): residuals of at most residual_scale N m s around the periodic
# step's optimal impulses (the open-loop expert, which walks 4 steps and falls at step 5), so
# PPO must learn the feedback the replanning expert gets by re-solving. The step is a knife
# edge: 0.012 N m s off the optimal impulses (along one random direction) puts the swing sole
# 0.23 m under the ground at T, so the residual range is 0.1 N m s. On the
# native vector env (32 envs, the compiled step), about 1,000 gait steps/s on 2 cores.
exo_envs/AssistWalk-v0:
  policy: MlpPolicy
  n_envs: 32
  vec_env: native
  n_steps: 64
  batch_size: 512
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.9
  learning_rate: 1.0e-4
  target_kl: 0.02
  clip_range: 0.2
  ent_coef: 0.0
  residual_scale: 0.1
  residual_base: nominal
  shaping: null
  policy_kwargs: {net_arch: [64, 64], log_std_init: -3.0}
  normalize: {norm_obs: true, norm_reward: true, clip_reward: 10.0, gamma: 0.95}
  # fall_penalty 1e5 J per unwalked step: one step's graded violations reach 3e5 J (the open-loop
  # expert's fourth step), more than the default 1000 J x 20 of falling at once, so PPO learnt to
  # fall at the first step (0 steps survived at 5k and 10k, 2 seeds); step_cost_cap 5e4 J: a step
  # costs at most half a fall's per-step charge, so walking on always pays
  env_kwargs: {assisted_joints: knees, criterion: total, fall_penalty: 100000.0, step_cost_cap: 50000.0}

# robust-scratch (train.ppo --preset robust-scratch): PPO from scratch under every randomisation
# the test set names, no model in the observation: the robust preset's noise, PyBullet 0.5 ms's
# identified drift per step (train.offsets; x U(0, 2) per episode) and each episode's payload and
# link masses x (1 + 0.15 u), at velocity_scale 0.1 (the offset agent's: the drift needs the wider
# velocity range).
robust-scratch:
  env_id: exo_envs/ImpulsiveWalk-v0
  policy: MlpPolicy
  n_envs: 32
  vec_env: native
  n_steps: 64
  batch_size: 512
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.9
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  residual_scale: null
  shaping: null
  policy_kwargs: {net_arch: [128, 128], log_std_init: -3.0}
  normalize: {norm_obs: false, norm_reward: true, clip_reward: 10.0, gamma: 0.95}
  env_kwargs: {device: passive, action_mode: velocity, velocity_scale: 0.1, obs_mode: relative, fall_penalty: 5000.0,
               reset_noise_max: 0.03, step_noise_scale: 0.005,
               step_offset: [0.003320502, 0.003151075, 0.002841458, 0.002841458, -0.00722794,
                             0.017465367, 0.017476935, 0.019051822, 0.014523119, -0.047951899],
               step_offset_spread: 1.0, payload_spread: 0.15, link_mass_spread: 0.15}

# BrakeWalk-v0 (issue 42): joint torques at 200 Hz, the paper's brake rule, from scratch. The
# episode is 2000 control steps (10 s); gamma 0.99 looks 100 steps (0.5 s, one gait step) ahead.
# On the native vector env (32 envs, the compiled control step). Episodes start anywhere in the
# gait's step (reset_phase_max 1: reference state initialisation). Pilots from the step's start,
# seed 0: log_std_init -1 walked 0.8-2.1 s of the 10 s at 1-2M steps, -2 stayed at 1.0 s.
exo_envs/BrakeWalk-v0:
  policy: MlpPolicy
  n_envs: 32
  vec_env: native
  n_steps: 128
  batch_size: 1024
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  shaping: null
  policy_kwargs: {net_arch: [256, 256], log_std_init: -1.0}
  normalize: {norm_obs: true, norm_reward: true, clip_reward: 10.0, gamma: 0.99}
  env_kwargs: {reset_phase_max: 1.0}

# BrakeWalk-v0, residual RL: PPO's action is a residual of at most residual_scale N m on each
# torque around the expert's (baselines.brake_expert, which walks the episode on its own); with
# learned brakes it moves each brake's command by 2 per unit around the expert's rule (+-1).
# gamma 0.998 (a horizon of 500 control steps, 2.5 s), learning rate 1e-4 and target_kl 0.02: with
# the scratch entry's 0.99 and 3e-4, seed 0 fell from the expert's 10 s to 2.6 s in 1M steps
# (a fall more than 0.5 s ahead hardly counts at 0.99); with these it walked 10 s at 300k and 600k.
brake-residual:
  env_id: exo_envs/BrakeWalk-v0
  policy: MlpPolicy
  n_envs: 32
  vec_env: native
  n_steps: 128
  batch_size: 1024
  n_epochs: 5
  gamma: 0.998
  gae_lambda: 0.95
  learning_rate: 1.0e-4
  target_kl: 0.02
  clip_range: 0.2
  ent_coef: 0.0
  residual_scale: 30.0
  residual_base: expert
  shaping: null
  policy_kwargs: {net_arch: [256, 256], log_std_init: -1.0}
  normalize: {norm_obs: true, norm_reward: true, clip_reward: 10.0, gamma: 0.99}
  env_kwargs: {reset_phase_max: 1.0}
