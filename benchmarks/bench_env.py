"""Throughput of ImpulsiveWalk-v0's native vector env (the compiled, batched gait step), in one run.

    python -m benchmarks.bench_env [--seconds 3] [--num-envs 1 8 32 128] [--engines]

Printed, as gait steps per second of the vector env (``make_vec(...,
vectorization_mode="vector_entry_point")``), for each device, action mode and randomisation
(``robust``: the kwargs of ``train.ppo --preset robust``), with 1, 8, 32 and 128 envs:

- the steps taken under small random actions around the periodic gait (its impulses, or
  zero velocity offsets), episodes ending by falls and resets included;
- the share of a step spent outside the single-support integration: the same single supports
  replayed alone through :func:`exo_envs.sim.exact.single_support_batch` (same starts, same
  models) against the whole step;
- the cost of the integration per dynamics evaluation (DOP853: 12 per fixed step), against
  one evaluation of :func:`exo_envs.gait.compiled.rate` alone.

``--engines`` adds the single env on each engine (exact and PyBullet at 0.5 ms) with the
expert, and Walker2d-v5 (MuJoCo, ``pip install -e '.[bench]'``) as the ecosystem's anchor;
``--assist`` AssistWalk-v0's vector env (its compiled step) with as many envs.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numba
import numpy as np

from baselines.expert import BallisticExpert, nominal_action
from exo_envs import IMPULSIVE_WALK as ID
from exo_envs.gait.compiled import STAGES, STATE_SIZE, rate_into
from exo_envs.sim.exact_kernel import Stat, single_support_batch
from train.ppo import DEFAULT_CONFIG, load_config

ROBUST = {
    k: v
    for k, v in load_config(DEFAULT_CONFIG, "robust", {})["env_kwargs"].items()
    if k in ("reset_noise_max", "step_noise_scale")
}
MODES = {
    "impulses": {},
    "velocity": dict(action_mode="velocity", velocity_scale=0.05, obs_mode="relative"),
}


def _replay(batch):
    """The arguments that integrate the batch's last single supports again, alone: their starts
    are row 0 of each env's record."""
    times, states, auxes, stats = (b.copy() for b in batch.buffers)
    S0 = np.ascontiguousarray(states[:, 0, :10])
    return S0, batch.P, batch.h, batch.n_max, times, states, auxes, stats


def vector_rate(num_envs: int, kwargs: dict, seconds: float) -> dict:
    """Gait steps/s of the vector env and the share outside the single supports."""
    vec = gym.make_vec(
        ID, num_envs=num_envs, vectorization_mode="vector_entry_point", autoreset_mode="SameStep", **kwargs
    )
    vec.reset(seed=0)
    env = vec.unwrapped
    base = nominal_action(env.envs[0]) if env.config.action_mode == "impulses" else np.zeros(vec.action_space.shape[1])
    rng = np.random.default_rng(0)
    actions = [base + rng.normal(0, 0.003, vec.action_space.shape) for _ in range(64)]
    vec.step(actions[0])  # compiled already; warms the buffers
    batch = env.batch
    single_support_batch(*_replay(batch))  # loads the parallel kernel
    n, t_step, t_ss, t0 = 0, 0.0, 0.0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        s = time.perf_counter()
        vec.step(actions[n % 64])
        t_step += time.perf_counter() - s
        rows = batch.buffers[3][:, Stat.ROWS].copy()
        replay = _replay(batch)
        s = time.perf_counter()
        single_support_batch(*replay)
        t_ss += time.perf_counter() - s
        n += 1
    vec.close()
    steps = n * num_envs
    nodes = float(np.mean(rows))
    return {"rate": steps / t_step, "outside": 1.0 - t_ss / t_step, "ss_per_step": t_ss / steps, "nodes": nodes}


@numba.njit
def _evaluations(s, P, n):
    K, rhs, ds, aux = np.empty((10, 10)), np.empty(10), np.empty(STATE_SIZE), np.empty(4)
    acc = 0.0
    for i in range(n):
        rate_into(0.1 + 1e-9 * i, s, P, K, rhs, ds, aux)
        acc += ds[5]
    return acc


def evaluation_cost(n: int = 200_000) -> float:
    """Seconds per evaluation of the compiled dynamics (:func:`rate_into`, one core, in a
    compiled loop)."""
    env = gym.make(ID, device="passive").unwrapped
    s = np.r_[env.gait_step.nominal.x[:5], env.gait_step.nominal.xdot_a[:5], 0.0]
    _evaluations(s, env.engine.P, 10)
    t0 = time.perf_counter()
    _evaluations(s, env.engine.P, n)
    return (time.perf_counter() - t0) / n


def engines(seconds: float) -> None:
    """The single env on each engine with the expert, and Walker2d-v5."""
    print("\nsingle env with the expert (it replans a BVP every step), gait steps/s")
    for engine in ("exact", "pybullet"):
        env = gym.make(ID, device="passive", engine=engine, max_steps=1000)
        obs, _ = env.reset(seed=0)
        expert = BallisticExpert(env)
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            obs, _, term, trunc, _ = env.step(expert.predict(obs)[0])
            n += 1
            if term or trunc:
                obs, _ = env.reset(seed=n)
        print(f"  {engine:9s} {n / (time.perf_counter() - t0):8.1f} /s")
        env.close()
    try:
        walker = gym.make("Walker2d-v5")
        walker.reset(seed=0)
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            _, _, term, trunc, _ = walker.step(walker.action_space.sample())
            n += 1
            if term or trunc:
                walker.reset()
        print(f"\nWalker2d-v5 (MuJoCo, random actions): {n / (time.perf_counter() - t0):.0f} env steps/s")
    except Exception as exc:  # MuJoCo is optional: pip install -e '.[bench]'
        print(f"\nWalker2d-v5 not measured ({type(exc).__name__}: {exc}); pip install -e '.[bench]'")


def assist_rate(num_envs: int, kwargs: dict, seconds: float) -> float:
    """AssistWalk-v0's vector env, gait steps/s under the periodic step's impulses (the
    solver's) with small random offsets; episodes end by falls and resets."""
    from baselines.assist.expert import AssistExpert

    vec = gym.make_vec(
        "exo_envs/AssistWalk-v0", num_envs=num_envs, vectorization_mode="vector_entry_point",
        autoreset_mode="SameStep", **kwargs,
    )  # fmt: skip
    base = AssistExpert(vec.unwrapped.envs[0], replan=False).action
    rng = np.random.default_rng(0)
    vec.reset(seed=0)
    vec.step(np.tile(base, (num_envs, 1)))  # compiled, warm
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        vec.step(np.clip(base + rng.normal(0, 1e-4, (num_envs, base.size)), -1, 1))
        n += num_envs
    return n / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="wall time per measurement")
    ap.add_argument("--num-envs", type=int, nargs="*", default=[1, 8, 32, 128])
    ap.add_argument("--devices", nargs="*", default=["passive", "none"])
    ap.add_argument("--engines", action="store_true", help="also the single env on each engine, and Walker2d-v5")
    ap.add_argument("--assist", action="store_true", help="also AssistWalk-v0")
    args = ap.parse_args()
    t_eval = evaluation_cost()
    print(f"one dynamics evaluation: {t_eval * 1e9:.0f} ns (one core)")
    print("\nvector env: gait steps/s | share outside the single supports | integration per evaluation")
    for device in args.devices:
        for mode, mode_kwargs in MODES.items():
            for randomised in (False, True):
                kwargs = dict(device=device, **mode_kwargs, **(ROBUST if randomised else {}))
                label = f"{device:8s} {mode:9s} {'robust' if randomised else 'nominal':8s}"
                cells = []
                for n in args.num_envs:
                    r = vector_rate(n, kwargs, args.seconds)
                    core_seconds = r["ss_per_step"] * min(n, numba.get_num_threads())
                    ratio = core_seconds / (r["nodes"] * STAGES * t_eval)
                    cells.append(f"x{n}: {r['rate']:6.0f} {100 * r['outside']:3.0f}% {ratio:4.2f}")
                print(f"  {label} " + " | ".join(cells), flush=True)
    if args.engines:
        engines(args.seconds)
    if args.assist:
        print("\nAssistWalk-v0 vector env (the solver's impulses, offsets of sd 1e-4): gait steps/s")
        for label, kwargs in (("nominal", {}), ("noise 0.01", {"reset_noise_scale": 0.01})):
            cells = [f"x{n}: {assist_rate(n, kwargs, args.seconds):6.0f}" for n in args.num_envs]
            print(f"  knees human {label:10s} " + " | ".join(cells), flush=True)


if __name__ == "__main__":
    main()
