"""The paper's coordinates and the maps to and from Pinocchio's (Aoustin & Formalskii 2017, section 2.2).

Paper (eq. 1): ``x = [q1, q2, q3, q4, q5, x_hip, y_hip]`` with absolute link angles
measured from the upward vertical, counter-clockwise positive (the biped walks towards +x,
so a trunk leaning forward has q5 < 0): q1 stance shin, q2 stance thigh, q3 swing thigh,
q4 swing shin, q5 trunk. A link of angle q points along ``e(q) = (-sin q, cos q)`` from its
distal to its proximal end (ankle to knee, knee to hip, hip to head).

Pinocchio (URDF planar base, see :mod:`exo_envs.model.urdf`):
``q_pin = [x_hip, y_hip, q5, theta2, theta1, theta3, theta4]``; the hips and knees are
revolute joints whose angles are exactly the paper's joint variables of eq. (4). In the
URDF, leg 1 is the stance leg of the paper's labelling; after each impact the labels are
swapped by :func:`relabel_legs`, which is the only place that knows the shuffle.
"""

from __future__ import annotations

import numpy as np

Q1, Q2, Q3, Q4, Q5, X_HIP, Y_HIP = range(7)

# eq. (7): columns D_i give the generalised force of the joint torque Gamma_i,
# delta W_i = Gamma_i D_i^T delta x (eq. 5).
D = np.array(
    [
        [-1, 0, 0, 0, 1, 0],
        [1, -1, 0, 0, 0, 0],
        [0, 0, -1, 1, 0, 0],
        [0, 0, 0, -1, 0, 1],
        [0, 1, 1, 0, 0, 0],
        [0, 0, 0, 0, 0, 0],
        [0, 0, 0, 0, 0, 0],
    ],
    dtype=float,
)
"""Matrix D of eq. (7); theta = D^T x up to constants (eq. 4)."""

JOINT_NAMES = ("stance knee", "stance hip", "swing hip", "swing knee", "stance ankle", "swing ankle")

# q_pin = P @ x_paper
PAPER_TO_PINOCCHIO = np.array(
    [
        [0, 0, 0, 0, 0, 1, 0],  # x_hip
        [0, 0, 0, 0, 0, 0, 1],  # y_hip
        [0, 0, 0, 0, 1, 0, 0],  # pitch = q5
        [0, -1, 0, 0, 1, 0, 0],  # hip1 = theta2 = q5 - q2
        [-1, 1, 0, 0, 0, 0, 0],  # knee1 = theta1 = q2 - q1
        [0, 0, -1, 0, 1, 0, 0],  # hip2 = theta3 = q5 - q3
        [0, 0, 1, -1, 0, 0, 0],  # knee2 = theta4 = q3 - q4
    ],
    dtype=float,
)
PINOCCHIO_TO_PAPER = np.linalg.inv(PAPER_TO_PINOCCHIO)


def joint_variables(x: np.ndarray) -> np.ndarray:
    """theta_1..theta_6 of eq. (4) (also joint velocities if ``x`` is a velocity)."""
    return np.asarray(x)[..., :7] @ D


def to_pinocchio(x: np.ndarray) -> np.ndarray:
    """Paper coordinates (or velocities) to Pinocchio's."""
    return np.asarray(x) @ PAPER_TO_PINOCCHIO.T


def from_pinocchio(q_pin: np.ndarray) -> np.ndarray:
    """Pinocchio coordinates (or velocities) to the paper's."""
    return np.asarray(q_pin) @ PINOCCHIO_TO_PAPER.T


_RELABEL = [Q4, Q3, Q2, Q1, Q5, X_HIP, Y_HIP]


def relabel_legs(x: np.ndarray) -> np.ndarray:
    """Swap the roles of the legs after an impact: q1 <-> q4, q2 <-> q3; q5, x, y kept.

    The map is an involution; it applies to positions and velocities alike.
    """
    return np.asarray(x)[..., _RELABEL]


def link_direction(q):
    """Unit vector e(q) = (-sin q, cos q) along a link of absolute angle q."""
    return np.stack([-np.sin(q), np.cos(q)], axis=-1)
