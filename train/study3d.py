"""PPO on ExoWalk3D-v0 against the balanced expert, in the conditions of :data:`CONDITIONS`:
steps walked, falls, pushes withstood, torso roll, the ZMP's time on a foot edge, energy per
metre.

    python -m train.study3d --runs runs/ExoWalk3D-v0_* --out study3d/ [--episodes 3] [--conditions ...] [--backend ray]

Each policy walks ``--episodes`` episodes (seeds 0, 1, ...) per condition, in its own run's env
kwargs (its action mode; its training's randomisation stripped) with the condition's
disturbances on top, each (policy, condition) a unit stored in ``--out`` (a rerun resumes); the table (Markdown,
printed and written to ``--out``) gives per policy and condition the mean over episodes and,
for several runs of one kind, mean +- sd over runs. Runs are grouped by their preset's action
mode: "PPO residual" or "PPO from scratch" (absolute targets).
"""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

from baselines.cli import OneLineParser
from baselines.studies.aggregate import mean_sd
from baselines.studies.tables import publish
from baselines.studies.units import add_unit_arguments, run_units
from exo_envs import EXO_WALK_3D, config_class
from exo_envs.envs.exo_walk_3d_config import CONTROL_PERIOD
from exo_envs.rollout import rollout

from .manifest import model_digest, read_manifest
from .policies import RunPolicy, make_policy

CONDITIONS = {
    "nominal": {},
    "noise 5 mrad": {"target_noise": 0.005},
    "pushes 2-10 N s": {"push_min": 2.0, "push_max": 10.0, "push_interval": 2.0},
}
"""The evaluation conditions: ExoWalk3D-v0 kwargs over each run's own, its training's
randomisation stripped (:func:`train.policies.domain_randomisation`)."""
WITHSTOOD = 2.0
"""s: a push is withstood if the walk does not fall within this time after it (or the episode ends first)."""


def walk_metrics(env, policy, episodes: int) -> dict:
    """Per episode: steps, fell, pushes withstood, max |roll| (deg), share of ground samples with
    the ZMP within 1 mm of the polygon's edge, energy per metre (J/m; NaN for a walk of under
    1 cm), mean reward; the means."""
    rows = []
    for ep in rollout(env, policy, episodes):
        margins = np.array([i["zmp_margin"] for i in ep.infos], dtype=float)
        on_ground = margins[np.isfinite(margins)]
        x0 = env.unwrapped.plan.com_des[env.unwrapped.k0, 0, 0]
        distance = env.unwrapped.last["com"][0] - x0
        pushed = [k for k, i in enumerate(ep.infos) if np.any(i["push"])]
        end = ep.length - (WITHSTOOD / CONTROL_PERIOD if ep.terminated else 0)
        rows.append(
            {
                "steps": ep.length,
                "fell": ep.terminated,
                "pushes": sum(k < end for k in pushed),
                "roll": max(abs(i["torso_roll"]) for i in ep.infos),
                "edge": float(np.mean(on_ground < 1e-3)) if len(on_ground) else np.nan,
                "J_per_m": sum(i["energy"] for i in ep.infos) / distance if distance >= 0.01 else np.nan,
                "reward": float(np.mean(ep.rewards)),
            }
        )
    return {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}


def walk_unit(unit: dict) -> dict:
    """One policy's walks in one condition (a unit of :func:`baselines.studies.units.run_units`): a PPO
    ``run`` in its own env kwargs (its training's randomisation stripped) or the balanced
    expert, with the condition's ``kwargs`` on top; :func:`walk_metrics`."""
    if "run" in unit:
        policy = RunPolicy(Path(unit["run"]))
        env = gym.make(EXO_WALK_3D, **{**policy.task_kwargs, **unit["kwargs"]})
    else:
        env = gym.make(EXO_WALK_3D, **unit["kwargs"])
        policy = make_policy("expert", env)
    try:
        return walk_metrics(env, policy, unit["episodes"])
    finally:
        env.close()


def _kind(manifest) -> str:
    return "PPO from scratch" if manifest.env_kwargs.get("action_mode") == "absolute" else "PPO residual"


def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.study3d", description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=Path, nargs="*", default=[])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--conditions", nargs="+", choices=list(CONDITIONS), default=list(CONDITIONS))
    add_unit_arguments(ap, "the walks")
    ap.add_argument("--out", type=Path, required=True, help="the table and each walk (resumable)")
    args = ap.parse_args(argv)
    members = [("expert (balanced)", {"policy": "expert"})]
    try:
        for run in args.runs:
            manifest = read_manifest(run)
            if manifest.env_id != EXO_WALK_3D:
                raise ValueError(f"{run} is a run of {manifest.env_id}, not {EXO_WALK_3D}")
            members.append((_kind(manifest), {"run": str(run), "model": model_digest(run)}))
    except (ValueError, OSError) as exc:
        print(f"python -m train.study3d: error: {exc}", file=sys.stderr)
        return 2
    units = [
        (kind, c, {**who, "condition": c, "kwargs": CONDITIONS[c], "episodes": args.episodes})
        for kind, who in members
        for c in args.conditions
    ]
    found = run_units(walk_unit, [u for _, _, u in units], args.out, args.backend, args.address)
    results = {}  # (policy kind, condition) -> [metrics per run]
    for (kind, condition, _), metrics in zip(units, found):
        results.setdefault((kind, condition), []).append(metrics)
    steps = int(round(config_class(EXO_WALK_3D)().duration / CONTROL_PERIOD))
    lines = [
        f"| policy | condition | runs | steps walked (of {steps}) | falls (%) | pushes withstood | max roll (deg) | "
        "ZMP on an edge (%) | energy (J/m) | mean reward |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    columns = (("steps", 1, 0), ("fell", 100, 0), ("pushes", 1, 1), ("roll", 1, 1), ("edge", 100, 0))
    columns += (("J_per_m", 1, 0), ("reward", 1, 3))  # (key, scale, decimals): falls and edge in %
    for (name, condition), runs in results.items():
        cells = " | ".join(mean_sd(runs, key, scale, digits) for key, scale, digits in columns)
        lines.append(f"| {name} | {condition} | {len(runs)} | {cells} |")
    publish("\n".join(lines) + "\n", args.out, "study3d.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
