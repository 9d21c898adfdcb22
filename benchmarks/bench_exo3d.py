"""Soliman et al.'s timings: the ZMP generator + prioritised IK per control tick, and ExoWalk3D-v0's
env steps per second beside MuJoCo's Walker2d-v5 and Humanoid-v5 (``pip install -e
'.[bench]'``), measured in the same run.

    python benchmarks/bench_exo3d.py [--seconds 5]

Printed: ms per IK tick (one 10 ms sampling period of the paper's method: the generator's
references and one two-level IK step), the env's steps/s and simulated s/s with its expert,
and each MuJoCo env's with random actions, as ratios to ExoWalk3D-v0.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
from bench_env import rate

from exo_envs import EXO_WALK_3D
from exo_envs.gait.zmp_plan import plan_walk, table_i_model


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=5.0)
    args = ap.parse_args()
    ik, gait = table_i_model()
    t0 = time.perf_counter()
    plan = plan_walk(gait, ik, 5.0)
    per_tick = (time.perf_counter() - t0) / (len(plan.t) - 1)
    print(
        f"generator + prioritised IK: {1e3 * per_tick:.2f} ms per 10 ms tick ({len(plan.t) - 1} ticks, "
        f"the starting posture included): x{0.01 / per_tick:.1f} real time"
    )
    env = gym.make(EXO_WALK_3D)
    env.reset(seed=0)

    def expert_step():
        _, _, term, trunc, _ = env.step(env.unwrapped.nominal_action())
        if term or trunc:
            env.reset(seed=0)
        return 1, 0.01

    ours = rate(expert_step, args.seconds)
    rows = [("ExoWalk3D-v0 (PyBullet 1 kHz, expert)", ours)]
    for other in ("Walker2d-v5", "Humanoid-v5"):
        try:
            mj = gym.make(other)
        except Exception as exc:  # MuJoCo is optional
            print(f"{other} not measured ({type(exc).__name__}: {exc}); pip install -e '.[bench]'")
            continue
        mj.reset(seed=0)

        def mj_step(mj=mj):
            _, _, term, trunc, _ = mj.step(mj.action_space.sample())
            if term or trunc:
                mj.reset()
            return 1, mj.unwrapped.dt

        rows.append((f"{other} (MuJoCo, random actions)", rate(mj_step, args.seconds)))
    for name, (steps, sim) in rows:
        print(f"  {name:40s} {steps:8.0f} env steps/s  {sim:7.2f} simulated s/s  x{steps / ours[0]:5.1f}")


if __name__ == "__main__":
    main()
