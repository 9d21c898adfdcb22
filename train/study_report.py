"""The report of :mod:`train.study`: its table (W and the gap to the solver's optimum per
policy and condition, mean +- sd over runs), the run groups' IQMs with stratified bootstrap
intervals and probabilities of improvement, its figures, and ``study.md``/``study.html``."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baselines.studies.aggregate import iqm_interval, mean_sd, probability_of_improvement
from baselines.studies.tables import save_figure

from .common import EPISODE_STEPS

NOTES = [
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
]
"""The table's notes, after it."""


def aggregate_lines(groups: dict[str, dict], expert: dict | None = None) -> list[str]:
    """Each run group's steps survived (of the episode's :data:`EPISODE_STEPS`) over all conditions, as an IQM with
    its 95 % stratified bootstrap interval, and with the ``expert``'s summaries ({condition:
    summary}) its W over the expert's in the same condition (%), likewise (lines per group)."""
    out = []
    for name, per in groups.items():
        survived = _scores(per, "survived") / EPISODE_STEPS  # (runs, conditions)
        iqm, lo, hi = iqm_interval(survived)
        n = survived.shape[0]
        spread = f"[{lo:.2f}, {hi:.2f}] ({n} runs, 95 % stratified bootstrap)" if n > 1 else "(1 run: no interval)"
        out.append(
            f"- {name}: steps survived / {EPISODE_STEPS} over {survived.shape[1]} conditions, IQM {iqm:.2f} {spread}"
        )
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
        f"| solver's optimum | - | {optimum:.1f} | 0 | 0 | {EPISODE_STEPS} | 100 % | 0 |",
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


def write_report(out: Path, lines: list[str], figures: list[Path]) -> str:
    """``study.md`` (``lines`` and the ``figures`` below them) and ``study.html``; the Markdown."""
    md = "\n".join(lines + [f"![{f.stem.replace('_', ' ')}]({f.name})" for f in figures]) + "\n"
    (out / "study.md").write_text(md)
    (out / "study.html").write_text(
        f"<html><body><pre>{html.escape(md)}</pre>"
        + "".join(f'<img src="{f.name}" width="900">' for f in figures)
        + "</body></html>"
    )
    return md
