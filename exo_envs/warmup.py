"""Compile the exact engine's kernels once, into numba's on-disk cache (``__pycache__`` beside
the sources), so that later processes start in seconds:

    python -m exo_envs.warmup

``make venv`` runs it after installing. A cold cache costs about 30 s of compilation at the
first step of an env (2 cores); every later process loads the cache. Numba keys a cached
function on its own file: after editing a kernel that another file's kernel calls, clear the
cache (``find . -name '*.nb[ic]' -delete``).
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np


def main() -> None:
    import exo_envs

    t0 = time.perf_counter()
    gym.register_envs(exo_envs)
    for kwargs in (dict(device="passive"), dict(device="passive", action_mode="velocity")):
        env = gym.make(exo_envs.IMPULSIVE_WALK, **kwargs)  # the single env: the kernel of one
        env.reset(seed=0)
        env.step(np.zeros(env.action_space.shape))
        vec = gym.make_vec(exo_envs.IMPULSIVE_WALK, num_envs=2, vectorization_mode="vector_entry_point", **kwargs)
        vec.reset(seed=0)
        vec.step(np.zeros(vec.action_space.shape))  # the parallel batch
    for env_id in (exo_envs.ASSIST_WALK, exo_envs.BRAKE_WALK):
        for num_envs in (1, 2):  # the kernel of one and its parallel batch
            vec = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
            vec.reset(seed=0)
            vec.step(np.zeros(vec.action_space.shape))
    print(f"exo_envs: compiled kernels ready ({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
