# PPO hyper-parameters keyed by env id (RL Zoo convention); override any with --hyperparams k=v.
exo_envs/ImpulsiveWalk-v0:
  policy: MlpPolicy
  n_envs: 2
  vec_env: dummy        # 'subproc' runs the envs in processes (one per core)
  n_steps: 128          # gait steps per env per rollout (an episode is at most 20)
  batch_size: 64
  n_epochs: 10
  gamma: 0.95           # about a 20-step horizon, the episode length
  gae_lambda: 0.9
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  normalize: {norm_obs: true, norm_reward: true, clip_reward: 10.0, gamma: 0.95}
  env_kwargs: {device: passive}
