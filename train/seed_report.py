"""The seeds of a recipe as the field reports them (Agarwal et al., NeurIPS 2021, "Deep RL at
the edge of the statistical precipice"): per test condition the interquartile mean over seeds
with its 95 % stratified bootstrap interval, for each run's final model and for its
best-validated checkpoint; learning curves with interval bands; performance profiles.

    python -m train.seed_report --study results/scratch-study [--out DIR]

Reads a ``train.study`` folder (its ``points.jsonl``: the runs' and the expert's rollouts under
each test condition, and with ``--select`` each run's chosen checkpoint). Writes
``seeds.md`` (the table), ``seed_curves.png`` and ``seed_profiles.png``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baselines.cli import OneLineParser
from baselines.studies.aggregate import iqm_band, iqm_interval, stratified_picks, stratified_resamples
from baselines.studies.tables import save_figure

from .common import EPISODE_STEPS
from .manifest import read_manifest


def read_study(folder: Path) -> dict:
    """{"final": {condition: {run: summary}}, "selected": likewise, "expert": {condition:
    summary}, "runs": [run folders], "chosen": {run: checkpoint or None}} of a study folder."""
    points = [json.loads(line) for line in (folder / "points.jsonl").read_text().splitlines() if line.strip()]
    chosen = {p["unit"]["select"]: p["result"]["checkpoint"] for p in points if "select" in p["unit"]}
    trained = {p["result"]["run"] for p in points if "preset" in p["unit"]}
    runs = sorted(trained | {p["unit"]["run"] for p in points if "run" in p["unit"]} | set(chosen))
    out = {"final": {}, "selected": {}, "expert": {}, "runs": runs, "chosen": chosen}
    for p in points:
        unit, result = p["unit"], p["result"]
        if unit.get("policy") == "expert":
            out["expert"][unit["condition"]] = result
        elif "run" in unit and "condition" in unit:
            run, checkpoint = unit["run"], unit["checkpoint"]
            if checkpoint is None:
                out["final"].setdefault(unit["condition"], {})[run] = result
            if run in chosen and chosen[run] == checkpoint:
                out["selected"].setdefault(unit["condition"], {})[run] = result
    return out


def _interval(values: np.ndarray) -> tuple[float, float, float]:
    """IQM and its 95 % bootstrap interval over runs (one condition: the stratified bootstrap
    of :func:`baselines.studies.aggregate.iqm_interval` with one stratum)."""
    return iqm_interval(np.asarray(values, float)[:, None])


def _cell(values, fmt: str) -> str:
    values = np.asarray(values, float)
    if not np.all(np.isfinite(values)):
        finite = values[np.isfinite(values)]
        return f"{len(finite)} of {len(values)} runs walk" if len(finite) else "-"
    iqm, lo, hi = _interval(values)
    return f"{fmt.format(iqm)} [{fmt.format(lo)}, {fmt.format(hi)}]"


def table(study: dict) -> list[str]:
    """Per condition: steps survived and W over the expert's (%), IQM [95 % interval] over the
    runs, final and best-validated, beside the expert."""
    lines = [
        "| condition | expert: steps, W (J) | final: steps survived | final: W over the expert | "
        "best-validated: steps survived | best-validated: W over the expert |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for condition, expert in study["expert"].items():
        cells = [f"{expert['survived']:.1f}, {expert['W']:.1f}"]
        for kind in ("final", "selected"):
            per = study[kind].get(condition, {})
            survived = [s["survived"] for s in per.values()]
            over = [100 * (s["W"] / expert["W"] - 1) for s in per.values()]
            cells += [_cell(survived, "{:.1f}"), _cell(over, "{:+.1f} %")] if per else ["-", "-"]
        lines.append(f"| {condition} | " + " | ".join(cells) + " |")
    return lines


def curves_figure(runs: list[Path], expert_W: float, path: Path) -> Path:
    """The deterministic policy's W per walked step and steps survived during training (each
    run's learning_curve.csv): IQM over the runs, 95 % bootstrap band."""
    curves = [np.atleast_2d(np.loadtxt(Path(r) / "learning_curve.csv", delimiter=",", skiprows=1)) for r in runs]
    n = min(len(c) for c in curves)
    data = np.stack([c[:n] for c in curves])  # (runs, points, 4)
    x = data[0, :, 0]
    fig = Figure(figsize=(11, 3.6))
    rng = np.random.default_rng(0)
    for k, (col, label) in enumerate(((1, "W per walked step (J)"), (2, f"steps survived (of {EPISODE_STEPS})"))):
        ax = fig.add_subplot(1, 2, k + 1)
        mid, lo, hi = iqm_band(data[:, :, col], rng)
        ax.plot(x, mid, color="tab:blue", label=f"IQM of {len(runs)} seeds")
        ax.fill_between(x, lo, hi, color="tab:blue", alpha=0.25, lw=0, label="95 % bootstrap band")
        if col == 1:
            ax.axhline(expert_W, color="k", ls="--", lw=1, label=f"expert, nominal ({expert_W:.1f} J)")
            ax.set_ylim(0, 1600)
        ax.set(xlabel="env steps", ylabel=label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    imitated = all(read_manifest(Path(r)).imitated for r in runs)
    for ax in fig.axes:
        ax.set_xlabel("expert labels at each DAgger iteration (the first run's)" if imitated else "env steps")
    recipe = "DAgger on the expert" if imitated else "PPO"
    fig.suptitle(f"{recipe} during training: the deterministic policy on its training distribution")
    return save_figure(fig, path)


def profiles_figure(study: dict, path: Path) -> Path:
    """Performance profiles over every (run, test condition): the fraction whose steps survived
    reach tau, and whose W is within tau % of the expert's, with 95 % stratified bootstrap
    bands (runs resampled within each condition)."""
    fig = Figure(figsize=(11, 3.6))
    axes = [fig.add_subplot(1, 2, k + 1) for k in range(2)]
    rng = np.random.default_rng(0)
    conditions = list(study["expert"])
    for kind, color in (("final", "tab:blue"), ("selected", "tab:orange")):
        per = [study[kind].get(c, {}) for c in conditions]
        if not all(per):
            continue
        runs = sorted(per[0])
        survived = np.array([[p[r]["survived"] for p in per] for r in runs])  # (runs, conditions)
        over = np.array(
            [[100 * (p[r]["W"] / study["expert"][c]["W"] - 1) for p, c in zip(per, conditions)] for r in runs]
        )
        over = np.where(np.isfinite(over), over, np.inf)
        picks = stratified_picks(survived.shape, rng)  # one draw for both scores of the runs
        label = "final model" if kind == "final" else "best-validated checkpoint"
        for ax, scores, taus, above in (
            (axes[0], survived, np.linspace(0, EPISODE_STEPS, 81), True),
            (axes[1], over, np.linspace(0, 50, 101), False),
        ):
            resampled = stratified_resamples(scores, rng, picks)

            def share(s, taus=taus, above=above):  # fraction of (run, condition) meeting each tau
                hit = s[..., None] >= taus if above else s[..., None] <= taus
                return hit.reshape(*s.shape[:-2], -1, len(taus)).mean(-2)

            lo, hi = np.percentile(share(resampled), [2.5, 97.5], axis=0)
            ax.plot(taus, share(scores), color=color, label=f"{label} ({len(runs)} runs)")
            ax.fill_between(taus, lo, hi, color=color, alpha=0.2, lw=0)
    axes[0].set(xlabel=f"tau: steps survived (of {EPISODE_STEPS})", ylabel="fraction of (run, condition) >= tau")
    axes[1].set(xlabel="tau: W over the expert's in the same condition (%)", ylabel="fraction <= tau")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"Performance profiles over the {len(conditions)} test conditions (95 % stratified bootstrap bands)")
    return save_figure(fig, path)


def main(argv=None) -> int:
    ap = OneLineParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--study", type=Path, required=True, help="a train.study --out folder")
    ap.add_argument("--out", type=Path, default=None, help="where to write (default: the study folder)")
    args = ap.parse_args(argv)
    out = args.out or args.study
    out.mkdir(parents=True, exist_ok=True)
    study = read_study(args.study)
    if not study["expert"] or not study["final"]:
        print(f"{args.study}: no expert or run rollouts in points.jsonl", file=sys.stderr)
        return 2
    chosen = ", ".join(
        f"{Path(r).name.split('_s')[1].split('_')[0]}: {Path(c).stem.split('_')[2] if c else 'final'}"
        for r, c in study["chosen"].items()
    )
    curves = curves_figure(study["runs"], study["expert"]["exact"]["W"], out / "seed_curves.png")
    lines = [
        f"# {len(study['runs'])} seeds, IQM and 95 % stratified bootstrap intervals over the seeds",
        "",
        *table(study),
        "",
        f"Steps survived of {EPISODE_STEPS} and W per walked step, each run's mean over the study's episodes; "
        "IQM over the runs (the mean of the middle half), [95 % bootstrap interval]. Best-validated: the checkpoint "
        f"`train.select` ranks first on its validation conditions (seed: env steps): {chosen or 'none'}.",
        "",
        f"![learning curves]({curves.name})",
        f"![performance profiles]({profiles_figure(study, out / 'seed_profiles.png').name})",
    ]
    (out / "seeds.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
