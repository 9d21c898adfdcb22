"""The callbacks train.ppo adds to SB3's: the deterministic policy's learning curve
(:class:`GreedyCurve`) and a critic trained alone first (:class:`CriticWarmup`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from .metrics import run_episodes, summary


class GreedyCurve(BaseCallback):
    """Every ``eval_freq`` env steps, the deterministic policy's mean W per walked step, steps
    survived and admissible rate over ``eval_episodes`` episodes of ``make_env()``, into
    ``csv`` and TensorBoard (the learning curve; the training steps' W would include the
    exploration noise). ``normalize_obs``: the training VecNormalize's."""

    def __init__(self, make_env, normalize_obs, csv: Path, eval_freq: int, eval_episodes: int, seed: int):
        super().__init__()
        self.make_env, self.normalize_obs, self.csv = make_env, normalize_obs, csv
        self.eval_freq, self.eval_episodes, self.seed = eval_freq, eval_episodes, seed

    def _on_training_start(self):
        self.env = self.make_env()
        self.rows, self.next = [], self.eval_freq

    def predict(self, obs, deterministic=True):
        return self.model.predict(self.normalize_obs(obs), deterministic=True)

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.next:
            self.next += self.eval_freq
            s = summary(run_episodes(self.env, self, self.eval_episodes, self.seed, "eval", verbose=False))
            self.rows.append((self.num_timesteps, s["W"], s["survived"], s["admissible"]))
            for key in ("W", "survived", "admissible"):  # also in TensorBoard, beside SB3's own
                self.logger.record(f"greedy/{key}", s[key])
            header = "timesteps,mean_W_per_walked_step_J,steps_survived,admissible_rate"
            np.savetxt(self.csv, np.array(self.rows), delimiter=",", comments="", header=header)
        return True


class CriticWarmup(BaseCallback):
    """For the first ``steps`` env steps only the value function learns: the actor (its
    network, action head and log std) is frozen. A policy started from another run's weights
    (``--init``: imitation learns no critic) is then not moved by advantages that a random
    critic makes up."""

    def __init__(self, steps: int):
        super().__init__()
        self.steps = int(steps)

    def _actor(self):
        p = self.model.policy
        return [*p.mlp_extractor.policy_net.parameters(), *p.action_net.parameters(), p.log_std]

    def _on_training_start(self):
        for param in self._actor():
            param.requires_grad_(self.num_timesteps >= self.steps)

    def _on_rollout_start(self):
        if self.num_timesteps >= self.steps:
            for param in self._actor():
                param.requires_grad_(True)

    def _on_step(self) -> bool:
        return True
