"""The analytic expert in ImpulsiveWalk-v0 against the reference solver, per engine.

    python benchmarks/expert_in_env.py [--time-steps 5e-4 1e-4 2.5e-5] [--steps 20]
                                       [--devices passive none] [--noise-seeds 10]

For each device, on the exact engine and on PyBullet at each ``--time-steps``: the expert
walks ``--steps`` steps from the nominal state; printed: steps walked, mean W and mean
-reward per walked step, the gap of W to the solver's W at the same L, T (mean, and the
largest of any single step), the admissible-step rate and the penalty terms that fired.
Then, on the exact engine with ``reset_noise_scale=0.01``, in how many of
``--noise-seeds`` seeds the expert completes all the steps. The economy of the
exoskeleton is printed for every engine on which both devices walked every step.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

from baselines.ballistic.solver import solve_gait
from baselines.expert import BallisticExpert
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.rollout import rollout


def walk(device: str, engine: str, time_step: float, steps: int, noise: float = 0.0, seed: int = 0) -> dict:
    env = gym.make(ID, device=device, engine=engine, time_step=time_step, max_steps=steps, reset_noise_scale=noise)
    (episode,) = rollout(env, BallisticExpert(env), seed=seed)
    walked = [(r, info) for r, info in zip(episode.rewards, episode.infos) if info["event"] == "touchdown"]
    W, reward = [info["W"] for _, info in walked], [r for r, _ in walked]
    admissible = [info["admissible"] for info in episode.infos]
    fired = {k for info in episode.infos for k, v in info["penalties"].items() if v > 0}
    env.close()
    return {
        "walked": len(W),
        "W": float(np.mean(W)) if W else np.nan,
        "W_steps": np.array(W),
        "cost": -float(np.mean(reward)) if reward else np.nan,
        "admissible": float(np.mean(admissible)),
        "fired": sorted(fired),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--time-steps", type=float, nargs="*", default=[5e-4, 1e-4, 2.5e-5])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--devices", nargs="*", default=["passive", "none"])
    ap.add_argument("--noise-seeds", type=int, default=10)
    args = ap.parse_args()
    W_env = {}
    runs = [("exact", 5e-4)] + [("pybullet", dt) for dt in args.time_steps]
    for device in args.devices:
        W_solver = solve_gait(0.5, 0.5, device).W
        print(f"{device}: solver W = {W_solver:.2f} J per step (L = 0.5 m, T = 0.5 s)", flush=True)
        for engine, dt in runs:
            name = "exact" if engine == "exact" else f"pybullet {dt * 1e3:.3f} ms"
            t0 = time.perf_counter()
            r = walk(device, engine, dt, args.steps)
            W_env[device, name] = r["W"] if r["walked"] == args.steps else np.nan
            worst = 100 * np.abs(r["W_steps"] / W_solver - 1).max() if r["walked"] else np.nan
            print(
                f"  {name:19s}: walked {r['walked']:2d}/{args.steps}, W {r['W']:7.2f} J "
                f"({100 * (r['W'] / W_solver - 1):+7.3f} % vs solver, worst step {worst:7.3f} %), "
                f"-reward {r['cost']:8.1f} J, admissible {100 * r['admissible']:3.0f} %, "
                f"penalties {', '.join(r['fired']) or '-'}, {time.perf_counter() - t0:5.1f} s",
                flush=True,
            )
        if args.noise_seeds:
            done = sum(
                walk(device, "exact", 5e-4, args.steps, 0.01, seed)["walked"] == args.steps
                for seed in range(args.noise_seeds)
            )
            print(
                f"  exact, reset_noise_scale 0.01: all {args.steps} steps in {done}/{args.noise_seeds} seeds",
                flush=True,
            )
    for _, name in sorted({k for k in W_env if k[0] == "passive"}):
        if not np.isnan(W_env.get(("none", name), np.nan)) and not np.isnan(W_env.get(("passive", name), np.nan)):
            print(
                f"economy of the passive exoskeleton in the env, {name}: "
                f"{100 * (1 - W_env['passive', name] / W_env['none', name]):.2f} %"
            )


if __name__ == "__main__":
    main()
