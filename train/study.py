"""The RL-against-optimum study of ImpulsiveWalk-v0: PPO runs over seeds (mean +- sd), the
experts, zero and random policies and the solver's optimum, each on the exact engine,
under reset noise and on PyBullet (sim-to-sim).

    python -m train.study --runs runs/A runs/B runs/C [--runs-residual runs/R] --out results/study
    python -m train.study --train --seeds 0 1 2 --timesteps 1000000 --out results/study   # trains first
        [--backend ray [--address auto]]

Each (device, seed) training of ``--train``, each checkpoint selection and each rollout (a
policy under a condition) is a unit of :func:`baselines.units.run_units`: serially or on Ray,
recorded in ``--out``'s ``points.jsonl`` as it finishes, so a rerun into the same ``--out``
computes only what is missing (a unit killed midway starts again).

Writes ``study.md``/``study.html`` (the table, with the gap to the solver's optimum) and
``learning_curves.png`` (the deterministic policies' curves, mean +- sd over seeds).
"""

from __future__ import annotations

import functools
import html
import sys
import time
from pathlib import Path

import numpy as np
import yaml
from matplotlib.figure import Figure

from baselines.cli import OneLineParser
from baselines.units import BACKENDS, run_units, unit_key
from exo_envs.envs.impulsive_walk_config import MODEL_SPREADS

from .aggregate import iqm_interval, mean_sd, probability_of_improvement
from .common import ENV_ID, EPISODE_STEPS, parse_kv
from .manifest import model_digest, read_manifest
from .metrics import run_episodes, summary
from .policies import RunPolicy, domain_randomisation, make_policy
from .report import save_figure
from .select import SELECTIONS, choose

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
BASELINES = ("expert", "adaptive_expert", "linear_expert", "zero", "random")


def rollout_unit(unit: dict) -> dict:
    """One rollout of a study, a unit of :func:`baselines.units.run_units`: a PPO run (``run``,
    at ``checkpoint``; None: its final model; its own env) or a baseline ``policy`` (on
    ``env``, ImpulsiveWalk-v0 if not given), ``episodes`` episodes of the env with the
    condition's ``kwargs``; their :func:`train.metrics.summary`."""
    import gymnasium as gym

    if "run" in unit:
        pol = RunPolicy(Path(unit["run"]), None if unit["checkpoint"] is None else Path(unit["checkpoint"]))
        env = pol.wrap(gym.make(pol.config["env_id"], **{**pol.task_kwargs, **unit["kwargs"]}))
    else:
        env = gym.make(unit.get("env", ENV_ID), **unit["kwargs"])
        pol = make_policy(unit["policy"], env)
    try:
        return summary(run_episodes(env, pol, unit["episodes"], unit["seed"], unit.get("policy", ""), verbose=False))
    finally:
        env.close()


def select_unit(unit: dict) -> dict:
    """The checkpoint of the run ``select`` that :func:`train.select.choose` ranks first on the
    conditions ``on`` (with its validation scores), a unit of :func:`baselines.units.run_units`."""
    best = choose(Path(unit["select"]), SELECTIONS[unit["on"]], unit["episodes"])[0]
    return {
        "checkpoint": None if best["checkpoint"] is None else str(best["checkpoint"]),
        **{key: best[key] for key in ("env_steps", "survived", "cost")},
    }


def run_rollouts(units: list[dict], out: Path, backend: str = "serial", address=None, progress=print) -> list[dict]:
    """The summaries of the rollout units, serially or on Ray, each stored in ``out`` as it
    ends (a rerun into ``out`` rolls out only the missing ones)."""

    def said(done, total, unit, s):
        name = Path(unit["run"]).name if "run" in unit else unit["policy"]
        at = f" at {Path(unit['checkpoint']).stem}" if unit.get("checkpoint") else ""
        progress(f"  [{done}/{total}] {name}{at} {unit['condition']}: W {s['W']:.1f} J, survived {s['survived']:.1f}")

    return run_units(rollout_unit, units, out, backend, address, said)


def run_units_of(runs: list[Path], episodes: int, conditions: dict, seed: int = 0, checkpoints=None) -> list[dict]:
    """The rollout units of each run (at its checkpoint; None: its final model) under each
    condition, run by run."""
    return [
        {"run": str(run), "checkpoint": None if ck is None else str(ck), "condition": c, "kwargs": extra}
        | {"episodes": episodes, "seed": seed, "model": model_digest(run, ck)}
        for run, ck in zip(runs, checkpoints or [None] * len(runs))
        for c, extra in conditions.items()
    ]


def baseline_units_of(device: str, episodes: int, conditions: dict, seed: int = 0, names=BASELINES) -> list[dict]:
    """The rollout units of the experts, zero and random (impulse actions) under each condition
    (zero and random on the exact task only, 3 episodes; the linear expert not on PyBullet: it
    linearises the exact engine's flow)."""
    return [
        {"policy": name, "condition": c, "kwargs": {"device": device, **extra}, "seed": seed}
        | {"episodes": episodes if name not in ("zero", "random") else 3}
        for name in names
        for c, extra in conditions.items()
        if not (name in ("zero", "random") and c != "exact")
        and not (name == "linear_expert" and extra.get("engine") == "pybullet")
    ]


def by_condition(units: list[dict], results: list[dict], conditions) -> dict:
    """{condition: [summary per run, in the units' order]}."""
    out = {c: [] for c in conditions}
    for unit, result in zip(units, results):
        out[unit["condition"]].append(result)
    return out


def by_policy(units: list[dict], results: list[dict]) -> dict:
    """{policy: {condition: summary}} of baseline units."""
    out = {}
    for unit, result in zip(units, results):
        out.setdefault(unit["policy"], {})[unit["condition"]] = result
    return out


def aggregate_lines(groups: dict[str, dict], expert: dict | None = None) -> list[str]:
    """Each run group's steps survived (of the episode's 20) over all conditions, as an IQM with
    its 95 % stratified bootstrap interval, and with the ``expert``'s summaries ({condition:
    summary}) its W over the expert's in the same condition (%), likewise (lines per group)."""
    out = []
    for name, per in groups.items():
        survived = _scores(per, "survived") / 20  # (runs, conditions)
        iqm, lo, hi = iqm_interval(survived)
        n = survived.shape[0]
        spread = f"[{lo:.2f}, {hi:.2f}] ({n} runs, 95 % stratified bootstrap)" if n > 1 else "(1 run: no interval)"
        out.append(f"- {name}: steps survived / 20 over {survived.shape[1]} conditions, IQM {iqm:.2f} {spread}")
        if expert is not None and all(c in expert for c in per):
            ratio = 100 * (-_scores(per, "W") / np.array([expert[c]["W"] for c in per]) - 1)
            iqm, lo, hi = iqm_interval(ratio)
            spread = f"[{lo:.1f}, {hi:.1f}]" if n > 1 else "(1 run: no interval)"
            out.append(f"- {name}: W over the expert's in the same condition, IQM {iqm:+.1f} % {spread}")
    names = list(groups)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            for what, key in (("steps survived", "survived"), ("W, less is better", "W")):
                x, y = (_scores(groups[g], key) for g in (a, b))
                p, lo, hi = probability_of_improvement(x, y)
                spread = f"[{lo:.2f}, {hi:.2f}]" if len(x) > 1 or len(y) > 1 else "(1 run each: no interval)"
                out.append(f"- P({a} > {b}) in {what}: {p:.2f} {spread}")
    return out


def _scores(per: dict, key: str) -> np.ndarray:
    """(runs, conditions) scores of a group, higher better: steps survived, or -W (a run that
    walks no step scores below every walking one)."""
    v = np.array([[s[key] for s in runs] for runs in per.values()], float).T
    return v if key == "survived" else -np.where(np.isnan(v), np.inf, v)


def table(device: str, optimum: float, groups: dict[str, dict], baselines: dict) -> list[str]:
    lines = [
        f"### device `{device}`: solver optimum W = {optimum:.1f} J per step",
        "",
        "| policy | condition | W per walked step (J) | gap to the optimum (J) | gap (%) "
        f"| steps survived (of {EPISODE_STEPS}) | admissible | off the task (J) |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |",
        f"| solver's optimum | - | {optimum:.1f} | 0 | 0 | 20 | 100 % | 0 |",
    ]
    rows = [(name, cond, vals) for name, per in groups.items() for cond, vals in per.items()]
    rows += [(name, cond, [s]) for name, per in baselines.items() for cond, s in per.items()]
    for name, cond, vals in rows:
        W = np.array([v["W"] for v in vals])
        gap = [{"g": w - optimum, "p": 100 * (w / optimum - 1)} for w in W]
        lines.append(
            f"| {name} | {cond} | {mean_sd(vals, 'W')} | {mean_sd(gap, 'g')} | {mean_sd(gap, 'p')} | "
            f"{mean_sd(vals, 'survived')} | {mean_sd(vals, 'admissible', 100, 0)} % | {mean_sd(vals, 'off_task')} |"
        )
    return lines


def learning_curves_figure(groups: dict[str, list[Path]], optimum: dict[str, float], path: Path) -> Path:
    fig = Figure(figsize=(13, 3.6))
    axes = [fig.add_subplot(1, 3, k + 1) for k in range(3)]
    for (label, runs), color in zip(groups.items(), ("tab:blue", "tab:orange", "tab:green", "tab:red")):
        curves = [np.atleast_2d(np.loadtxt(r / "learning_curve.csv", delimiter=",", skiprows=1)) for r in runs]
        n = min(len(c) for c in curves)
        data = np.stack([c[:n] for c in curves])  # (seeds, points, 4)
        x = data[0, :, 0]
        for ax, col, scale in zip(axes, (1, 2, 3), (1, 1, 100)):
            m, s = np.nanmean(data[:, :, col], 0) * scale, np.nanstd(data[:, :, col], 0) * scale
            ax.plot(x, m, color=color, label=f"{label} ({len(runs)} seeds)")
            ax.fill_between(x, m - s, m + s, color=color, alpha=0.2, lw=0)
    for device, W in optimum.items():
        axes[0].axhline(W, color="k", ls="--", lw=1, label=f"solver optimum ({device})")
    axes[0].set(xlabel="env steps", ylabel="mean W per walked step (J)", ylim=(0, 1600))
    axes[1].set(xlabel="env steps", ylabel=f"steps survived (of {EPISODE_STEPS})")
    axes[2].set(xlabel="env steps", ylabel="admissible steps (%)", ylim=(-5, 105))
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("PPO from scratch: the deterministic policy during training (mean +- sd over seeds)")
    return save_figure(fig, path)


def conditions_figure(groups: dict[str, dict], baselines: dict[str, dict], optimum: float, path: Path) -> Path:
    """Each group's steps survived and W per walked step under each condition: bars of the
    mean over its runs, a dot per run; W against the expert's in the same condition (against
    the solver's optimum if the expert was not rolled out)."""
    conditions = list(next(iter(groups.values())))
    expert = baselines.get("expert")
    fig = Figure(figsize=(15, 6.4))
    axes = [fig.add_subplot(2, 1, k + 1) for k in range(2)]
    shown = {**groups, **({"expert (replanning)": {c: [expert[c]] for c in conditions}} if expert else {})}
    width = 0.8 / len(shown)
    x = np.arange(len(conditions))
    for k, (name, per) in enumerate(shown.items()):
        pos = x - 0.4 + (k + 0.5) * width
        for ax, key in zip(axes, ("survived", "W")):
            values = []
            for c in conditions:
                v = np.array([r[key] for r in per[c]], float)
                if key == "W":
                    ref = expert[c]["W"] if expert else optimum
                    v = 100 * (v / ref - 1)
                values.append(v)
            ax.bar(pos, [np.nanmean(v) if np.any(np.isfinite(v)) else 0 for v in values], width, label=name)
            for p, v in zip(pos, values):
                ax.plot(np.full(len(v), p), v, "k.", ms=3)
    axes[0].set(ylabel=f"steps survived (of {EPISODE_STEPS})", ylim=(0, EPISODE_STEPS + 1))
    axes[1].set(ylabel=f"W per walked step, % over the {'expert' if expert else 'optimum'}")
    axes[1].axhline(0, color="k", lw=0.8)
    for ax in axes:
        ax.set_xticks(x, [c.replace(" ", "\n", 1) for c in conditions], fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle("ImpulsiveWalk-v0, test conditions: bars the mean over a group's runs, dots each run")
    return save_figure(fig, path)


def train_unit(unit: dict, runs_dir: str) -> dict:
    """One training of ``--train`` (a unit of :func:`baselines.units.run_units`): the preset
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
    ap.add_argument(
        "--backend", default="serial", choices=list(BACKENDS), help="where the trainings and the rollouts run"
    )
    ap.add_argument("--address", default=None, help="join a Ray cluster ('auto' or host:port)")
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

    @functools.cache
    def config_of(r):  # each run's config.yaml, read once
        return yaml.safe_load((r / "config.yaml").read_text())

    def device_of(r):
        return config_of(r)["env_kwargs"].get("device", "passive")

    def imitated(r):  # a train.imitate run (DAgger on the expert), not PPO
        return read_manifest(r).imitated

    def fine_tuned(r):  # PPO started from another run's weights (train.ppo --init)
        return read_manifest(r).kind == "finetune"

    def warmed(r):  # its critic trained alone first (critic_warmup)
        return bool(config_of(r).get("hyperparams", {}).get("critic_warmup"))

    def randomised(r):  # trained under domain randomisation (the robust presets); of the model too
        kwargs = config_of(r)["env_kwargs"]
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
                    members.setdefault(kind + randomised(r) + variant(r), []).append(r)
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
    lines += [
        "W per walked step: mean over the steps that end in a touchdown; +- is the sd over seeds.",
        "Off the task: the reward's penalty and target terms per walked step (J; e.g. 100 J per 0.1 mm of the swing "
        "sole's height at touchdown): a policy off the task can walk for less W than the optimum.",
        "PPO from scratch: the `scratch` preset (velocity actions, relative observations, no expert).",
        "Randomised: trained under domain randomisation (reset noise, per-step noise or drift; the `robust` preset).",
        "Randomised models: also each episode's payload, link masses and step length (the `*_spread` kwargs); "
        "observed: that model in the observation (`observe_model`).",
        "Best checkpoint: the one `train.select` ranks first on its conditions (never the test set).",
        "P(A > B): the probability of improvement of A over B, a 95 % stratified bootstrap interval.",
        "DAgger: `train.imitate`, the expert's actions fitted into the same network.",
        "Baselines (impulse actions): expert, the replanning expert; adaptive_expert, the same with foot placement "
        "(the step may end shorter or longer, `baselines.expert.FOOT_PLACEMENT`); linear_expert, its linearisation.",
        "PPO fine-tuned: `train.ppo --init RUN`, PPO started from another run's weights; critic warm-up: "
        "its value function trained alone first (`critic_warmup`).",
        f"Runs: {', '.join(r.name for r in runs + args.runs_residual)}.",
        f"Wall time of this command: {time.perf_counter() - start:.0f} s.",
        "",
    ]
    figures += [figure] if figure else []
    lines += [f"![{f.stem.replace('_', ' ')}]({f.name})" for f in figures]
    md = "\n".join(lines) + "\n"
    (args.out / "study.md").write_text(md)
    (args.out / "study.html").write_text(
        f"<html><body><pre>{html.escape(md)}</pre>"
        + "".join(f'<img src="{f.name}" width="900">' for f in figures)
        + "</body></html>"
    )
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
