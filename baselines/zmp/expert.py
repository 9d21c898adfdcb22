"""ExoWalk3D-v0's expert: it commands the env's walker's references (in residual mode, action
0): the balanced walk by default (:mod:`exo_envs.task.zmp_walk`), the paper's open-loop tracking
of the ZMP + IK plan with ``servo="position", step_timing_gain=0``."""

from __future__ import annotations


class ZMPTracker:
    """SB3-style policy ``predict(obs, deterministic=True) -> (action, None)``."""

    def __init__(self, env):
        self.env = env.unwrapped

    def predict(self, observation=None, state=None, episode_start=None, deterministic=True):
        return self.env.nominal_action(), None
