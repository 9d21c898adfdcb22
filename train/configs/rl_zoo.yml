# The RL Zoo (rl_zoo3) form of train/configs/ppo.yaml's `scratch` preset: PPO from scratch on
# ImpulsiveWalk-v0 (velocity actions, relative observations). RL Zoo's file format keys entries
# by env id and evaluates `policy_kwargs` and `normalize` strings as Python; RL Zoo sets the
# normalisation's gamma from `gamma`. tests/train/test_rl_zoo.py checks that every value here
# equals the preset's, so the two cannot drift apart.
#
#   python -m rl_zoo3.train --algo ppo --env exo_envs/ImpulsiveWalk-v0 --gym-packages exo_envs \
#       -conf train/configs/rl_zoo.yml --seed 0 --device cpu -f logs --eval-freq 100000 \
#       --eval-env-kwargs "action_mode:'velocity'" velocity_scale:0.05 "obs_mode:'relative'" fall_penalty:5000.0
#
# (rl_zoo3 2.9.2 gives the file's env_kwargs to the training envs only: its evaluation env
# takes --eval-env-kwargs, or the command line's --env-kwargs; without either it evaluates on
# the default env, whose observations do not fit the policy, and stops at the first evaluation.)
#   python -m rl_zoo3.enjoy --algo ppo --env exo_envs/ImpulsiveWalk-v0 --gym-packages exo_envs \
#       -f logs --exp-id 1 --no-render --deterministic -n 200
exo_envs/ImpulsiveWalk-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 32
  n_steps: 64
  batch_size: 512
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.9
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-3.0)"
  normalize: "dict(norm_obs=False, norm_reward=True, clip_reward=10.0)"
  env_kwargs: {device: passive, action_mode: velocity, velocity_scale: 0.05, obs_mode: relative, fall_penalty: 5000.0}

# BrakeWalk-v0 (torques at 200 Hz, the paper's brake rule): train/configs/ppo.yaml's entry of the
# same id. RL Zoo steps its own vector env (gymnasium's), not the native one train.ppo uses.
#   python -m rl_zoo3.train --algo ppo --env exo_envs/BrakeWalk-v0 --gym-packages exo_envs \
#       -conf train/configs/rl_zoo.yml --seed 0 --device cpu -f logs --eval-freq 100000
exo_envs/BrakeWalk-v0:
  n_timesteps: 4000000
  policy: MlpPolicy
  n_envs: 32
  n_steps: 128
  batch_size: 1024
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-1.0)"
  normalize: "dict(norm_obs=True, norm_reward=True, clip_reward=10.0)"
  env_kwargs: {reset_phase_max: 1.0}
