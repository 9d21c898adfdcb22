"""AssistWalk-v0's expert on PyBullet, step by step against the exact engine: each single
support of the walk simulated by both engines from the same start (the state after the
expert's double support).

    python benchmarks/assist_engine_gap.py [--time-steps 5e-4 1e-4] [--assist knees] [--steps 20]

Printed per gait step: PyBullet's end state minus the exact engine's, the largest link-angle gap
(deg) and rate gap (rad/s), the loops' residual at PyBullet's end, the swing sole's height at T
on each engine, whether the expert's replanned BVP converged, the step's W = W^b + W^ad and the
event; then the walk's steps survived. Aoustin & Formalskii 2017's counterpart: ``benchmarks/engine_drift.py``.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import exo_envs
from baselines.assist.expert import AssistExpert
from exo_envs.model.assist import relabel_legs
from exo_envs.model.assist.parameters import Y_HIP
from exo_envs.sim.assist import AssistEngine


def walk(time_step: float, assist: str, steps: int) -> int:
    env = gym.make(exo_envs.ASSIST_WALK, engine="pybullet", time_step=time_step, assisted_joints=assist,
                   criterion="total", max_steps=steps)  # fmt: skip
    u = env.unwrapped
    step = u.gait_step
    exact = AssistEngine(step.tree, step.step_period)
    expert = AssistExpert(env)
    obs, _ = env.reset(seed=0)
    print(f"PyBullet at {time_step * 1e3:.2f} ms, {assist} assisted, (19)")
    print("  step | angles gap (deg) | rates gap (rad/s) | loops (m) | swing sole at T (mm): PyBullet / exact "
          "| replan converged | W (J) | event")  # fmt: skip
    for k in range(steps):
        action = expert.predict(obs)[0]
        problem, _ = step.double_support(u.x, u.xdot, *step.impulses_from_action(action))
        start = relabel_legs(u.x)
        start[Y_HIP] -= step.tree.point(start, "stance_sole")[1]  # placed on the ground, as PyBullet's world does
        ref = exact.single_support(start, relabel_legs(problem.xdot_after))
        obs, _, terminated, truncated, info = env.step(action)
        angles = np.rad2deg(np.abs(u.x[:13] - ref.x[:13]).max())
        rates = np.abs(u.xdot[:13] - ref.xdot[:13]).max()
        loops = np.abs(step.tree.loop_residuals(u.x[None])).max()
        soles = [1e3 * step.tree.point(x[None], "swing_sole")[0, 1] for x in (u.x, ref.x)]
        print(f"  {k + 1:4d} | {angles:16.3f} | {rates:17.3f} | {loops:9.1e} | {soles[0]:8.2f} / {soles[1]:8.2f} "
              f"| {str(expert.last_replan[0]):16s} | {info['W']:6.2f} | {info['event']}", flush=True)  # fmt: skip
        if terminated or truncated:
            break
    env.close()
    return k + 1 - int(terminated)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--time-steps", type=float, nargs="+", default=[5e-4, 1e-4])
    ap.add_argument("--assist", default="knees")
    ap.add_argument("--steps", type=int, default=20)
    args = ap.parse_args(argv)
    for dt in args.time_steps:
        print(f"  walked {walk(dt, args.assist, args.steps)} of {args.steps} steps\n", flush=True)


if __name__ == "__main__":
    main()
