"""Figures of Aoustin 2015's solver: Figs. 5-8 (joint angles), 9 (ZMP), 10 (loop wrenches) and
11-12 (the histograms of W^b and W^ad per distribution), on matplotlib's object API (no
global backend switch)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baselines.studies.tables import save_figure
from exo_envs.gait.assist import AssistMotion
from exo_envs.model.assist import JOINT_NAMES, AssistParameters
from exo_envs.model.assist.double_support import DISTRIBUTIONS


def joint_angle_figure(motion: AssistMotion, path: Path) -> Path:
    """Figs. 5-8: theta_1..theta_12 (deg) against t, three per panel."""
    fig = Figure(figsize=(10, 6.5))
    th = np.rad2deg(motion.joint_angles())
    titles = ("Fig. 5: stance leg", "Fig. 6: swing leg", "Fig. 7: device, stance side", "Fig. 8: device, swing side")
    for k, title in enumerate(titles):
        ax = fig.add_subplot(2, 2, k + 1)
        for j in range(3 * k, 3 * k + 3):
            ax.plot(motion.t, th[:, j], label=f"theta_{j + 1} {JOINT_NAMES[j]}")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("deg")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return save_figure(fig, path)


def zmp_and_wrench_figure(motion: AssistMotion, params: AssistParameters, path: Path) -> Path:
    """Fig. 9 (ZMP of the stance foot between heel and toe) and Fig. 10 (the loop wrenches)."""
    fig = Figure(figsize=(10, 3.8))
    ax = fig.add_subplot(1, 3, 1)
    ax.plot(motion.t, 1e3 * motion.zmp, color="k", label="ZMP")
    for v, name in ((-params.foot.heel, "heel"), (params.foot.toe, "toe")):
        ax.axhline(1e3 * v, color="tab:red", lw=1)
        ax.text(motion.t[-1], 1e3 * v, name, ha="right", va="bottom", fontsize=8, color="tab:red")
    ax.set(title="Fig. 9: ZMP from the ankle (mm)", xlabel="t (s)", ylabel="mm")
    ax.grid(alpha=0.3)
    for k, (cols, unit) in enumerate((((0, 1), "N"), ((2,), "N m"))):
        ax = fig.add_subplot(1, 3, 2 + k)
        for c in cols:
            name = ("f_x", "f_y", "m_z")[c]
            ax.plot(motion.t, motion.reaction[:, 3 + c], "--", label=f"{name} loop 1 (stance)")
            ax.plot(motion.t, motion.reaction[:, 6 + c], "-", label=f"{name} loop 2 (swing)")
        ax.set(title=f"Fig. 10: loop wrenches ({unit})", xlabel="t (s)", ylabel=unit)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    return save_figure(fig, path)


def histogram_figure(results: dict, path: Path) -> Path:
    """Figs. 11-12: W^b and W^ad stacked per distribution, minimising (17) and (19)."""
    fig = Figure(figsize=(11, 4.2))
    names = list(DISTRIBUTIONS)
    for k, (criterion, title) in enumerate(
        (("human", "Fig. 11: minimising W^b (17)"), ("total", "Fig. 12: minimising W^b + W^ad (19)"))
    ):
        ax = fig.add_subplot(1, 2, k + 1)
        Wb = np.array([results[d, criterion].W_b for d in names])
        Wad = np.array([results[d, criterion].W_ad for d in names])
        x = np.arange(len(names))
        ax.bar(x, Wb, color="tab:blue", label="W^b (human)")
        ax.bar(x, Wad, bottom=Wb, color="tab:orange", label="W^ad (device)")
        top = 3.0 * Wb.max()
        for xi, b, a in zip(x, Wb, Wad):
            if a + b > top:
                ax.text(xi, top * 0.97, f"{a + b:.0f}", ha="center", va="top", fontsize=7, rotation=90, color="w")
        ax.set_ylim(0, top)
        ax.axhline(results["none", criterion].W_b, color="k", ls=":", lw=1, label="biped unassisted")
        ax.set_xticks(x, names, rotation=35, ha="right", fontsize=8)
        ax.set(title=title, ylabel="J per step")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, axis="y")
    return save_figure(fig, path)


def stick_figure(motion: AssistMotion, tree, path: Path, frames: int = 6) -> Path:
    """Fig. 3-like: the biped (black) and the device (blue) along the step."""
    fig = Figure(figsize=(6, 4.2))
    ax = fig.add_subplot(1, 1, 1)
    for k, i in enumerate(np.linspace(0, len(motion.t) - 1, frames).astype(int)):
        x = motion.x[i]
        a = 0.3 + 0.7 * k / (frames - 1)
        pt = {n: tree.point(x, n) for n in tree.landmarks}
        for side, style in (("stance", "-"), ("swing", "--")):
            human = [pt[f"{side}_toe"], pt[f"{side}_heel"], pt[f"{side}_ankle"], pt[f"{side}_knee"], pt["hip"]]
            device = [pt[f"{side}_ankle"], pt[f"{side}_device_knee"], pt[f"{side}_seat_joint"]]
            ax.plot(*np.array(human).T, style, color="k", alpha=a, lw=1.5)
            ax.plot(*np.array(device).T, style, color="tab:blue", alpha=a, lw=2)
        ax.plot(*np.array([pt["stance_seat_joint"], pt["head"]]).T, color="k", alpha=a, lw=2)
    ax.axhline(0, color="0.5", lw=1)
    ax.set_aspect("equal")
    ax.set(title="The step: biped (black), device (blue)\nstance solid, swing dashed", xlabel="x (m)", ylabel="y (m)")
    return save_figure(fig, path)


BRANCH_JOINTS = (3, 4, 7, 10)
"""theta_4, theta_5 (swing hip, knee), theta_8, theta_11 (device knees): the joints whose
motion the text describes on the branch it walks (section 5.1)."""


def branch_figure(motions: dict[str, AssistMotion], tree, path: Path) -> Path:
    """Each branch's swing knee, device knees and swing hip (deg), and the heights of the
    swing foot's leg tip (the sole under the ankle) and heel above the ground (mm)."""
    fig = Figure(figsize=(11, 3.8))
    axes = fig.subplots(1, len(BRANCH_JOINTS) // 2 + 1)
    styles = {"straight": "-", "flexed": "--"}
    for name, m in motions.items():
        th = np.rad2deg(m.joint_angles())
        for k, j in enumerate(BRANCH_JOINTS):
            axes[k // 2].plot(m.t, th[:, j], styles[name], color=f"C{k}", label=f"theta_{j + 1} ({name})")
        for c, point in enumerate(("swing_sole", "swing_heel")):
            y = 1e3 * tree.point(m.x, point)[:, 1]
            axes[-1].plot(m.t, y, styles[name], color=f"C{c + 4}", label=f"{point.split('_')[1]} ({name})")
    for ax, title in zip(axes, ("swing hip and knee", "device knees", "swing foot over the ground")):
        ax.set(title=title, xlabel="t (s)", ylabel="mm" if ax is axes[-1] else "deg")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1].axhline(0.0, color="k", lw=1)
    return save_figure(fig, path)
