"""An engine's systematic drift, identified on the exact engine (system identification for
domain randomisation).

``engine_offsets`` simulates each single support of the expert's walk with the exact engine
and another one (PyBullet at some time step) from the same start. Their mean offset, as
ImpulsiveWalk-v0's ``step_offset`` times U(1 - s, 1 + s) per episode, is the drift a policy
is trained under (``train.ppo`` and ``train.imitate``, ``--offset-engine``).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from .common import ENV_ID
from .policies import domain_randomisation


def engine_offsets(env_kwargs: dict, engine_kwargs: dict, steps: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """Per step (steps, 5) each: the offset of another engine's end of a single support from
    the exact engine's (link angles q1..q5 in rad, their rates in rad/s), from the same starts
    along the expert's walk (``engine_kwargs``, e.g. ``{"engine": "pybullet", "time_step":
    5e-4}``)."""
    from baselines.expert import BallisticExpert

    plain = {k: v for k, v in env_kwargs.items() if k not in domain_randomisation(ENV_ID)} | {"max_steps": steps}
    exact, other = gym.make(ENV_ID, **plain).unwrapped, gym.make(ENV_ID, **plain, **engine_kwargs).unwrapped
    expert = BallisticExpert(exact)
    obs, _ = exact.reset(seed=0)
    dq, dv = [], []
    for _ in range(steps):
        ds, x, xdot, _ = exact.begin_step(expert.predict(obs)[0])
        ours = exact.engine.single_support(x, xdot, exact.stance_leg)
        theirs = other.engine.single_support(x, xdot, exact.stance_leg)
        dq.append(theirs.x[:5] - ours.x[:5]), dv.append(theirs.xdot[:5] - ours.xdot[:5])
        obs, _, terminated, _, _ = exact.end_step(ds, ours, False)
        if terminated:
            break
    exact.close(), other.close()
    return np.array(dq), np.array(dv)


def offset_kwargs(env_kwargs: dict, engine_kwargs: dict, spread: float) -> dict:
    """The env kwargs that add ``engine_kwargs``' mean :func:`engine_offsets` after every
    single support, times U(1 - ``spread``, 1 + ``spread``) per episode."""
    dq, dv = engine_offsets(env_kwargs, engine_kwargs)
    offset = np.concatenate([dq.mean(axis=0), dv.mean(axis=0)])
    return {"step_offset": [round(float(v), 9) for v in offset], "step_offset_spread": float(spread)}
