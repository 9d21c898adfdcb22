"""Throughput of BrakeWalk-v0 (the compiled, batched control step), in one run.

    python -m benchmarks.bench_brake [--seconds 3] [--num-envs 1 32 128]

Printed, as control steps per second:

- the single env (``gymnasium.make``) on one numba thread, under random torques of sd 0.1 (the
  biped falls within about a second, so resets are included), and under the expert
  (:class:`baselines.brake_expert.BrakeExpert`, whose Python solve dominates); the same on
  ``engine="pybullet"`` and on the plain twin of the control step
  (:class:`exo_envs.task.brake_reference.ReferenceBrakeBatch`), as ratios to the exact engine;
- the native vector env (``make_vec(..., vectorization_mode="vector_entry_point")``) with 1, 32
  and 128 envs on every core, random torques likewise.

PPO's throughput beside SB3's ceiling: ``python -m benchmarks.bench_ppo --preset exo_envs/BrakeWalk-v0``.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numba
import numpy as np

from baselines.brake_expert import BrakeExpert
from exo_envs import BRAKE_WALK
from exo_envs.task.brake_reference import ReferenceBrakeBatch


def single_rate(seconds: float, expert: bool, engine: str = "exact", reference: bool = False) -> float:
    """The single env's control steps/s on one numba thread (``reference``: its batch the plain twin)."""
    numba.set_num_threads(1)
    env = gym.make(BRAKE_WALK, engine=engine)
    if reference:
        u = env.unwrapped
        u.batch = ReferenceBrakeBatch(u.model, u.batch.P, 1)
    policy = BrakeExpert(env) if expert else None
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    env.step(np.zeros(5))  # compiled, warm
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        a = policy.predict(obs)[0] if expert else rng.normal(0, 0.1, 5)
        obs, _, term, trunc, _ = env.step(a)
        n += 1
        if term or trunc:
            obs, _ = env.reset()
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return n / (time.perf_counter() - t0)


def vector_rate(num_envs: int, seconds: float) -> float:
    """The native vector env's control steps/s (all envs) on every core."""
    vec = gym.make_vec(BRAKE_WALK, num_envs=num_envs, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(0)
    vec.reset(seed=0)
    vec.step(np.zeros((num_envs, 5)))
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        vec.step(rng.normal(0, 0.1, (num_envs, 5)))
        n += num_envs
    return n / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="wall time per measurement")
    ap.add_argument("--num-envs", type=int, nargs="*", default=[1, 32, 128])
    args = ap.parse_args()
    print(f"BrakeWalk-v0, control steps/s ({numba.config.NUMBA_NUM_THREADS} numba threads)")
    for label, expert in (("random torques", False), ("the expert", True)):
        exact = single_rate(args.seconds, expert)
        bullet = single_rate(args.seconds, expert, "pybullet")
        plain = single_rate(args.seconds, expert, reference=True)
        print(f"  single env, one thread, {label + ':':16s} {exact:8.0f}   PyBullet {bullet:6.0f} "
              f"({bullet / exact:.2f}x)   plain twin {plain:6.0f} ({plain / exact:.3f}x)", flush=True)  # fmt: skip
    for n in args.num_envs:
        print(f"  vector env x{n:<4d} random torques:       {vector_rate(n, args.seconds):8.0f}", flush=True)


if __name__ == "__main__":
    main()
