"""What is bit-reproducible, and what another machine changes: the same computations in fresh
processes under this machine's defaults (twice), other thread counts, and the code paths
another CPU would take (numba compiled for a generic x86-64, torch's generic kernels,
OpenBLAS's kernels of older CPUs), each compared bit for bit with the first default run.

    python benchmarks/reproducibility.py [--timesteps 4096]

The computations: the replanning expert's 20 steps under reset noise 0.03 (Aoustin & Formalskii 2017), random
velocity actions through ImpulsiveWalk-v0, a short PPO training from scratch (the `scratch`
preset; its policy weights and its greedy walk), a shipped agent's walks under reset noise
0.03, and Aoustin 2015's knees-only optimum. Prints
one row per setting: for each computation "same" (every bit) or its largest difference.
The generic-CPU numba setting compiles into a cache of its own (a minute or two, once).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

SETTINGS = {
    "default": {},
    "default, again": {},
    "torch on 1 thread": {"TORCH_THREADS": "1"},
    "numba on 1 thread": {"NUMBA_NUM_THREADS": "1"},
    "BLAS on 1 thread": {"OPENBLAS_NUM_THREADS": "1"},
    "torch's generic kernels": {"ATEN_CPU_CAPABILITY": "default"},
    "OpenBLAS's Haswell kernels": {"OPENBLAS_CORETYPE": "Haswell"},
    "OpenBLAS's Sandybridge kernels": {"OPENBLAS_CORETYPE": "Sandybridge"},
    "OpenBLAS's Prescott (SSE3) kernels": {"OPENBLAS_CORETYPE": "Prescott"},
    "numba for a generic x86-64": {"NUMBA_CPU_NAME": "generic", "NUMBA_CACHE_DIR": "GENERIC_CACHE"},
}


def child(timesteps: int) -> dict:
    """The computations, in this process; their results as JSON-able numbers."""
    import gymnasium as gym
    import numpy as np
    import torch

    if "TORCH_THREADS" in os.environ:
        torch.set_num_threads(int(os.environ["TORCH_THREADS"]))
    import exo_envs
    from baselines.assist.solver import solve_assist
    from baselines.expert import BallisticExpert
    from train.metrics import run_episodes, summary
    from train.policies import RunPolicy
    from train.ppo import load_config, train

    gym.register_envs(exo_envs)
    out = {}
    env = gym.make("exo_envs/ImpulsiveWalk-v0", device="passive", reset_noise_scale=0.03)
    obs, _ = env.reset(seed=3)
    expert, W = BallisticExpert(env), []
    for _ in range(20):
        obs, _, terminated, truncated, info = env.step(expert.predict(obs)[0])
        W.append(info["W"])
        if terminated or truncated:
            break
    out["expert, noise 0.03: W (J)"] = W
    env = gym.make("exo_envs/ImpulsiveWalk-v0", device="passive", action_mode="velocity", obs_mode="relative")
    obs, _ = env.reset(seed=1)
    rng, walked = np.random.default_rng(0), []
    for _ in range(40):
        obs, _, terminated, truncated, _ = env.step((0.05 * rng.standard_normal(env.action_space.shape)).astype("f4"))
        walked.append(obs.astype(float).tolist())
        if terminated or truncated:
            obs, _ = env.reset()
    out["env, random actions: observations"] = walked
    config = load_config(Path("train/configs/ppo.yaml"), "scratch", {})
    with tempfile.TemporaryDirectory() as runs:
        run = train(config["env_id"], {}, config, timesteps, 0, Path(runs), eval_freq=10**9, progress_bar=False)
        policy = RunPolicy(run)
        out["PPO: policy weights"] = [float(v) for p in policy.model.policy.parameters() for v in p.detach().ravel()]
        env = policy.wrap(gym.make(policy.config["env_id"], **policy.task_kwargs))
        s = summary(run_episodes(env, policy, 1, seed=0, label="ppo", verbose=False))
        out["PPO: its walk's W (J)"] = [s["W"], s["survived"]]
    shipped = RunPolicy(Path("policies/impulsive-walk-passive-finetuned"))
    env = shipped.wrap(gym.make(shipped.config["env_id"], **{**shipped.task_kwargs, "reset_noise_scale": 0.03}))
    s = summary(run_episodes(env, shipped, 3, seed=0, label="shipped", verbose=False))
    out["shipped agent, noise 0.03: W (J)"] = [s["W"], s["survived"]]
    knees = solve_assist("knees", "total")
    out["Aoustin 2015 knees (19): W^b, W^ad (J)"] = [knees.W_b, knees.W_ad]
    return out


def difference(a, b) -> str:
    import numpy as np

    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        return f"other length ({a.size} vs {b.size})"
    if np.array_equal(a, b, equal_nan=True):
        return "same"
    return f"{np.nanmax(np.abs(a - b)):.1e}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--timesteps", type=int, default=4096, help="PPO's training steps")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(args.timesteps)))
        return
    generic_cache = Path(tempfile.gettempdir()) / "exo-gym-numba-generic"
    results = {}
    for name, extra in SETTINGS.items():
        env = {**os.environ, **{k: str(v).replace("GENERIC_CACHE", str(generic_cache)) for k, v in extra.items()}}
        done = subprocess.run(
            [sys.executable, __file__, "--child", "--timesteps", str(args.timesteps)],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        results[name] = json.loads(done.stdout.strip().splitlines()[-1])
        print(f"ran: {name}", file=sys.stderr, flush=True)
    reference = results["default"]
    keys = list(reference)
    lines = ["| setting | " + " | ".join(keys) + " |", "| --- |" + " --- |" * len(keys)]
    for name, got in results.items():
        lines.append(f"| {name} | " + " | ".join(difference(reference[k], got[k]) for k in keys) + " |")
    ppo = {name: got["PPO: its walk's W (J)"] for name, got in results.items()}
    walks = "; ".join(f"{n} {w:.2f}, {s}" for n, (w, s) in ppo.items())
    lines += ["", f"PPO's walk, W (J) and steps survived: {walks}"]
    print("\n".join(lines))


if __name__ == "__main__":
    main()
