"""Soliman et al.'s figures: Figs. 4-5 (COM x and y: position, velocity, acceleration, with the
footprints), Fig. 6 (desired against actual COM), Fig. 7 (ZMP against the support
polygon), Fig. 8 (torso roll); matplotlib's object API."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baselines.studies.tables import save_figure
from exo_envs.gait.zmp import ZMPGait


def _shade_dsp(ax, gait: ZMPGait, duration: float):
    for k in range(int(duration / gait.period) + 1):
        a = k * gait.period + gait.t_s
        if a < duration:
            ax.axvspan(a, min(a + gait.t_d, duration), color="0.9", lw=0)


def com_figure(gait: ZMPGait, plan, path: Path, duration: float) -> Path:
    """Figs. 4-5: planned COM x and y (position, velocity, acceleration) and the feet."""
    fig = Figure(figsize=(11, 7))
    t = plan.t
    for col, (axis, name) in enumerate(((0, "x"), (1, "y"))):
        for row, label in enumerate(("position (m)", "velocity (m/s)", "acceleration (m/s^2)")):
            ax = fig.add_subplot(3, 2, 2 * row + col + 1)
            _shade_dsp(ax, gait, duration)
            ax.plot(t, plan.com_des[:, axis, row], color="tab:red", label=f"COM {name}")
            if row == 0:
                zmp = np.array([gait.zmp(tt) for tt in t])
                ax.plot(t, zmp[:, axis], color="k", lw=0.8, label="ZMP reference")
            ax.set(ylabel=label)
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(f"Fig. {4 + col}: {name}-axis COM (DSP shaded)")
                ax.legend(fontsize=7)
            if row == 2:
                ax.set_xlabel("t (s)")
    return save_figure(fig, path)


def tracking_figure(gait: ZMPGait, plan, walk, path: Path) -> Path:
    """Figs. 6-8: COM desired / IK / PyBullet; measured ZMP against the feet; torso roll."""
    fig = Figure(figsize=(12, 7.5))
    ax = fig.add_subplot(2, 2, 1)
    ax.plot(plan.com_des[:, 0, 0], plan.com_des[:, 1, 0], color="k", label="desired")
    ax.plot(plan.com_ik[:, 0], plan.com_ik[:, 1], color="tab:blue", label="IK")
    ax.plot(walk.com[:, 0], walk.com[:, 1], color="tab:red", label="PyBullet")
    ax.set(title="Fig. 6: COM in the x-y plane", xlabel="x (m)", ylabel="y (m)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    for k, (axis, name) in enumerate(((0, "x"), (1, "y"))):
        ax = fig.add_subplot(2, 2, 2 + k)
        for side, color in (("left", "tab:blue"), ("right", "k")):
            sole = walk.feet[side][:, axis]
            half = gait_half_extent(plan, axis)
            ax.fill_between(walk.t, sole + half[0], sole + half[1], color=color, alpha=0.15, lw=0, label=f"{side} foot")
        ax.plot(walk.t, walk.zmp[:, axis], color="tab:red", lw=1, label="measured ZMP")
        ax.plot(plan.t, plan.zmp_des[:, axis], color="k", ls=":", lw=1, label="reference ZMP")
        ax.set(title=f"Fig. 7{'ab'[k]}: {name} ZMP and the feet", xlabel="t (s)", ylabel=f"{name} (m)")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    ax = fig.add_subplot(2, 2, 4)
    ax.plot(plan.t, plan.torso_roll_ik, color="tab:blue", label="IK plan")
    ax.plot(walk.t, walk.torso_roll, color="tab:red", label="PyBullet")
    ax.axhline(14.1, color="k", ls=":", lw=1, label="paper: +-14.1 deg")
    ax.axhline(-14.1, color="k", ls=":", lw=1)
    ax.set(title="Fig. 8: torso roll", xlabel="t (s)", ylabel="deg")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def gait_half_extent(plan, axis: int):
    """The sole's extent around the sole point under the ankle along x (heel, toe) or y."""
    p = plan.params
    return (-p.heel, p.foot_length - p.heel) if axis == 0 else (-p.foot_width / 2, p.foot_width / 2)


def push_figure(pushes: dict, path: Path) -> Path:
    """The largest push survived (N s) at each phase: one panel per direction, one bar per
    controller (``pushes``: {controller label: {direction: {phase: N s}}})."""
    directions = list(next(iter(pushes.values())))
    phases = list(next(iter(next(iter(pushes.values())).values())))
    fig = Figure(figsize=(4.2 * len(directions), 4.3))
    width = 0.8 / len(pushes)
    for j, direction in enumerate(directions):
        ax = fig.add_subplot(1, len(directions), j + 1)
        for k, (label, per) in enumerate(pushes.items()):
            ax.bar(np.arange(len(phases)) + k * width, [per[direction][p] for p in phases], width, label=label)
        ax.set_xticks(
            np.arange(len(phases)) + width * (len(pushes) - 1) / 2, [p.replace(" support", "\nsupport") for p in phases]
        )
        ax.set(title=f"push {direction}", ylabel="largest push survived (N s)" if j == 0 else None)
        ax.grid(alpha=0.3, axis="y")
    handles, labels = fig.axes[0].get_legend_handles_labels()
    rows = (len(labels) + 1) // 2
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, frameon=False, bbox_to_anchor=(0.5, 0.0))
    fig.suptitle("Soliman et al.: 0.1 s pelvis pushes in the second step (PyBullet)")
    return save_figure(fig, path, rect=(0, 0.05 + 0.04 * rows, 1, 1))


def push_response_figure(walks: dict, labels: dict, push, at: float, gait: ZMPGait, path: Path) -> Path:
    """The lateral COM, capture point (DCM) and the soles on the ground against time under one
    push, one panel per controller; the foot's width shaded around each sole in contact."""
    fig = Figure(figsize=(11, 3.8))
    for j, (name, walk) in enumerate(walks.items()):
        ax = fig.add_subplot(1, len(walks), j + 1)
        t = walk.t - walk.t[0]
        for side, colour in (("left", "tab:green"), ("right", "tab:purple")):
            y = 1e3 * walk.feet[side][:, 1]
            down = walk.feet[side][:, 2] < 2e-3  # the sole on the ground
            ax.fill_between(t, y - 30, y + 30, where=down, color=colour, alpha=0.15, lw=0, label=f"{side} sole (60 mm)")
        ax.plot(t, 1e3 * walk.com[:, 1], color="k", lw=1.2, label="COM")
        ax.plot(t, 1e3 * walk.dcm[:, 1], color="tab:red", lw=1.0, label="capture point (DCM)")
        ax.axvspan(at, at + 0.1, color="tab:orange", alpha=0.4, label=f"push {push[1]:g} N s")
        end = "fell" if walk.fell else "walks on"
        ax.set(xlabel="time (s)", ylim=(-150, 150))
        ax.set_title(textwrap.fill(f"{labels[name]}: {end}", 60), fontsize=9)
        ax.set_ylabel("lateral position (mm)" if j == 0 else None)
        ax.grid(alpha=0.3)
    fig.axes[0].legend(fontsize=7, loc="lower left")
    return save_figure(fig, path)
