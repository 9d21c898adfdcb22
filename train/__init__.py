"""Training and evaluation on top of the envs (the ``train`` extra: torch, stable-baselines3)."""

from exo_envs.optional import check_installed

check_installed("torch", "stable_baselines3")
