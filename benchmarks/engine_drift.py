"""PyBullet's drift as a per-step offset, and what that offset alone does on the exact engine.

    python benchmarks/engine_drift.py [--time-step 5e-4] [--run policies/impulsive-walk-passive-robust]

1. Along the expert's walk (ImpulsiveWalk-v0, passive, L = 0.5 m, T = 0.5 s), each single
   support is simulated by both engines from the same start: printed, the mean and sd over
   the steps of PyBullet's end state minus the exact engine's, link angles q1..q5 (mrad) and
   their rates (rad/s).
2. That mean offset is added to the exact engine's state after every single support (the
   env's ``drift``; ``step_bias_angle`` and ``step_bias_rate`` randomise it per episode), and
   the expert and the PPO run walk 20 steps: steps survived and W per walked step, beside
   the same on PyBullet itself.
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

import gymnasium as gym
import numpy as np

import exo_envs  # noqa: F401  (registers the envs)
from baselines.expert import BallisticExpert
from train.offsets import engine_offsets
from train.policies import RunPolicy

STEPS = 20


def walk(env, act, drift=None) -> tuple[int, float]:
    """(steps survived, mean W per walked step) of ``act(obs)`` from the nominal start."""
    obs, _ = env.reset(seed=0)
    if drift is not None:
        env.unwrapped.drift = drift
    W = []
    for _ in range(STEPS):
        obs, _, terminated, truncated, info = env.step(act(obs))
        if terminated:
            break
        W.append(info["W"])
        if truncated:
            break
    return len(W), float(np.mean(W)) if W else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--time-step", type=float, default=5e-4)
    ap.add_argument("--run", type=Path, default=Path("policies/impulsive-walk-passive-robust"))
    args = ap.parse_args()
    dq, dv = engine_offsets({"device": "passive"}, {"engine": "pybullet", "time_step": args.time_step}, STEPS)
    print(f"PyBullet at {1e3 * args.time_step:g} ms against the exact engine, per single support ({len(dq)} steps):")
    print(f"  q1..q5 {np.array2string(1e3 * dq.mean(0), precision=2)} mrad (sd {1e3 * dq.std(0).max():.2g})")
    print(f"  rates  {np.array2string(dv.mean(0), precision=4)} rad/s (sd {dv.std(0).max():.2g})")
    drift = np.r_[dq.mean(0), dv.mean(0)]  # the per-step drift row: angles, then rates
    engines = {"exact + drift": ({}, drift), "PyBullet": ({"engine": "pybullet", "time_step": args.time_step}, None)}
    for name, run in (("expert", None), (args.run.name, RunPolicy(args.run))):
        row = []
        for kwargs, d in engines.values():
            if run is None:
                e = gym.make(exo_envs.IMPULSIVE_WALK, device="passive", **kwargs)
                act = functools.partial(lambda o, p: p.predict(o)[0], p=BallisticExpert(e))
            else:
                e = run.wrap(gym.make(run.config["env_id"], **run.task_kwargs, **kwargs))
                act = functools.partial(lambda o, r: r.predict(o)[0], r=run)
            n, W = walk(e, act, d)
            e.close()
            row.append(f"{n:2d} steps, {W:6.1f} J")
        print(f"{name:32s} " + " | ".join(f"{k}: {v}" for k, v in zip(engines, row)))


if __name__ == "__main__":
    main()
