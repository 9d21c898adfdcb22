"""Throughput of ImpulsiveWalk-v0: gait steps per second (random policy and expert) per
device, beside Gymnasium's Walker2d-v5 simulated seconds per second if MuJoCo is installed.

    python benchmarks/bench_env.py [--steps 40]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import exo_envs  # noqa: F401
from baselines.expert import BallisticExpert


def gait_steps_per_second(env, policy, steps):
    obs, _ = env.reset(seed=0)
    done, n, t0, sim_time = 0, 0, time.perf_counter(), 0.0
    while n < steps:
        obs, r, term, trunc, info = env.step(policy(obs))
        n += 1
        sim_time += info["step_duration"]
        if term or trunc:
            done += 1
            obs, _ = env.reset(seed=n)
    elapsed = time.perf_counter() - t0
    return n / elapsed, sim_time / elapsed


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=40)
    args = ap.parse_args()
    for device in ("none", "passive", "actuated"):
        env = gym.make("exo_envs/ImpulsiveWalk-v0", device=device)
        rng = np.random.default_rng(0)
        rate, sim = gait_steps_per_second(env, lambda o: rng.uniform(-1, 1, env.action_space.shape).astype(np.float32), args.steps)
        expert = BallisticExpert(env)
        erate, _ = gait_steps_per_second(env, lambda o: expert.predict(o)[0], max(4, args.steps // 10))
        print(f"{device:9s} random policy {rate:6.1f} gait steps/s ({sim:5.2f} simulated s/s)   expert {erate:5.2f} gait steps/s")
        env.close()
    try:
        w = gym.make("Walker2d-v5")
        w.reset(seed=0)
        t0, n = time.perf_counter(), 2000
        for _ in range(n):
            _, _, term, trunc, _ = w.step(w.action_space.sample())
            if term or trunc:
                w.reset()
        el = time.perf_counter() - t0
        print(f"Walker2d-v5 (MuJoCo)  {n * w.unwrapped.dt / el:6.1f} simulated s/s")
    except Exception as exc:  # MuJoCo is optional
        print(f"Walker2d-v5 not measured: {type(exc).__name__}: {exc}")


if __name__ == "__main__":
    main()
