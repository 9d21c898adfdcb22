"""Figures of the reference solver: Figs. 10-12 (energy against T and L) and Figs. 7-8
(stick figures of the gait) of Aoustin & Formalskii 2017."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baselines.studies.tables import save_figure
from exo_envs.model.geometry import draw_stick_figure

from .solver import GaitSolution
from .sweep import FIXED_LENGTH, FIXED_PERIOD, SweepPoint

_STYLE = {
    "none": dict(ls="--", color="tab:red", label="biped alone"),
    "passive": dict(ls="-", color="tab:blue", label="with exoskeleton"),
}


def energy_figure(points: list[SweepPoint], path: Path, title: str = "") -> Path:
    """3 x 2 panels: W_ss, W_ds, W against T (L = 0.5 m) and against L (T = 0.45 s)."""
    fig = Figure(figsize=(9, 9.5))
    axes = fig.subplots(3, 2, sharex="col")
    for row, (attr, label) in enumerate((("W_ss", "W_ss (J)"), ("W_ds", "W_ds (J)"), ("W", "W (J)"))):
        for col, (series, xattr, xlabel) in enumerate(
            (("T", "step_period", f"T (s), L = {FIXED_LENGTH} m"), ("L", "step_length", f"L (m), T = {FIXED_PERIOD} s"))
        ):
            ax = axes[row, col]
            for device, style in _STYLE.items():
                pts = [p.solution for p in points if p.series == series and p.solution.model.device == device]
                xs = [getattr(s, xattr) for s in pts]
                ys = [getattr(s, attr) if s.converged else np.nan for s in pts]
                ax.plot(xs, ys, marker="o", ms=3, **style)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            if row == 2:
                ax.set_xlabel(xlabel)
    axes[0, 0].legend()
    fig.suptitle(title or "Energy per step (Aoustin & Formalskii 2017, Figs. 10-12)")
    return save_figure(fig, path, dpi=120)


def stick_figure(solutions: list[GaitSolution], path: Path, frames: int = 10) -> Path:
    """One row per solution: the ballistic step as a sequence of stick figures (Figs. 7-8)."""
    fig = Figure(figsize=(11, 3.2 * len(solutions)))
    axes = fig.subplots(len(solutions), 1, squeeze=False)
    for ax, sol in zip(axes[:, 0], solutions):
        idx = np.linspace(0, len(sol.motion.t) - 1, frames).astype(int)
        for k, i in enumerate(idx):
            draw_stick_figure(ax, sol.model, sol.motion.x[i], offset=0.45 * k)
            ax.text(0.45 * k + sol.motion.x[i, 5], -0.08, f"{sol.motion.t[i]:.2f} s", ha="center", fontsize=7)
        ax.axhline(0.0, color="0.4", lw=0.8)
        ax.set_aspect("equal")
        ax.set_ylim(-0.12, 1.9)
        ax.set_title(
            f"{'biped alone' if sol.model.device == 'none' else 'with exoskeleton'}: "
            f"L = {sol.step_length} m, T = {sol.step_period} s (x in m, frames shifted for clarity)"
        )
        ax.set_yticks([0, 0.5, 1.0, 1.5])
    return save_figure(fig, path, dpi=120)
