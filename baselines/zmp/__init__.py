"""Soliman et al.'s trajectory baseline: the analytic ZMP gait generator and the task-prioritised
IK (in :mod:`exo_envs.gait`, the 3-D env's nominal motion), their tracking in PyBullet
(:mod:`.walk`), Figs. 4-8 (:mod:`.plots`) and the env's expert (:mod:`.expert`).
``python -m baselines.zmp --help``."""
