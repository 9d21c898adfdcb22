"""Choose a run's checkpoint on validation conditions and ship it as a run folder.

    python -m train.select --run runs/R --out policies/impulsive-walk-passive-robust [--episodes 5]

Each checkpoint of ``R/checkpoints/`` (SB3's CheckpointCallback: ``rl_model_<n>_steps.zip``
and its VecNormalize statistics) and the final model are rolled out under :data:`VALIDATION`,
conditions apart from ``train.study``'s test set (other noise levels, a drifting engine, another
PyBullet step, other episode seeds), and ranked by the mean steps survived over the conditions,
then by the mean cost per walked step (W and the reward's penalty and target terms). The
winner is written to ``--out`` as a run folder that
``train.evaluate --run`` and ``train.study --runs`` load (``model.zip``, ``vecnormalize.pkl``,
``config.yaml`` with ``selected_checkpoint``, ``learning_curve.csv``), with ``selection.md`` and
``selection.csv``: every candidate's validation scores.
"""

from __future__ import annotations

import csv
import dataclasses
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from baselines.cli import OneLineParser, exit_on_error, number

from .manifest import model_digest, read_manifest, write_manifest
from .metrics import run_episodes, summary
from .policies import RunPolicy, checkpoint_statistics

VALIDATION = {
    "noise 0.02": {"reset_noise_scale": 0.02},
    "drift 0.3 %": {"reset_noise_scale": 0.01, "step_noise_scale": 0.003},
    "bias 3 mrad": {"step_bias_angle": 0.003, "step_bias_rate": 0.02},
    "PyBullet 0.25 ms": {"engine": "pybullet", "time_step": 2.5e-4},
}
"""Validation conditions (env kwargs each adds); ``train.study.CONDITIONS`` is the test set."""
SELECTIONS = {"validation": VALIDATION, "nominal": {"nominal": {}}}
"""``--on``: the robust agents' validation set, or the nominal task alone (the nominal
agent's: the least W on the exact engine from the exact nominal start; deterministic, so one
episode suffices)."""
VALIDATION_SEED = 10_000
"""First episode seed of the validation rollouts (the study's start at 0)."""


def candidates(run: Path) -> list[tuple[int, Path | None]]:
    """(env steps, checkpoint) of every checkpoint of ``run`` and its final model (None)."""
    found = []
    for path in (run / "checkpoints").glob("rl_model_*_steps.zip"):
        if checkpoint_statistics(path).is_file():
            found.append((int(path.stem.rsplit("_", 2)[1]), path))
    final = yaml.safe_load((run / "config.yaml").read_text()).get("timesteps", 0)
    if (run / "model.zip").is_file():
        found.append((int(final), None))
    return sorted(found, key=lambda c: c[0])


def validate(run: Path, checkpoint: Path | None, episodes: int, conditions: dict = VALIDATION) -> dict:
    """{condition: summary} of one candidate under each validation condition."""
    import gymnasium as gym

    policy = RunPolicy(run, checkpoint)
    out = {}
    for name, extra in conditions.items():
        env = policy.wrap(gym.make(policy.config["env_id"], **{**policy.task_kwargs, **extra}))
        try:
            out[name] = summary(run_episodes(env, policy, episodes, VALIDATION_SEED, name, verbose=False))
        finally:
            env.close()
    return out


def score(scores: dict) -> tuple[float, float]:
    """(mean steps survived, mean cost per walked step) over the conditions: the ranking key.
    The cost is the task's: W plus the reward's penalty and target terms (``off_task``), so
    that a checkpoint cannot rank first by walking off the task for less W."""
    survived = float(np.mean([s["survived"] for s in scores.values()]))
    cost = float(np.nanmean([s["W"] + s["off_task"] for s in scores.values()]))
    return survived, cost


def choose(run: Path, conditions: dict, episodes: int, min_steps: int = 0):
    """(the best candidate, every candidate) of ``run`` from ``min_steps`` on, ranked by
    :func:`score` under ``conditions``; each a dict with ``env_steps``, ``checkpoint`` (None:
    the final model), ``survived``, ``cost`` and ``scores``."""
    todo = [c for c in candidates(run) if c[0] >= min_steps]
    if not todo:
        raise FileNotFoundError(f"{run} has no model.zip and no checkpoint from {min_steps} steps")
    start, rows = time.perf_counter(), []
    for i, (steps, checkpoint) in enumerate(todo):
        scores = validate(run, checkpoint, episodes, conditions)
        survived, cost = score(scores)
        rows.append(
            {"env_steps": steps, "checkpoint": checkpoint, "survived": survived, "cost": cost, "scores": scores}
        )
        print(
            f"[{i + 1}/{len(todo)}] {time.perf_counter() - start:6.0f} s  {steps:8d} steps: "
            f"mean survived {survived:5.2f}, cost {cost:7.1f} J",
            file=sys.stderr,
            flush=True,
        )
    best = min(rows, key=lambda r: (-r["survived"], r["cost"] if np.isfinite(r["cost"]) else np.inf))
    return best, rows


def ship(run: Path, checkpoint: Path | None, out: Path, steps: int, conditions: dict = VALIDATION) -> Path:
    """Write ``out`` as a run folder holding ``checkpoint`` (None: the final model)."""
    out.mkdir(parents=True, exist_ok=True)
    model = run / "model.zip" if checkpoint is None else checkpoint
    stats = run / "vecnormalize.pkl" if checkpoint is None else checkpoint_statistics(checkpoint)
    shutil.copyfile(model, out / "model.zip")
    shutil.copyfile(stats, out / "vecnormalize.pkl")
    if (run / "learning_curve.csv").is_file():
        shutil.copyfile(run / "learning_curve.csv", out / "learning_curve.csv")
    config = yaml.safe_load((run / "config.yaml").read_text())
    config["selected_checkpoint"] = {"env_steps": steps, "source_run": run.name, "validation": list(conditions)}
    (out / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    source = read_manifest(run)
    write_manifest(out, dataclasses.replace(source, steps=int(steps), model_digest=model_digest(out)))
    return out


@exit_on_error("python -m train.select")
def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.select", description=__doc__.split("\n\n")[0])
    ap.add_argument("--run", type=Path, required=True, help="a train.ppo run folder with checkpoints/")
    ap.add_argument("--out", type=Path, required=True, help="the shipped run folder, e.g. policies/<name>")
    ap.add_argument("--episodes", type=number(">= 1", whole=True), default=5, help="per condition and candidate")
    ap.add_argument("--min-steps", type=number(">= 0", whole=True), default=0, help="skip earlier checkpoints")
    ap.add_argument("--on", default="validation", choices=list(SELECTIONS), help="the conditions ranked on")
    args = ap.parse_args(argv)
    conditions = SELECTIONS[args.on]
    if not (args.run / "config.yaml").is_file():
        raise FileNotFoundError(f"{args.run} is not a train.ppo run folder (no config.yaml)")
    best, rows = choose(args.run, conditions, args.episodes, args.min_steps)
    ship(args.run, best["checkpoint"], args.out, best["env_steps"], conditions)
    _write_selection(rows, best, args.out, args.episodes, list(conditions))
    print(args.out)
    return 0


def _write_selection(rows: list[dict], best: dict, out: Path, episodes: int, names: list[str]) -> None:
    with (out / "selection.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(
            ["env_steps", "mean_survived", "mean_cost_J"] + [f"{n} {k}" for n in names for k in ("survived", "W")]
        )
        for r in rows:
            w.writerow(
                [r["env_steps"], r["survived"], r["cost"]]
                + [r["scores"][n][k] for n in names for k in ("survived", "W")]
            )
    lines = [
        f"# Checkpoint selection ({episodes} episodes per condition, seeds from {VALIDATION_SEED})",
        "",
        f"Selected: {best['env_steps']} env steps (mean survived {best['survived']:.2f}, cost "
        f"{best['cost']:.1f} J: W with the reward's penalty and target terms).",
        "",
        "| env steps | " + " | ".join(f"{n}: survived, W (J)" for n in names) + " | mean survived |",
        "| ---: | " + " | ".join("---:" for _ in names) + " | ---: |",
    ]
    for r in rows:
        cells = [f"{r['scores'][n]['survived']:.1f}, {r['scores'][n]['W']:.0f}" for n in names]
        mark = " **(selected)**" if r is best else ""
        lines.append(f"| {r['env_steps']}{mark} | " + " | ".join(cells) + f" | {r['survived']:.2f} |")
    (out / "selection.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    raise SystemExit(main())
