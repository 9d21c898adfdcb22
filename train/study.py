"""The RL-against-optimum study of ImpulsiveWalk-v0: PPO runs over seeds (mean +- sd), the
experts, zero and random policies and the solver's optimum, each on the exact engine,
under reset noise and on PyBullet (sim-to-sim).

    python -m train.study --runs runs/A runs/B runs/C [--runs-residual runs/R] --out results/study
    python -m train.study --train --seeds 0 1 2 --timesteps 1000000 --out results/study   # trains first
        [--backend ray [--address auto]]

Each (device, seed) training of ``--train``, each checkpoint selection and each rollout (a
policy under a condition) is a unit of :func:`baselines.studies.units.run_units`: serially or on Ray,
recorded in ``--out``'s ``points.jsonl`` as it finishes, so a rerun into the same ``--out``
computes only what is missing (a unit killed midway starts again).

Writes ``study.md``/``study.html`` (the table, with the gap to the solver's optimum) and
``learning_curves.png`` (the deterministic policies' curves, mean +- sd over seeds).
"""

from __future__ import annotations

import functools
import sys
import time
from pathlib import Path

import yaml

from baselines.cli import OneLineParser
from baselines.studies.units import add_unit_arguments, run_units, unit_key
from exo_envs.envs.impulsive_walk_config import MODEL_SPREADS

from .common import ENV_ID, parse_kv
from .manifest import read_manifest
from .policies import domain_randomisation
from .select import SELECTIONS
from .study_report import NOTES, aggregate_lines, conditions_figure, learning_curves_figure, table, write_report
from .study_units import (
    BASELINES,
    baseline_units_of,
    by_condition,
    by_policy,
    run_rollouts,
    run_units_of,
    select_unit,
)

CONDITIONS = {
    "exact": {},
    "noise 0.01": {"reset_noise_scale": 0.01},
    "noise 0.03": {"reset_noise_scale": 0.03},
    "PyBullet 0.5 ms": {"engine": "pybullet", "time_step": 5e-4},
    "PyBullet 0.1 ms": {"engine": "pybullet", "time_step": 1e-4},
    "payload -15 %": {"payload_mass": 34.0},
    "payload +15 %": {"payload_mass": 46.0},
    "link masses -5 %": {"link_mass_scale": 0.95},
    "link masses +5 %": {"link_mass_scale": 1.05},
    "L -5 %": {"step_length": 0.475},
    "L +5 %": {"step_length": 0.525},
}
"""Evaluation conditions (the test set): the env kwargs each adds. The payload, link-mass and
step-length rows rebuild the env for another task, its periodic gait re-solved: the expert replans on it, a
relative observation is relative to it. ``train.select.VALIDATION`` is apart."""


def train_unit(unit: dict, runs_dir: str) -> dict:
    """One training of ``--train`` (a unit of :func:`baselines.studies.units.run_units`): the preset
    (with its ``hyperparams`` overrides) on one device and seed; the run folder it wrote."""
    from .ppo import load_config, train

    cfg = load_config(Path(__file__).parent / "configs" / "ppo.yaml", unit["preset"], parse_kv(unit["hyperparams"]))
    env_id = cfg.pop("env_id")
    run = train(
        env_id,
        {"device": unit["device"]},
        cfg,
        unit["timesteps"],
        unit["seed"],
        Path(runs_dir),
        eval_freq=min(50_000, unit["timesteps"]),
        progress_bar=False,
        preset=unit["preset"],
    )
    return {"run": str(run)}


def evaluate(members: dict[str, list[Path]], device: str, conditions: dict, args) -> tuple[dict, dict]:
    """The study's rollouts of one device, as units (``args``: the command line's): each group
    of runs (and with ``--select`` each PPO run's best checkpoint) and the baselines under each
    condition; (groups, baselines) of :func:`table`."""
    groups = {name: run_units_of(group, args.episodes, conditions) for name, group in members.items()}
    if args.select:
        ppo = [r for group in members.values() for r in group if not read_manifest(r).imitated]
        chosen = run_units(
            select_unit,
            [{"select": str(r), "on": args.select, "episodes": args.select_episodes} for r in ppo],
            args.out,
            args.backend,
            args.address,
            lambda done, total, unit, best: print(
                f"[{done}/{total}] {Path(unit['select']).name}: best at {best['env_steps']} steps", flush=True
            ),
        )
        best = {str(r): c["checkpoint"] for r, c in zip(ppo, chosen)}
        for name, group in list(members.items()):
            if not any(read_manifest(r).imitated for r in group):
                groups[f"{name}, best checkpoint ({args.select})"] = run_units_of(
                    group, args.episodes, conditions, checkpoints=[best[str(r)] for r in group]
                )
    base = baseline_units_of(device, args.episodes, conditions, names=tuple(args.baselines))
    todo = {unit_key(u): u for units in [*groups.values(), base] for u in units}  # a best = final only once
    found = dict(zip(todo, run_rollouts(list(todo.values()), args.out, args.backend, args.address)))
    groups = {
        name: by_condition(units, [found[unit_key(u)] for u in units], conditions) for name, units in groups.items()
    }
    baselines = by_policy(base, [found[unit_key(u)] for u in base])
    return groups, baselines


@functools.cache
def config_of(r):  # each run's config.yaml, read once
    return yaml.safe_load((r / "config.yaml").read_text())


def device_of(r):
    return config_of(r)["env_kwargs"].get("device", "passive")


def imitated(r: Path) -> bool:  # a train.imitate run (DAgger on the expert), not PPO
    return read_manifest(r).imitated


def fine_tuned(r):  # PPO started from another run's weights (train.ppo --init)
    return read_manifest(r).kind == "finetune"


def warmed(r):  # its critic trained alone first (critic_warmup)
    return bool(config_of(r).get("hyperparams", {}).get("critic_warmup"))


def randomised(r):  # trained under domain randomisation (the robust presets); of the model too
    kwargs = read_manifest(r).env_kwargs
    if any(kwargs.get(k) for k in MODEL_SPREADS.values()):
        return ", randomised models" + (", observed" if kwargs.get("observe_model") else "")
    return ", randomised" if any(kwargs.get(k) for k in domain_randomisation(ENV_ID)) else ""


def variant(r):  # a velocity range other than its preset's; DAgger's teacher with foot placement
    config = config_of(r)
    scale = config["env_kwargs"].get("velocity_scale")
    preset = config.get("hyperparams", {}).get("env_kwargs", {}).get("velocity_scale")
    teacher = config.get("imitation", {}).get("teacher", "expert")
    return (f", velocity range {scale:g} rad/s" if scale not in (None, preset) else "") + (
        ", foot-placement teacher" if teacher == "adaptive_expert" else ""
    )


def group_name(kind: str, r: Path) -> str:
    """The table's name of run ``r`` of ``kind``: how it was trained (randomised, variant)."""
    return kind + randomised(r) + variant(r)


def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.study", description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=Path, nargs="*", default=[], help="PPO-from-scratch runs")
    ap.add_argument("--runs-residual", type=Path, nargs="*", default=[], help="residual-on-expert runs")
    ap.add_argument("--train", action="store_true", help="train the scratch runs first (--seeds, --timesteps)")
    ap.add_argument("--devices", nargs="+", default=["passive"], choices=["passive", "none"])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--timesteps", type=int, default=1_000_000)
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--conditions", nargs="+", default=list(CONDITIONS), choices=list(CONDITIONS))
    ap.add_argument("--baselines", nargs="*", default=list(BASELINES), choices=BASELINES, help="compared policies")
    ap.add_argument("--preset", default="scratch", help="the train.ppo preset of --train (e.g. robust)")
    ap.add_argument("--hyperparams", nargs="*", default=[], help="k=v overrides of the preset (--train)")
    ap.add_argument(
        "--select",
        choices=list(SELECTIONS),
        help="also evaluate each PPO run's best checkpoint, chosen by train.select on these conditions",
    )
    ap.add_argument("--select-episodes", type=int, default=5, help="episodes per candidate and condition of --select")
    add_unit_arguments(ap, "the trainings and the rollouts")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    start = time.perf_counter()
    args.out.mkdir(parents=True, exist_ok=True)
    runs = list(args.runs)
    if args.train:
        units = [
            {"preset": args.preset, "device": d, "seed": s, "timesteps": args.timesteps}
            | {"hyperparams": args.hyperparams}
            for d in args.devices
            for s in args.seeds
        ]
        trained = run_units(
            functools.partial(train_unit, runs_dir=str(args.out / "runs")),
            units,
            args.out,
            args.backend,
            args.address,
            lambda done, total, unit, result: print(f"[{done}/{total}] trained {result['run']}", flush=True),
        )
        runs += [Path(r["run"]) for r in trained]
    if not runs and not args.runs_residual:
        print("python -m train.study: error: no runs (give --runs or --train)", file=sys.stderr)
        return 2
    from baselines.ballistic.solver import solve_gait

    lines = ["# PPO against the optimum on ImpulsiveWalk-v0 (L = 0.5 m, T = 0.5 s)", ""]
    optimum, figures = {}, []
    conditions = {c: CONDITIONS[c] for c in args.conditions}
    for device in sorted({device_of(r) for r in runs + args.runs_residual}):
        optimum[device] = solve_gait(0.5, 0.5, device=device).W
        kinds = {
            "PPO from scratch": [r for r in runs if not imitated(r) and not fine_tuned(r)],
            "DAgger (imitates the expert)": [r for r in runs if imitated(r)],
            "PPO fine-tuned (--init)": [r for r in runs if fine_tuned(r) and not imitated(r) and not warmed(r)],
            "PPO fine-tuned (--init), critic warm-up": [r for r in runs if fine_tuned(r) and warmed(r)],
            "PPO residual": args.runs_residual,
        }
        members: dict[str, list[Path]] = {}
        for kind, group in kinds.items():
            for r in group:
                if device_of(r) == device:
                    members.setdefault(group_name(kind, r), []).append(r)
        print(f"device {device}: " + ", ".join(f"{len(g)} {n}" for n, g in members.items()), flush=True)
        groups, baselines = evaluate(members, device, conditions, args)
        figures.append(conditions_figure(groups, baselines, optimum[device], args.out / f"conditions_{device}.png"))
        lines += (
            table(device, optimum[device], groups, baselines)
            + [""]
            + aggregate_lines(groups, baselines.get("expert"))
            + [""]
        )
    ppo_runs = [r for r in runs if not imitated(r) and not fine_tuned(r)]  # the curves start from scratch
    figure = (
        learning_curves_figure(
            {
                f"scratch, {d}": [r for r in ppo_runs if device_of(r) == d]
                for d in optimum
                if any(device_of(r) == d for r in ppo_runs)
            },
            optimum,
            args.out / "learning_curves.png",
        )
        if ppo_runs
        else None
    )
    lines += NOTES + [
        f"Runs: {', '.join(r.name for r in runs + args.runs_residual)}.",
        f"Wall time of this command: {time.perf_counter() - start:.0f} s.",
        "",
    ]
    md = write_report(args.out, lines, figures + ([figure] if figure else []))
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
