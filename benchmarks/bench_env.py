"""Throughput of ImpulsiveWalk-v0, both engines and the vector env, in one run.

    python benchmarks/bench_env.py [--seconds 3] [--num-envs 64] [--devices passive none]

Printed per device, as gait steps per second and as a ratio to PyBullet at its default
0.5 ms step measured in the same run:

- full nominal steps: reset, then one step with the periodic gait's impulses (0.5 s of
  motion each), the issue's unit;
- a random policy (uniform actions in +-0.2, episodes end early by falls);
- the expert (it replans a BVP and solves the impulse optimum every step);
- the vector env (``make_vec(..., vectorization_mode="vector_entry_point")``), full
  nominal steps of N envs at once.

Walker2d-v5 (MuJoCo, ``pip install -e '.[bench]'``) is the ecosystem's anchor: its
simulated seconds per second beside ours.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

from baselines.expert import BallisticExpert, nominal_action
from exo_envs import IMPULSIVE_WALK as ID


def rate(step, seconds: float) -> tuple[float, float]:
    """Calls of ``step`` (returning (gait steps, simulated seconds)) per wall second."""
    n, sim, t0 = 0, 0.0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        dn, ds = step()
        n, sim = n + dn, sim + ds
    elapsed = time.perf_counter() - t0
    return n / elapsed, sim / elapsed


def full_nominal(env, action):
    def step():
        env.reset(seed=0)
        return 1, env.step(action)[4]["step_duration"]

    return step


def policy_steps(env, policy):
    state = {"obs": env.reset(seed=0)[0], "episode": 0}

    def step():
        obs, _, term, trunc, info = env.step(policy(state["obs"]))
        state["obs"] = obs
        if term or trunc:
            state["episode"] += 1
            state["obs"] = env.reset(seed=state["episode"])[0]
        return 1, info["step_duration"]

    return step


def vector_full_nominal(vec, actions):
    def step():
        vec.reset(seed=0)
        return vec.num_envs, float(vec.step(actions)[4]["step_duration"].sum())

    return step


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="wall time per measurement")
    ap.add_argument("--num-envs", type=int, default=64)
    ap.add_argument("--devices", nargs="*", default=["passive", "none"])
    args = ap.parse_args()
    for device in args.devices:
        rows = []
        for engine in ("pybullet", "exact"):
            env = gym.make(ID, device=device, engine=engine, max_steps=1000)
            env.reset(seed=0)
            action = nominal_action(env)
            env.step(action)  # compile / warm up
            rng = np.random.default_rng(0)
            rows.append((engine, "full nominal steps", rate(full_nominal(env, action), args.seconds)))
            rows.append(
                (
                    engine,
                    "random policy",
                    rate(policy_steps(env, lambda o: rng.uniform(-0.2, 0.2, env.action_space.shape)), args.seconds),
                )
            )
            expert = BallisticExpert(env)
            rows.append((engine, "expert", rate(policy_steps(env, lambda o: expert.predict(o)[0]), args.seconds)))
            env.close()
        vec = gym.make_vec(ID, num_envs=args.num_envs, vectorization_mode="vector_entry_point", device=device)
        vec.reset(seed=0)
        actions = np.tile(nominal_action(vec.unwrapped.envs[0]), (args.num_envs, 1))
        vec.step(actions)
        rows.append(
            (
                f"exact x{args.num_envs}",
                "full nominal steps (vector env)",
                rate(vector_full_nominal(vec, actions), args.seconds),
            )
        )
        vec.close()
        baseline = {what: r[0] for engine, what, r in rows if engine == "pybullet"}
        print(f"\n{device}: gait steps/s (simulated s/s), ratio to PyBullet at 0.5 ms measured in this run")
        for engine, what, (steps, sim) in rows:
            ref = baseline.get(what, baseline["full nominal steps"])
            print(f"  {engine:10s} {what:32s} {steps:9.1f} /s ({sim:7.1f} sim s/s)  x{steps / ref:7.1f}", flush=True)
    try:
        walker = gym.make("Walker2d-v5")
        walker.reset(seed=0)

        def walker_step():
            _, _, term, trunc, _ = walker.step(walker.action_space.sample())
            if term or trunc:
                walker.reset()
            return 1, walker.unwrapped.dt

        steps, sim = rate(walker_step, args.seconds)
        print(f"\nWalker2d-v5 (MuJoCo, random actions): {steps:.0f} env steps/s, {sim:.1f} simulated s/s")
    except Exception as exc:  # MuJoCo is optional: pip install -e '.[bench]'
        print(f"\nWalker2d-v5 not measured ({type(exc).__name__}: {exc}); pip install -e '.[bench]'")


if __name__ == "__main__":
    main()
