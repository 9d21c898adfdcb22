"""BrakeWalk-v0 as a native vector env: N envs stepped by one compiled, parallel kernel
(:class:`exo_envs.task.brake_batch.BrakeBatch`).

``gymnasium.make_vec("exo_envs/BrakeWalk-v0", num_envs=N, vectorization_mode="vector_entry_point",
**kwargs)`` takes every kwarg of :class:`exo_envs.envs.brake_walk_v0.BrakeWalkEnv`. The single
env steps through the same kernel, so the vector env equals N single envs bit for bit
(``tests/envs/test_brake_walk.py``). Resets, infos and autoreset:
:mod:`exo_envs.envs.batched_vector`.
"""

from __future__ import annotations

from gymnasium.vector import AutoresetMode

from exo_envs.task.brake_batch import BrakeBatch

from .batched_vector import BatchedVectorEnv
from .brake_walk_v0 import BrakeWalkEnv, observations, run_rows


class BrakeWalkVectorEnv(BatchedVectorEnv):
    """See the module docstring."""

    def __init__(self, num_envs: int = 1, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, **kwargs):
        super().__init__(BrakeWalkEnv, num_envs, autoreset_mode, kwargs)
        self.batch = BrakeBatch(self.envs[0].batch.P, self.num_envs)

    def _load(self, i: int) -> None:
        one, b = self.envs[i].batch, self.batch
        b.S[i], b.ENV[i], b.MODE[i], b.SIGMA[i], b.CMD[i] = one.S[0], one.ENV[0], one.MODE[0], one.SIGMA[0], one.CMD[0]
        b.W[i] = one.W[0]

    def _run(self, rows, actions):
        sel = slice(None) if len(rows) == self.num_envs else rows
        reward, terminated, values = run_rows(self.batch, sel, actions, self.k[sel] + 1, self.envs[0])
        self.k[sel] += 1
        return reward, terminated, values

    def _observations(self, sel):
        return observations(self.batch, sel)
