"""PPO's training throughput on ImpulsiveWalk-v0 beside the RL library's own ceiling, in one run.

    python -m benchmarks.bench_ppo [--preset robust] [--timesteps 40960] [--layers omp workqueue] [--torch-threads 1 2]

``--preset exo_envs/AssistWalk-v0`` (or ``exo_envs/BrakeWalk-v0``): that env's entry (its native
vector env).

For each torch thread count and numba threading layer (each measurement in a fresh process,
since numba's layer is fixed at its first parallel call), prints the steps/s of

- ``train.ppo``'s training env (the native vector env under VecMonitor and VecNormalize, the
  preset's hyper-parameters), no evaluation: PPO's ``learn`` as ``train.ppo`` runs it;
- SB3's PPO with the same hyper-parameters on a zero-cost VecEnv of the same spaces, episode
  length and number of envs (the RL library's ceiling on this machine);

and their ratio. The first rollout (and numba's loading) is left out of the timing.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np


def _zero_cost_env(n_envs, observation_space, action_space, episode_steps):
    from stable_baselines3.common.vec_env import VecEnv

    class ZeroCost(VecEnv):
        """Zero observations and rewards; every episode ends after ``episode_steps`` steps."""

        def __init__(self):
            super().__init__(n_envs, observation_space, action_space)
            self.t = np.zeros(n_envs, int)

        def reset(self):
            self.t[:] = 0
            return np.zeros((n_envs,) + observation_space.shape, np.float32)

        def step_async(self, actions):
            pass

        def step_wait(self):
            self.t += 1
            dones = self.t >= episode_steps
            obs = np.zeros((n_envs,) + observation_space.shape, np.float32)
            infos = [{} for _ in range(n_envs)]
            for i in np.where(dones)[0]:
                infos[i] = {"terminal_observation": obs[i], "TimeLimit.truncated": True}
            self.t[dones] = 0
            return obs, np.zeros(n_envs, np.float32), dones, infos

        def close(self):
            pass

        def get_attr(self, attr_name, indices=None):
            return [None] * n_envs

        def set_attr(self, attr_name, value, indices=None):
            pass

        def env_method(self, method_name, *args, indices=None, **kwargs):
            return [None] * n_envs

        def env_is_wrapped(self, wrapper_class, indices=None):
            return [False] * n_envs

    return ZeroCost()


def measure(which: str, preset: str, timesteps: int, torch_threads: int) -> dict:
    """Steps/s of PPO on train.ppo's env (``which="exo-gym"``) or on the zero-cost env of the
    same spaces (``"zero-cost"``), in this process."""
    import numba
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from train.common import MONITOR_KEYWORDS
    from train.ppo import DEFAULT_CONFIG, load_config, ppo_kwargs
    from train.vec_env import make_vector

    torch.set_num_threads(torch_threads)
    config = load_config(DEFAULT_CONFIG, preset, {})
    n_envs = int(config["n_envs"])
    env_id = config.get("env_id") or preset  # a preset, or an env id's own entry
    inner = VecMonitor(make_vector(env_id, n_envs, config["env_kwargs"]), info_keywords=MONITOR_KEYWORDS)
    inner.seed(0)
    if which == "exo-gym":
        env = VecNormalize(inner, **config.get("normalize", {}))
    else:
        episode = int(inner.venv.vec.config.max_steps)  # the env's episode length, in env steps
        env = _zero_cost_env(n_envs, inner.observation_space, inner.action_space, episode)
    model = PPO(config.get("policy", "MlpPolicy"), env, seed=0, verbose=0, device="cpu", **ppo_kwargs(config))
    model.learn(n_envs * int(config["n_steps"]))  # the first rollout and update: warm caches
    t0 = time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False)
    rate = timesteps / (time.perf_counter() - t0)
    layer = numba.threading_layer() if which == "exo-gym" else "-"
    return {"rate": rate, "threading_layer": layer, "torch_threads": torch.get_num_threads()}


def _child(which, layer, threads, args) -> dict:
    env = {**os.environ, "NUMBA_THREADING_LAYER": layer}
    cmd = [sys.executable, "-m", "benchmarks.bench_ppo", "--child", which, "--preset", args.preset,
           "--timesteps", str(args.timesteps), "--torch-threads", str(threads)]  # fmt: skip
    return json.loads(subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout.splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", default="robust")
    ap.add_argument("--timesteps", type=int, default=40960)
    ap.add_argument("--layers", nargs="*", default=["omp", "workqueue"], help="numba threading layers")
    ap.add_argument("--torch-threads", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(measure(args.child, args.preset, args.timesteps, args.torch_threads[0])))
        return
    print(f"PPO, preset {args.preset!r}, {args.timesteps} steps after one warm-up rollout; steps/s, one process each")
    for threads in args.torch_threads:
        ceiling = [_child("zero-cost", "omp", threads, args)["rate"] for _ in range(args.repeats)]
        print(f"  zero-cost env (the ceiling), torch threads {threads}: " + ", ".join(f"{r:.0f}" for r in ceiling))
        for layer in args.layers:
            runs = [_child("exo-gym", layer, threads, args) for _ in range(args.repeats)]
            rates = [r["rate"] for r in runs]
            print(
                f"  train.ppo env, numba {runs[0]['threading_layer']}, torch threads asked {threads} "
                f"(got {runs[0]['torch_threads']}): "
                + ", ".join(f"{r:.0f}" for r in rates)
                + f"  -> {np.mean(rates) / np.mean(ceiling):.2f} x the ceiling",
                flush=True,
            )


if __name__ == "__main__":
    main()
