"""Joint positions of the planar biped (for drawing, logging and ground checks)."""

from __future__ import annotations

import numpy as np

from .coordinates import link_direction
from .parameters import BipedModel


def joint_positions(model: BipedModel, x: np.ndarray) -> dict[str, np.ndarray]:
    """Positions (..., 2) of ankle_1, knee_1, hip, knee_2, ankle_2 and the trunk's top
    (head) for paper coordinates ``x``; leg 1 is the stance leg."""
    x = np.asarray(x)
    e = link_direction(x[..., :5])  # (..., 5, 2)
    ls, lt, lT = model.shin.length, model.thigh.length, model.trunk.length
    hip = x[..., 5:7]
    knee1, knee2 = hip - lt * e[..., 1, :], hip - lt * e[..., 2, :]
    return {
        "ankle_1": knee1 - ls * e[..., 0, :],
        "knee_1": knee1,
        "hip": hip,
        "knee_2": knee2,
        "ankle_2": knee2 - ls * e[..., 3, :],
        "head": hip + lT * e[..., 4, :],
    }


def stance_state(model: BipedModel, q: np.ndarray, dq: np.ndarray, stance_ankle_x: float = 0.0):
    """Paper coordinates x, xdot (..., 7) from the angles q and rates dq (..., 5): the hip
    where the stance leg puts it, its ankle at rest at (stance_ankle_x, l_y) (eq. 12)."""
    ls, lt = model.shin.length, model.thigh.length
    c, s = np.cos(q[..., :2]), np.sin(q[..., :2])
    hip = np.stack(
        [stance_ankle_x - ls * s[..., 0] - lt * s[..., 1], model.foot.ankle_height + ls * c[..., 0] + lt * c[..., 1]],
        -1,
    )
    hip_rate = np.stack(
        [
            -ls * c[..., 0] * dq[..., 0] - lt * c[..., 1] * dq[..., 1],
            -ls * s[..., 0] * dq[..., 0] - lt * s[..., 1] * dq[..., 1],
        ],
        -1,
    )
    return np.concatenate([q, hip], axis=-1), np.concatenate([dq, hip_rate], axis=-1)


STICK_FIGURE_STYLES = (dict(ls="-", color="tab:blue"), dict(ls="--", color="tab:orange"), dict(ls="-", color="k"))
"""Line styles of :func:`stick_figure_lines`' polylines: stance leg solid, swing leg dashed, trunk."""


def stick_figure_lines(model: BipedModel, x: np.ndarray) -> list[np.ndarray]:
    """The stick figure of configuration ``x`` (as in Figs. 3, 7, 8 of Aoustin & Formalskii 2017) as three
    polylines (n, 2): the stance leg from toe to hip, the swing leg likewise (each foot a sole
    at ankle height below the ankle), the trunk."""
    p = joint_positions(model, x)
    ly, lf, toe = model.foot.ankle_height, model.foot.heel, model.foot.toe

    def leg(i):
        ankle = p[f"ankle_{i}"]
        sole = ankle[1] - ly
        return np.array(
            [[ankle[0] + toe + 0.03, sole], [ankle[0] - lf, sole], [ankle[0], sole], ankle, p[f"knee_{i}"], p["hip"]]
        )

    return [leg(1), leg(2), np.array([p["hip"], p["head"]])]


def draw_stick_figure(ax, model: BipedModel, x: np.ndarray, offset: float = 0.0, alpha: float = 1.0):
    """Draw :func:`stick_figure_lines` of ``x`` on a matplotlib axis, shifted by ``offset`` (m)."""
    for points, style in zip(stick_figure_lines(model, x), STICK_FIGURE_STYLES):
        ax.plot(points[:, 0] + offset, points[:, 1], alpha=alpha, lw=1.6, **style)
