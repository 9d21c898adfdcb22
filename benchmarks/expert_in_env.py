"""The analytic expert in ImpulsiveWalk-v0 against the reference solver, per physics time step.

    python benchmarks/expert_in_env.py [--time-steps 5e-4 1e-4 2.5e-5] [--steps 20]
                                       [--devices passive none] [--noise-seeds 10]

For each device and PyBullet time step: the expert walks ``--steps`` steps from the
nominal state; printed: steps walked, mean W and mean -reward per walked step, the gap of W
to the solver's W at the same L, T, the admissible-step rate and the penalty terms that
fired. Then, with ``reset_noise_scale=0.01``, in how many of ``--noise-seeds`` seeds the
expert completes all the steps (at the first time step). The economy of the exoskeleton
is printed when both devices walked every step.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import exo_envs  # noqa: F401
from baselines.ballistic.solver import solve_gait
from baselines.expert import BallisticExpert


def walk(device: str, time_step: float, steps: int, noise: float = 0.0, seed: int = 0) -> dict:
    env = gym.make("exo_envs/ImpulsiveWalk-v0", device=device, time_step=time_step, max_steps=steps,
                   reset_noise_scale=noise)
    expert = BallisticExpert(env)
    obs, _ = env.reset(seed=seed)
    W, reward, admissible, fired = [], [], [], set()
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(expert.predict(obs)[0])
        if info["event"] == "touchdown":
            W.append(info["W"])
            reward.append(r)
        admissible.append(info["admissible"])
        fired |= {k for k, v in info["penalties"].items() if v > 0}
        if term or trunc:
            break
    env.close()
    return {"walked": len(W), "W": float(np.mean(W)) if W else np.nan,
            "cost": -float(np.mean(reward)) if reward else np.nan,
            "admissible": float(np.mean(admissible)), "fired": sorted(fired)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--time-steps", type=float, nargs="*", default=[5e-4, 1e-4, 2.5e-5])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--devices", nargs="*", default=["passive", "none"])
    ap.add_argument("--noise-seeds", type=int, default=10)
    args = ap.parse_args()
    W_env = {}
    for device in args.devices:
        W_solver = solve_gait(0.5, 0.5, device).W
        print(f"{device}: solver W = {W_solver:.1f} J per step (L = 0.5 m, T = 0.5 s)", flush=True)
        for dt in args.time_steps:
            t0 = time.perf_counter()
            r = walk(device, dt, args.steps)
            W_env[device, dt] = r["W"] if r["walked"] == args.steps else np.nan
            print(f"  dt {dt * 1e3:6.3f} ms: walked {r['walked']:2d}/{args.steps}, W {r['W']:7.1f} J "
                  f"({100 * (r['W'] / W_solver - 1):+6.2f} % vs solver), -reward {r['cost']:8.1f} J, "
                  f"admissible {100 * r['admissible']:3.0f} %, penalties {', '.join(r['fired']) or '-'}, "
                  f"{time.perf_counter() - t0:5.1f} s", flush=True)
        if args.noise_seeds:
            done = sum(walk(device, args.time_steps[0], args.steps, 0.01, seed)["walked"] == args.steps
                       for seed in range(args.noise_seeds))
            print(f"  reset_noise_scale 0.01, dt {args.time_steps[0] * 1e3:.3f} ms: all {args.steps} steps in "
                  f"{done}/{args.noise_seeds} seeds", flush=True)
    for dt in args.time_steps:
        if not np.isnan(W_env.get(("none", dt), np.nan)) and not np.isnan(W_env.get(("passive", dt), np.nan)):
            print(f"economy of the passive exoskeleton in the env at dt {dt * 1e3:.3f} ms: "
                  f"{100 * (1 - W_env['passive', dt] / W_env['none', dt]):.1f} %")


if __name__ == "__main__":
    main()
