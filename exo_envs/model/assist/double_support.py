"""The instantaneous double support of the biped in its assist device (Aoustin 2015, section
3.2): eqs. (9)-(14) as an affine solution set, the works (15)-(18) and the sign constraints
of section 4.

Unknowns u (81): xdot^- (15), I^- (12), I_fc^- (6), I_r1^- (3); xdot^+ (15), I_fc (6),
I_r2 (3); I^+ (12), I_fc^+ (6), I_r2^+ (3). The joints a distribution does not actuate get
I_i^- = I_i^+ = 0 as extra equations, so with n_a actuated joints (the 6 human ones and the
device's assisted ones) the set has dimension 2 n_a - 6 (the paper's "6 + n_a" counts the
loop impulses as unknowns but not their equations; DESIGN.md).

Sign constraints (section 4; the printed I_r1x^-, I_r2x, I_r2x^+ read as the vertical
components, as Aoustin & Formalskii 2017's (43)): I_r1y^- >= 0, I_r2y >= 0, I_r2y^+ >= 0, the landing sole
moving down before the impact (V_2y^- <= 0) and the rear sole up after it (V_1y^+ >= 0).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..energy import impulse_work, weighted_impulse_work
from ..linear_equations import LinearEquations, affine_solutions
from .parameters import DEVICE_JOINTS, HUMAN_JOINTS, D

XM, IM, FM, RM = slice(0, 15), slice(15, 27), slice(27, 33), slice(33, 36)
XP, FC, R2 = slice(36, 51), slice(51, 57), slice(57, 60)
IP, FP, RP = slice(60, 72), slice(72, 78), slice(78, 81)
N_UNKNOWNS = 81
_LAYOUT = (np.arange(IM.start, IM.stop), XM.start, np.arange(IP.start, IP.stop), XP.start)
"""Each joint's impulse in u in sub-phases 1 and 3, and where xdot^-, xdot^+ start
(:func:`~exo_envs.model.energy.weighted_impulse_work`)."""
CONSTRAINT_NAMES = ("I_r1y^- >= 0", "I_r2y >= 0", "I_r2y^+ >= 0", "V_2y^- <= 0", "V_1y^+ >= 0")

DISTRIBUTIONS = {
    "none": (),
    "hips": (8, 9),
    "knees": (7, 10),
    "ankles": (6, 11),
    "hips+knees": (7, 8, 9, 10),
    "knees+ankles": (6, 7, 10, 11),
    "hips+ankles": (6, 8, 9, 11),
    "full": DEVICE_JOINTS,
}
"""The device joints (0-based theta indices, 6-11) each distribution of section 5.2 actuates."""


@functools.lru_cache(maxsize=8)
def _joint_weights(device_weight: float) -> np.ndarray:
    """1 on the human joints 1-6, ``device_weight`` on the device's 7-12."""
    return np.r_[np.ones(6), np.full(6, device_weight)]


def impulsive_response(A: np.ndarray, C: np.ndarray, momentum: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The velocity v and constraint impulses lam of one sub-phase: ``A v = momentum + C^T
    lam``, ``C v = 0`` (eqs. 9-10, 11-13 or 14 given the joint impulses in ``momentum``)."""
    n = C.shape[0]
    K = np.block([[A, -C.T], [C, np.zeros((n, n))]])
    sol = np.linalg.solve(K, np.concatenate([momentum, np.zeros(n)]))
    return sol[:15], sol[15:]


@dataclass
class AssistDoubleSupport:
    """Eqs. (9)-(14) at x(T) between xdot^b and xdot^a (both in the pre-impact labels)."""

    A: np.ndarray
    Jr1: np.ndarray  # (3, 15)
    Jr2: np.ndarray
    Jl: np.ndarray  # (6, 15): J_1, J_2
    xdot_before: np.ndarray  # xdot^b
    xdot_after: np.ndarray  # xdot^a
    assisted: tuple[int, ...] = ()  # actuated device joints (theta indices)

    @classmethod
    def at(cls, tree, x, xdot_before, xdot_after, assisted=()) -> "AssistDoubleSupport":
        """The problem at configuration x of an :class:`~exo_envs.model.assist.AssistTree`:
        its inertia and the feet's and loops' constraint Jacobians there."""
        Jr1, _ = tree.foot_constraint(x, xdot_before, 1)
        Jr2, _ = tree.foot_constraint(x, xdot_before, 2)
        Jl, _ = tree.loop_constraints(x, xdot_before)
        return cls(tree.mass_matrix(x), Jr1, Jr2, Jl, np.asarray(xdot_before), np.asarray(xdot_after), tuple(assisted))

    def __post_init__(self):
        bad = [j for j in self.assisted if j not in DEVICE_JOINTS]
        if bad:
            raise ValueError(f"assisted joints must be device joints {DEVICE_JOINTS}, got {bad}")

    @property
    def actuated(self) -> tuple[int, ...]:
        return HUMAN_JOINTS + tuple(sorted(self.assisted))

    def equations(self) -> tuple[np.ndarray, np.ndarray]:
        """E u = f: (9), (10), (11), (12), (13), (14) and I_i = 0 for joints not actuated."""
        A, Jl = self.A, self.Jl
        system = LinearEquations(N_UNKNOWNS)
        eq = system.add

        eq(A @ self.xdot_before, (XM, A), (IM, -D), (FM, -Jl.T), (RM, -self.Jr1.T))  # (9)
        eq(np.zeros(9), (XM, np.vstack([self.Jr1, Jl])))  # (10)
        eq(np.zeros(15), (XP, A), (XM, -A), (FC, -Jl.T), (R2, -self.Jr2.T))  # (11)
        eq(np.zeros(9), (XP, np.vstack([Jl, self.Jr2])))  # (12), (13)
        eq(-A @ self.xdot_after, (XP, -A), (IP, -D), (FP, -Jl.T), (RP, -self.Jr2.T))  # (14)
        passive = [j for j in range(12) if j not in self.actuated]
        for sl in (IM, IP):
            sel = np.zeros((len(passive), 12))
            sel[range(len(passive)), passive] = 1.0
            if passive:
                eq(np.zeros(len(passive)), (sl, sel))
        return system.matrices()

    def affine_solutions(self) -> tuple[np.ndarray, np.ndarray, float]:
        """u = u0 + N p (orthonormal N) and the consistency residual max|E u0 - f|."""
        return affine_solutions(*self.equations())

    # --- quantities of a solution u (batched) ---------------------------------------------
    def joint_works(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """W_i^- and W_i^+ of section 4 for theta_1..theta_12 (..., 12) each."""
        th_b, th_m = self.xdot_before @ D, u[..., XM] @ D
        th_p, th_a = u[..., XP] @ D, self.xdot_after @ D
        return impulse_work(u[..., IM], th_b, th_m), impulse_work(u[..., IP], th_p, th_a)

    def works(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """W^b (eq. 17, human joints 1-6) and W^ad (eq. 18, device joints 7-12)."""
        w1, w3 = self.joint_works(u)
        w = w1 + w3
        return w[..., :6].sum(-1), w[..., 6:].sum(-1)

    def weighted_work(self, u: np.ndarray, device_weight: float) -> tuple[float, np.ndarray]:
        """W^b + device_weight W^ad of one u and its gradient d/du, compiled: the twin of
        :meth:`works` (eqs. 17, 18; criterion (19) at weight 1)."""
        w = _joint_weights(float(device_weight))
        return weighted_impulse_work(u, D, *self._boundary_joint_rates, _LAYOUT, (w, w))

    @functools.cached_property
    def _boundary_joint_rates(self) -> tuple[np.ndarray, np.ndarray]:
        return self.xdot_before @ D, self.xdot_after @ D

    def constraints(self, u: np.ndarray) -> np.ndarray:
        """The sign constraints (>= 0), in the order of :data:`CONSTRAINT_NAMES`."""
        return np.stack(
            [
                u[..., RM][..., 1],
                u[..., R2][..., 1],
                u[..., RP][..., 1],
                -(u[..., XM] @ self.Jr2[1]),
                u[..., XP] @ self.Jr1[1],
            ],
            -1,
        )

    def kinetic_energies(self, u: np.ndarray) -> dict[str, float]:
        """1/2 xdot^T A xdot before and after each sub-phase (J)."""
        ke = {
            name: 0.5 * v @ self.A @ v
            for name, v in (("b", self.xdot_before), ("-", u[XM]), ("+", u[XP]), ("a", self.xdot_after))
        }
        return {k: float(v) for k, v in ke.items()}
