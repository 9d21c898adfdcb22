"""The evaluation report: ``report.md`` and ``report.html`` (the table of
:func:`train.metrics.summary` per policy) and their plots."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baselines.studies.tables import save_figure
from exo_envs.model.coordinates import JOINT_NAMES

from .metrics import ENERGY_SPLIT, summary


def write_report(
    out: Path, task: str, results: dict[str, dict], run: Path | None, env_name: str = "ImpulsiveWalk-v0"
) -> Path:
    """``task``: what the title says of the env's task (e.g. "device `passive`")."""
    out.mkdir(parents=True, exist_ok=True)
    rows = {k: summary(v) for k, v in results.items()}
    expert = rows.get("expert")
    split = [key for key in ENERGY_SPLIT if any(np.isfinite(r[key]) for r in rows.values())]
    lines = [
        f"# {env_name} evaluation, {task}",
        "",
        "| policy | mean W per walked step (J) | "
        + "".join(f"{key} (J) | " for key in split)
        + "gap to expert (J) | gap (%) | W of step 1 (J) | walked / all steps | admissible steps | "
        "steps survived per episode |",
        "|---" * (8 + len(split)) + "|",
    ]
    for name, r in rows.items():
        gap = (r["W"] - expert["W"], 100 * (r["W"] / expert["W"] - 1)) if expert else (np.nan, np.nan)
        lines.append(
            f"| {name} | {r['W']:.1f} | "
            + "".join(f"{r[key]:.1f} | " for key in split)
            + f"{gap[0]:.1f} | {gap[1]:.1f} | {r['W_first']:.1f} | "
            f"{r['walked']} / {r['steps']} | {100 * r['admissible']:.0f} % | {r['survived']:.1f} |"
        )
    plots = _plots(out, results, run)
    lines += [
        "",
        "W per walked step: mean over the steps that end in a touchdown (a fall's partial step is",
        "not a step of walking); the admissible rate counts every step. A policy that falls early is",
        "averaged over its first steps only, and the first step starts from the exact nominal state",
        "(the cheapest): compare it with the expert on 'W of step 1'.",
        "",
    ]
    lines += [f"![{p.stem}]({p.name})" for p in plots]
    lines += [f"![walk of {name}](video_{name}.gif)" for name in results if (out / f"video_{name}.gif").exists()]
    md = "\n".join(lines) + "\n"
    (out / "report.md").write_text(md)
    body = "".join(
        f"<p>{html.escape(line)}</p>"
        if not line.startswith("![")
        else f'<img src="{line[line.index("(") + 1 : -1]}" width="640">'
        for line in lines
        if line
    )
    (out / "report.html").write_text(f"<html><body><pre>{html.escape(md)}</pre>{body}</body></html>")
    return out / "report.md"


def _plots(out: Path, results: dict, run: Path | None) -> list[Path]:
    paths = []
    expert_W = summary(results["expert"])["W"] if "expert" in results else None
    if run is not None and (run / "learning_curve.csv").exists():
        data = np.atleast_2d(np.loadtxt(run / "learning_curve.csv", delimiter=",", skiprows=1))
        fig = Figure(figsize=(13, 3.5))
        ax = fig.subplots(1, 3)
        ax[0].plot(data[:, 0], data[:, 1], marker="o", label="PPO (deterministic)")
        if expert_W is not None:
            ax[0].axhline(expert_W, color="k", ls="--", label="expert")
        ax[0].set(xlabel="environment steps", ylabel="mean W per walked step (J)")
        ax[0].legend()
        ax[1].plot(data[:, 0], data[:, 2], marker="o")
        ax[1].set(
            xlabel="environment steps",
            ylabel="steps survived per episode",
            ylim=(0, 1.05 * max(1.0, float(data[:, 2].max()))),
        )  # from 0: a flat 20 reads as 20
        ax[2].plot(data[:, 0], 100 * data[:, 3], marker="o")
        ax[2].set(xlabel="environment steps", ylabel="admissible steps (%)", ylim=(-5, 105))
        paths.append(save_figure(fig, out / "learning_curve.png"))
    fig = Figure(figsize=(6, 3.5))
    ax = fig.subplots()
    for name, r in results.items():
        ep0 = [x["W"] for x in r["steps"] if x["episode"] == 0]
        ax.plot(range(1, len(ep0) + 1), ep0, marker="o", label=name)
    ax.set(xlabel="gait step (episode 1)", ylabel="W per step (J)")
    ax.legend()
    paths.append(save_figure(fig, out / "energy_per_step.png"))
    if not all(r["trace"]["t"] for r in results.values()):
        return paths
    fig = Figure(figsize=(8, 2.8 * len(results)))
    axes = fig.subplots(len(results), 1, squeeze=False)
    for ax, (name, r) in zip(axes[:, 0], results.items()):
        th = np.rad2deg(np.array(r["trace"]["theta"]))
        for j in range(5):
            ax.plot(r["trace"]["t"], th[:, j], label=JOINT_NAMES[j])
        ax.set(title=name, xlabel="t (s)", ylabel="joint angle (deg)")
    axes[0, 0].legend(fontsize=7, ncol=3)
    paths.append(save_figure(fig, out / "joint_angles.png"))
    if not all("impulses" in x for r in results.values() for x in r["steps"]):
        return paths
    fig = Figure(figsize=(8, 3.5))
    ax = fig.subplots()
    labels = ["I1-", "I2-", "I3-", "I4-", "I1+", "I2+", "I3+", "I4+"]
    width = 0.8 / max(1, len(results))
    for k, (name, r) in enumerate(results.items()):
        ep0 = np.array([x["impulses"] for x in r["steps"] if x["episode"] == 0])
        ax.bar(np.arange(8) + k * width, ep0.mean(0), width, label=name)
    ax.set_xticks(np.arange(8) + 0.4 - width / 2, labels)
    ax.set(
        ylabel="mean impulse, episode 1 (N m s)",
        title="impulses by joint (with the exoskeleton I1- and I4+ are the brakes)",
    )
    ax.legend()
    paths.append(save_figure(fig, out / "impulses.png"))
    return paths
