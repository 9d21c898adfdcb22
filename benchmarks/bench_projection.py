"""``project_impulses``' small QP: the Goldfarb-Idnani solver (``quadprog``) against its plain
twin, scipy's SLSQP, on the QPs of ImpulsiveWalk-v0's own states, in one run.

    python benchmarks/bench_projection.py [--steps 300]

Per device and action mode: a walk under random actions (N(0, s) per unit, s = 0.2 with
the exoskeleton, 0.05 alone, episodes reset on a fall) records each double support's QP;
both solvers then solve every recorded QP. Printed: QPs per second of each and their ratio,
how many each found feasible, and the largest difference of the impulses where both did.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import exo_envs.task.ballistic_step as ballistic_step
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.model.linear_equations import nearest_feasible, nearest_feasible_slsqp


def recorded_qps(device: str, action_mode: str, steps: int) -> list[tuple]:
    """The (A, t, margins) of every projection on a random walk (the env's own solver)."""
    qps, solve = [], ballistic_step.nearest_feasible

    def record(A, t, margins, margin=0.0):
        qps.append((np.array(A), np.array(t), margins))
        return solve(A, t, margins, margin)

    ballistic_step.nearest_feasible = record
    try:
        env = gym.make(ID, device=device, action_mode=action_mode, project_impulses=True)
        rng, scale = np.random.default_rng(0), 0.2 if device == "passive" else 0.05
        env.reset(seed=0)
        for _ in range(steps):
            a = np.clip(scale * rng.standard_normal(env.action_space.shape), -1, 1).astype(np.float32)
            if any(env.step(a)[2:4]):
                env.reset()
    finally:
        ballistic_step.nearest_feasible = solve
    return qps


def timed(solver, qps) -> tuple[float, list]:
    t0 = time.perf_counter()
    out = [solver(A, t, m) for A, t, m in qps]
    return len(qps) / (time.perf_counter() - t0), out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=300, help="env steps per device and action mode")
    args = p.parse_args()
    print(
        f"{'device':8s} {'actions':9s} {'QPs':>4s} {'quadprog/s':>10s} {'SLSQP/s':>8s} {'ratio':>6s} "
        f"{'feasible (quadprog, SLSQP)':>27s} {'max |dp|':>9s}"
    )
    for device in ("passive", "none"):
        for mode in ("impulses", "velocity"):
            qps = recorded_qps(device, mode, args.steps)
            fast, out_fast = timed(nearest_feasible, qps)
            slow, out_slow = timed(nearest_feasible_slsqp, qps)
            both = [(a[0], b[0]) for a, b in zip(out_fast, out_slow) if a[1] and b[1]]
            dp = max((np.abs(a - b).max() for a, b in both), default=0.0)
            feasible = f"{sum(o[1] for o in out_fast)}, {sum(o[1] for o in out_slow)}"
            rates = f"{fast:10.0f} {slow:8.0f} {fast / slow:6.1f}"
            print(f"{device:8s} {mode:9s} {len(qps):4d} {rates} {feasible:>27s} {dp:9.1e}")


if __name__ == "__main__":
    main()
