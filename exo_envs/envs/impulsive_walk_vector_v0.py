"""ImpulsiveWalk-v0 as a native vector env: N envs stepped by one compiled, parallel kernel
(:class:`exo_envs.task.batch.GaitStepBatch`: double support, checks, single support, the
engine's noise and drift, reward terms; each env its own model under model randomisation).

``gymnasium.make_vec("exo_envs/ImpulsiveWalk-v0", num_envs=N, vectorization_mode="vector_entry_point",
**kwargs)`` takes every kwarg of :class:`exo_envs.envs.impulsive_walk_v0.ImpulsiveWalkEnv`
(``engine`` must be ``"exact"``, ``project_impulses`` off). The single env steps through the
same kernel, so the vector env equals N single envs bit for bit (``tests/envs``). Resets,
infos and autoreset: :mod:`exo_envs.envs.batched_vector`.
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode

from exo_envs.task.batch import GaitStepBatch, Out

from .batched_vector import BatchedVectorEnv
from .impulsive_walk_config import observations
from .impulsive_walk_randomize import drifts, step_normals
from .impulsive_walk_v0 import ImpulsiveWalkEnv


class ImpulsiveWalkVectorEnv(BatchedVectorEnv):
    """See the module docstring."""

    def __init__(self, num_envs: int = 1, autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP, **kwargs):
        if kwargs.get("project_impulses"):
            raise ValueError("the vector env does not batch project_impulses (a QP per env); use 'sync'")
        super().__init__(ImpulsiveWalkEnv, num_envs, autoreset_mode, kwargs)
        n, first = self.num_envs, self.envs[0]
        self.batch = GaitStepBatch(first.gait_step, first.engine, first.config, n)
        # the state of the N envs (each row as ImpulsiveWalkEnv's attributes of the same name)
        self.x, self.xdot = np.zeros((n, 7)), np.zeros((n, 7))
        self.last_duration, self.stance_leg = np.zeros(n), np.ones(n, int)
        self.drift = np.zeros((n, 10)) if drifts(self.config) else None
        self.reference = np.zeros((n, 12))
        self.model_observation = np.zeros((n, len(first.model_observation) if first.config.observe_model else 0))

    def _load(self, i: int) -> None:
        env = self.envs[i]
        self.x[i], self.xdot[i], self.stance_leg[i] = env.x, env.xdot, 1
        self.last_duration[i] = env.last_duration
        if self.drift is not None:
            self.drift[i] = env.drift
        self.reference[i] = env.gait_step.nominal.observed
        if self.model_observation.shape[1]:
            self.model_observation[i] = env.model_observation
        if env.randomised_model:
            self.batch.set_model(i, env.gait_step, env.engine)

    def _run(self, rows, actions):
        everyone = len(rows) == self.num_envs
        sel = slice(None) if everyone else rows
        Z = step_normals(self.config, [self.envs[i].np_random for i in rows])  # each env's own, as one env's
        drift = None if self.drift is None else self.drift[sel]
        out = self.batch.run(
            self.x[sel], self.xdot[sel], actions, Z, drift, self.k[sel] + 1, self.envs[0].reward_weights,
            rows=None if everyone else rows,
        )  # fmt: skip
        self.x[sel], self.xdot[sel] = out.x, out.xdot
        self.last_duration[sel] = out.out[:, Out.DURATION]
        self.k[sel] += 1
        self.stance_leg[sel] = 3 - self.stance_leg[sel]
        return out.reward, out.terminated, {**out.arrays(), "stance_leg": self.stance_leg[sel].copy()}

    def _observations(self, sel):
        first = self.envs[0]
        return observations(
            self.config,
            self.x[sel],
            self.xdot[sel],
            self.k[sel],
            self.last_duration[sel],
            self.reference[sel],
            self.model_observation[sel],
            first.obs_low,
            first.obs_high,
        )
