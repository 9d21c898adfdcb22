"""Steps survived against the reset noise on ImpulsiveWalk-v0 (passive device, exact engine):
the replanning expert (with and without foot placement) and each run, one line each.

    python -m train.noise_curve --runs policies/impulsive-walk-passive-* [--levels 0 0.01 0.02 0.03 0.05]
        [--episodes 10] --out DIR

Each level is a ``train.study`` condition ``reset_noise_scale`` = level (the start rates'
relative noise); each policy walks ``--episodes`` episodes (seeds 0, 1, ...) per level.
Written: ``noise_curve.png`` and ``noise_curve.md`` (steps survived of the episode's gait steps, and W per walked
step).
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from baselines.cli import OneLineParser, number
from baselines.studies.tables import publish, save_figure
from baselines.studies.units import add_unit_arguments

from .common import EPISODE_STEPS
from .study_units import baseline_units_of, by_condition, by_policy, run_rollouts, run_units_of

LEVELS = (0.0, 0.01, 0.02, 0.03, 0.05)
"""The reset noise levels (relative noise on the start rates)."""


def noise_figure(levels, curves: dict[str, list[float]], path: Path) -> Path:
    """Steps survived (of :data:`~train.common.EPISODE_STEPS`) against the reset noise, one line per policy."""
    fig = Figure(figsize=(9.0, 4.0))
    ax = fig.add_subplot(1, 1, 1)
    for (name, survived), marker in zip(curves.items(), "osD^v<>Ph"):
        ax.plot(levels, survived, marker=marker, label=name)
    ax.set(
        xlabel="reset noise (relative, on the start rates)",
        ylabel=f"steps survived (of {EPISODE_STEPS})",
        ylim=(0, EPISODE_STEPS + 1),
    )
    ax.set_title("ImpulsiveWalk-v0, passive device, exact engine")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return save_figure(fig, path)


def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m train.noise_curve", description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=Path, nargs="+", required=True)
    ap.add_argument("--levels", type=number("[0, 1]"), nargs="+", default=list(LEVELS))
    ap.add_argument("--episodes", type=number(">= 1", whole=True), default=10)
    add_unit_arguments(ap, "the rollouts")
    ap.add_argument("--out", type=Path, required=True, help="the table, the figure and each rollout (resumable)")
    args = ap.parse_args(argv)
    conditions = {f"noise {x:g}": {"reset_noise_scale": x} for x in args.levels}
    episodes = int(args.episodes)
    experts = {"expert": "expert (replanning)", "adaptive_expert": "expert with foot placement"}
    base = baseline_units_of("passive", episodes, conditions, names=tuple(experts))
    runs = run_units_of(args.runs, episodes, conditions)
    results = run_rollouts(base + runs, args.out, args.backend, args.address)
    per_expert = by_policy(base, results[: len(base)])
    found = {label: per_expert[name] for name, label in experts.items()}
    per_run = by_condition(runs, results[len(base) :], conditions)
    for i, run in enumerate(args.runs):
        found[run.name] = {c: per_run[c][i] for c in conditions}
    curves = {name: [per[c]["survived"] for c in conditions] for name, per in found.items()}
    figure = noise_figure(args.levels, curves, args.out / "noise_curve.png")
    lines = [
        f"# Steps survived (of {EPISODE_STEPS}) against the reset noise ({episodes} episodes per level)",
        "",
        "| policy | " + " | ".join(conditions) + " |",
        "| --- | " + " | ".join("---:" for _ in conditions) + " |",
    ]
    for name, per in found.items():
        cells = (f"{per[c]['survived']:.1f} ({per[c]['W']:.0f} J)" for c in conditions)
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", "In brackets: W per walked step.", "", f"![steps survived against the noise]({figure.name})"]
    publish("\n".join(lines) + "\n", args.out, "noise_curve.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
