"""BrakeWalk-v0's study: PPO runs under the three brake set-ups (``brakes`` = none, rule,
learned) against the expert and the impulsive optimum W of the same (L, T), with IQM and
95 % stratified-bootstrap intervals over seeds (:mod:`baselines.studies.aggregate`).

    python -m train.study_brake --runs RUN [RUN ...] --episodes 5 --out DIR [--backend ray]

Each run's evaluation and each expert's is a unit of :func:`baselines.studies.units.run_units`, stored
in ``--out`` as it ends: a rerun into the same ``--out`` evaluates only what is missing.

Each run is evaluated (deterministic policy, unseen seeds) in each of :data:`CONDITIONS` (or
``--conditions``): the time walked of the episode's ``max_gait_steps`` x T, the gait steps walked, the
human's J per walked gait step (its first excluded: it starts from the ballistic gait's state),
its J per metre over the whole walk, the mean step length and the speed held. Learned brakes
are recorded over the gait cycle: when each knee's brake is commanded locked.

Writes ``brake_study.csv``, ``brake_study.md``, ``brake_learning_curves.png`` and
``brake_locks.png`` into ``--out``; with ``--log RUN``, that run's nominal episode as an MCAP
file for Foxglove (``RUN``'s name ``.mcap``, :class:`exo_envs.wrappers.BrakeMcapRecorder`).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

from baselines.cli import OneLineParser, exit_on_error, number
from baselines.studies.aggregate import iqm_interval
from baselines.studies.tables import save_figure, write_csv
from baselines.studies.units import add_unit_arguments, run_units
from exo_envs import BRAKE_WALK

from .manifest import read_manifest
from .policies import RunPolicy, make_policy

CONDITIONS = {"nominal": {}, "reset noise 0.01": {"reset_noise_scale": 0.01}, "PyBullet 1 ms": {"engine": "pybullet"},
              "PyBullet 0.25 ms": {"engine": "pybullet", "substeps": 20}}  # fmt: skip
"""The evaluation conditions: kwargs over each run's own (its training randomisation stripped)."""
SETUPS = ("none", "rule", "learned")
"""The brake set-ups, in the order of the tables."""
PHASE_BINS = 20


def episode(policy, env, seed: int) -> dict:
    """One deterministic episode: its walk and, with learned brakes, the brakes' commands over
    the gait cycle (each walked step's control steps binned by their time over its duration)."""
    obs, _ = env.reset(seed=seed)
    u = env.unwrapped
    c = u.config
    energies, lengths, start_x, t, total = [], [], u.configuration[5], 0, 0.0
    locks = np.zeros((PHASE_BINS, 2))
    counts = np.zeros(PHASE_BINS)
    this_step = []  # (time in the step, brakes commanded locked) of the step under way
    while True:
        action = policy.predict(obs, deterministic=True)[0]
        time_in_step = u.state[1]
        obs, _, term, trunc, info = env.step(action)
        t += 1
        total += info["energy"]
        if info["touchdown"]:
            energies.append(info["step_energy"])
            lengths.append(info["step_length"])
            for tau, locked in this_step if len(energies) > 1 else ():  # the first step starts mid-gait
                b = min(int(tau / info["step_duration"] * PHASE_BINS), PHASE_BINS - 1)
                locks[b] += locked
                counts[b] += 1
            this_step = []
        elif c.brakes == "learned":  # a brake commanded locked is holding or slipping (mode != 0)
            this_step.append((time_in_step, u.brake_modes != 0))
        if term or trunc:
            break
    duration, distance = t / c.control_hz, u.configuration[5] - start_x
    return {
        "walked_s": duration,
        "of_s": c.max_steps / c.control_hz,
        "steps": len(energies),
        "J_per_step": float(np.mean(energies[1:])) if len(energies) > 1 else np.nan,
        "speed": float(distance / duration),
        "J_per_m": float(total / distance) if distance > 0.1 else np.nan,
        "step_length": float(np.mean(lengths)) if lengths else np.nan,
        "fell": bool(term),
        "locks": locks,
        "counts": counts,
    }


def evaluate(policy_of, kwargs: dict, episodes: int, wrap=lambda env: env, conditions=tuple(CONDITIONS)) -> dict:
    """Per condition (names of :data:`CONDITIONS`), the episodes of the policy made by
    ``policy_of(env)`` on ``wrap(env)`` (a residual run's action wrapper)."""
    out = {}
    for name in conditions:
        env = wrap(gym.make(BRAKE_WALK, **{**kwargs, **CONDITIONS[name]}))
        policy = policy_of(env)
        out[name] = [episode(policy, env, 10_000 + i) for i in range(episodes)]
    return out


def run_means(episodes: list[dict]) -> dict:
    """A run's means over its episodes (NaN where none has the entry)."""
    keys = ("walked_s", "steps", "step_length", "J_per_step", "J_per_m", "speed")
    values = {k: np.array([e[k] for e in episodes], float) for k in keys}
    return {k: float(np.nanmean(v)) if np.isfinite(v).any() else np.nan for k, v in values.items()} | {
        "fell": float(np.mean([e["fell"] for e in episodes]))
    }


def impulsive_optimum(kwargs: dict) -> float:
    """W = W_ss + W_ds of the ballistic gait at the env's (L, T) [AF17, eq. 42], J."""
    from baselines.ballistic.solver import solve_gait

    c = gym.make(BRAKE_WALK, **kwargs).unwrapped.config
    return float(solve_gait(c.step_length, c.step_period, device=c.device, payload_mass=c.payload_mass).W)


def _cell(values: list[float], digits: int) -> str:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if not len(v):
        return "-"
    if len(v) == 1:
        return f"{v[0]:.{digits}f}"
    m, lo, hi = iqm_interval(v[:, None])
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


RECIPES = ("scratch", "residual")
"""PPO's recipes: from scratch, or residual on the expert (``train.ppo --preset brake-residual``)."""


def report(groups: dict[tuple, list[dict]], experts: dict[str, dict], W: float, L: float, out: Path) -> list[str]:
    """The Markdown table (PPO: IQM [95 % CI] over seeds; the experts: means over episodes) and
    the CSV, for the conditions evaluated. ``groups``: (recipe, brakes) -> runs."""
    lines = [
        f"Impulsive optimum W of the same (L, T) [AF17, eq. 42]: {W:.1f} J per step of {L} m, {W / L:.0f} J/m.",
        "",
        "| brakes | policy | condition | seeds | time walked (s) | steps walked | step length (m) "
        "| J per walked step | J per metre | speed (m/s) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    rows = []
    keys = (("walked_s", 2), ("steps", 1), ("step_length", 3), ("J_per_step", 1), ("J_per_m", 0), ("speed", 3))
    for setup in SETUPS:
        for cond in CONDITIONS:
            if cond in experts.get(setup, {}):
                e = run_means(experts[setup][cond])
                lines.append(
                    f"| {setup} | expert | {cond} | - | " + " | ".join(f"{e[k]:.{d}f}" for k, d in keys) + " |"
                )
                rows.append({"brakes": setup, "policy": "expert", "condition": cond, "seed": "", **e})
            for recipe in RECIPES:
                runs = [r for r in groups.get((recipe, setup), []) if cond in r["episodes"]]
                if not runs:
                    continue
                per = [run_means(r["episodes"][cond]) for r in runs]
                cells = [_cell([p[k] for p in per], d) for k, d in keys]
                lines.append(f"| {setup} | PPO {recipe} | {cond} | {len(runs)} | " + " | ".join(cells) + " |")
                rows += [{"brakes": setup, "policy": f"PPO {recipe}", "condition": cond, "seed": r["seed"], **p}
                         for r, p in zip(runs, per)]  # fmt: skip
    write_csv(rows, out / "brake_study.csv")
    (out / "brake_study.md").write_text("\n".join(lines) + "\n")
    return lines


def learning_curves_figure(groups: dict[tuple, list[dict]], path: Path) -> Path:
    """Time walked per evaluation episode (its start drawn over the gait's step, as in training)
    against training steps, per recipe and set-up: each seed, and their mean."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(RECIPES), figsize=(10, 3.6), sharey=True)
    for ax, recipe in zip(axes, RECIPES):
        for color, setup in zip(("tab:gray", "tab:blue", "tab:orange"), SETUPS):
            runs, curves = groups.get((recipe, setup), []), []
            for r in runs:
                data = np.atleast_1d(np.genfromtxt(r["run"] / "learning_curve.csv", delimiter=",", names=True))
                curves.append(data)
                ax.plot(data["timesteps"] / 1e6, data["steps_survived"] / r["control_hz"], color=color, alpha=0.3)
            if curves:
                n = min(len(c) for c in curves)
                mean = np.mean([c["steps_survived"][:n] for c in curves], axis=0) / runs[0]["control_hz"]
                ax.plot(curves[0]["timesteps"][:n] / 1e6, mean, color=color, lw=2, marker="o" if n < 3 else None,
                        label=f"brakes {setup}")  # fmt: skip
        ax.set_xlabel("training steps (millions)")
        ax.set_title(f"PPO {recipe}")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        else:  # a recipe without runs
            ax.text(0.5, 0.5, "no runs", ha="center", va="center", transform=ax.transAxes, color="gray")
    axes[0].set_ylabel("time walked per episode (s)")
    fig.suptitle("BrakeWalk-v0: evaluation during training (each seed, and their mean)")
    save_figure(fig, path)
    plt.close(fig)
    return path


def locks_figure(runs: list[dict], path: Path) -> Path | None:
    """The share of control steps each knee's brake is commanded locked, over the gait cycle
    (phase = time since touchdown over the step's duration), per learned run; the paper's rule
    for reference."""
    if not runs:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    centers = (np.arange(PHASE_BINS) + 0.5) / PHASE_BINS
    fig, axes = plt.subplots(1, 2, figsize=(8, 3.8), sharey=True)
    for ax, k, name in zip(axes, (0, 1), ("stance knee", "swing knee")):
        ax.step(centers, np.full(PHASE_BINS, 1.0 - k), where="mid", color="k", ls="--", label="the paper's rule")
        for r in runs:
            eps = r["episodes"]["nominal"]
            locks, counts = sum(e["locks"] for e in eps), sum(e["counts"] for e in eps)
            share = np.where(counts > 0, locks[:, k] / np.maximum(counts, 1), np.nan)
            ax.plot(centers, share, marker="o", ms=3, label=f"PPO {r['recipe']}, seed {r['seed']}")
        ax.set_title(f"{name}'s brake")
        ax.set_xlabel("phase of the walked step (t / its duration)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("share of control steps locked")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=8)
    fig.subplots_adjust(bottom=0.32)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def evaluation_unit(unit: dict) -> dict:
    """A unit of :func:`baselines.studies.units.run_units`: :func:`evaluate` of a PPO ``run`` (its own
    kwargs) or of the ``expert`` under brakes ``setup``, ``episodes`` episodes per condition."""
    if "run" in unit:
        policy = RunPolicy(Path(unit["run"]))
        return evaluate(lambda env: policy, policy.task_kwargs, unit["episodes"], policy.wrap, unit["conditions"])
    return evaluate(lambda env: make_policy("expert", env), {"brakes": unit["setup"]}, unit["episodes"],
                    conditions=unit["conditions"])  # fmt: skip


@exit_on_error("python -m train.study_brake")
def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.study_brake", description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=Path, nargs="+", required=True, help="train.ppo run folders of BrakeWalk-v0")
    ap.add_argument("--episodes", type=number(">= 1", whole=True), default=5)
    ap.add_argument("--out", type=Path, required=True, help="the tables, figures and each evaluation (resumable)")
    ap.add_argument("--conditions", nargs="+", choices=tuple(CONDITIONS), default=list(CONDITIONS), metavar="NAME",
                    help=f"of {', '.join(repr(c) for c in CONDITIONS)} (all by default)")  # fmt: skip
    ap.add_argument("--log", type=Path, default=None, help="a run whose nominal episode to record (MCAP)")
    add_unit_arguments(ap, "the evaluations")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    members = []
    for run in args.runs:
        m = read_manifest(run)
        if m.env_id != BRAKE_WALK:
            raise ValueError(f"{run} trained {m.env_id}, not {BRAKE_WALK}")
        policy = RunPolicy(run)
        setup = gym.make(BRAKE_WALK, **policy.task_kwargs).unwrapped.config
        recipe = "scratch" if policy.config["hyperparams"].get("residual_scale") is None else "residual"
        print(f"{run.name}: PPO {recipe}, brakes {setup.brakes}, seed {m.seed}", flush=True)
        members.append((run, m, setup, recipe))
    each = {"episodes": args.episodes, "conditions": args.conditions}
    units = [{"run": str(run), "model": m.model_digest, **each} for run, m, _, _ in members]
    units += [{"setup": s, **each} for s in ("none", "rule")]

    def said(k, n, unit, _):
        print(f"[{k}/{n}] evaluated {unit.get('run', 'the expert, brakes ' + unit.get('setup', ''))}", flush=True)

    done = run_units(evaluation_unit, units, args.out, args.backend, args.address, said, store="pickle")
    groups: dict[tuple, list[dict]] = {}
    for (run, m, setup, recipe), episodes in zip(members, done):
        groups.setdefault((recipe, setup.brakes), []).append(
            {"run": run, "seed": m.seed, "control_hz": setup.control_hz, "recipe": recipe, "episodes": episodes}
        )
    experts = dict(zip(("none", "rule"), done[len(members) :]))
    W = impulsive_optimum({})
    for line in report(groups, experts, W, gym.make(BRAKE_WALK).unwrapped.config.step_length, args.out):
        print(line)
    learning_curves_figure(groups, args.out / "brake_learning_curves.png")
    locks_figure(groups.get(("residual", "learned"), []) + groups.get(("scratch", "learned"), []),
                 args.out / "brake_locks.png")  # fmt: skip
    if args.log is not None:
        print(record(args.log, args.out / f"{args.log.name}.mcap"))
    return 0


def record(run: Path, path: Path) -> Path:
    """The run's nominal episode (seed 10 000) as an MCAP log."""
    from exo_envs.wrappers import BrakeMcapRecorder

    policy = RunPolicy(run)
    env = BrakeMcapRecorder(policy.wrap(gym.make(BRAKE_WALK, **policy.task_kwargs)), path)
    episode(policy, env, 10_000)
    env.close()
    return path


if __name__ == "__main__":
    raise SystemExit(main())
