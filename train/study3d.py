"""PPO (residual) against the ZMP + IK expert on ExoWalk3D-v0: torso roll, the ZMP's time on a
foot edge, energy per metre, falls.

    python -m train.study3d --runs runs/ExoWalk3D-v0_* [--episodes 3] [--out study3d/]

Each policy walks ``--episodes`` episodes (seeds 0, 1, ...; the start has reset noise when the
run was trained with it); the table (Markdown, printed and written to ``--out``) gives per
policy the mean over episodes and, for several PPO runs, mean +- sd over runs.
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

from exo_envs import EXO_WALK_3D
from exo_envs.cli import OneLineParser
from exo_envs.rollout import rollout

from .policies import RunPolicy, make_policy


def walk_metrics(env, policy, episodes: int) -> dict:
    """Per episode: steps, fell, max |roll| (deg), share of ground samples with the ZMP within
    1 mm of the polygon's edge, energy per metre (J/m), mean reward."""
    rows = []
    for ep in rollout(env, policy, episodes):
        margins = np.array([i["zmp_margin"] for i in ep.infos], dtype=float)
        on_ground = margins[np.isfinite(margins)]
        x0 = env.unwrapped.plan.com_des[env.unwrapped.k0, 0, 0]
        distance = env.unwrapped.last["com"][0] - x0
        rows.append(
            {
                "steps": ep.length,
                "fell": ep.terminated,
                "roll": max(abs(i["torso_roll"]) for i in ep.infos),
                "edge": float(np.mean(on_ground < 1e-3)) if len(on_ground) else np.nan,
                "J_per_m": sum(i["energy"] for i in ep.infos) / max(distance, 1e-9),
                "reward": float(np.mean(ep.rewards)),
            }
        )
    return {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}


def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.study3d", description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=Path, nargs="*", default=[])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    results = {}
    try:
        env = gym.make(EXO_WALK_3D)
        results["expert (ZMP + IK)"] = [walk_metrics(env, make_policy("expert", env), args.episodes)]
        for run in args.runs:
            policy = RunPolicy(run)
            if policy.config["env_id"] != EXO_WALK_3D:
                raise ValueError(f"{run} is a run of {policy.config['env_id']}, not {EXO_WALK_3D}")
            env = gym.make(EXO_WALK_3D, **policy.config["env_kwargs"])
            results.setdefault("PPO residual", []).append(walk_metrics(env, policy, args.episodes))
    except (ValueError, OSError) as exc:
        print(f"python -m train.study3d: error: {exc}", file=sys.stderr)
        return 2
    lines = [
        "| policy | runs | steps walked (of 1000) | falls | max roll (deg) | ZMP on an edge | energy (J/m) | "
        "mean reward |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for name, runs in results.items():

        def cell(key, fmt):
            v = np.array([r[key] for r in runs])
            return fmt.format(v.mean()) + (f" +- {fmt.format(v.std())}" if len(v) > 1 else "")

        lines.append(
            f"| {name} | {len(runs)} | {cell('steps', '{:.0f}')} | {cell('fell', '{:.0%}')} | "
            f"{cell('roll', '{:.1f}')} | {cell('edge', '{:.0%}')} | {cell('J_per_m', '{:.0f}')} | "
            f"{cell('reward', '{:.3f}')} |"
        )
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "study3d.md").write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
