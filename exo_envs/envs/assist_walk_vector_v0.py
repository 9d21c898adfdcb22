"""AssistWalk-v0 as a native vector env: N envs stepped by one compiled, parallel kernel
(:class:`exo_envs.task.assist_batch.AssistStepBatch`: double support, checks, single support,
reward terms).

``gymnasium.make_vec("exo_envs/AssistWalk-v0", num_envs=N, vectorization_mode="vector_entry_point",
**kwargs)`` takes every kwarg of :class:`exo_envs.envs.assist_walk_v0.AssistWalkEnv`
(``engine`` must be ``"exact"``). The single env steps through the same kernel, so the vector
env equals N single envs bit for bit (``tests/envs/test_assist_walk.py``). Resets, infos and
autoreset: :mod:`exo_envs.envs.batched_vector`.
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode

from exo_envs.task.assist_batch import AssistStepBatch

from .assist_walk_v0 import AssistWalkEnv, observations
from .batched_vector import BatchedVectorEnv


class AssistWalkVectorEnv(BatchedVectorEnv):
    """See the module docstring."""

    def __init__(self, num_envs: int = 1, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, **kwargs):
        super().__init__(AssistWalkEnv, num_envs, autoreset_mode, kwargs)
        n, first = self.num_envs, self.envs[0]
        self.batch = AssistStepBatch(first.gait_step, first.engine, n)
        self.x, self.xdot = np.zeros((n, 15)), np.zeros((n, 15))  # as AssistWalkEnv's attributes

    def _load(self, i: int) -> None:
        self.x[i], self.xdot[i] = self.envs[i].x, self.envs[i].xdot

    def _run(self, rows, actions):
        sel = slice(None) if len(rows) == self.num_envs else rows
        out = self.batch.run(self.x[sel], self.xdot[sel], actions, self.k[sel] + 1, self.envs[0].reward_weights)
        self.x[sel], self.xdot[sel] = out.x, out.xdot
        self.k[sel] += 1
        return out.reward, out.terminated, out.arrays()

    def _observations(self, sel):
        first = self.envs[0]
        return observations(
            self.x[sel], self.xdot[sel], self.k[sel], self.config.max_steps, first.obs_low, first.obs_high
        )
