"""The ZMP + IK tracker as ExoWalk3D-v0's expert: it commands the plan's joint references
(in residual mode, action 0)."""

from __future__ import annotations


class ZMPTracker:
    """SB3-style policy ``predict(obs, deterministic=True) -> (action, None)``."""

    def __init__(self, env):
        self.env = env.unwrapped

    def predict(self, observation=None, state=None, episode_start=None, deterministic=True):
        return self.env.nominal_action(), None
