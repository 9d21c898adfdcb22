"""The solution set of the instantaneous double support (Aoustin & Formalskii 2017, eqs. 21-29) for a given
pre-impact velocity xdot^b and next-step start xdot^a: the unknowns (velocities after each
sub-phase, joint, brake, ankle and reaction impulses) form an affine set, of dimension 2
with the exoskeleton and 3 alone (the paper's 31 - 29 and 30 - 27) under the paper's
ankle reading, two more without (22) and (29). :class:`DoubleSupportProblem` builds it,
evaluates the works (34)-(38) and the constraints (43), (44) of any point of it (batched);
the optimiser of the paper's criterion is :func:`baselines.ballistic.solve_double_support`,
the env's velocity actions pick points of it (:mod:`exo_envs.envs.impulsive_walk_v0`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .coordinates import D, relabel_legs
from .energy import impulse_work, weighted_impulse_work
from .impulses import ANKLE_IMPULSES, COP_MARGIN_NAMES, KNEE_MARGIN_NAMES, MARGIN_NAMES, cop_margins, impulse_margins
from .linear_equations import LinearEquations, affine_solutions
from .parameters import FootGeometry

# layout of the unknown vector u
XM, IM, RM = slice(0, 7), slice(7, 11), slice(11, 13)  # xdot^-, I^-_1..4, I_r1^-
XP, IK, R2 = slice(13, 20), slice(20, 21), slice(21, 23)  # xdot^+, I_4 (impact brake), I_r2
IP, RP = slice(23, 27), slice(27, 29)  # I^+_1..4, I_r2^+
I5, I6 = slice(29, 30), slice(30, 31)  # the ankle impulses I5^-, I6^+
N_UNKNOWNS = 31
_LAYOUT = (
    np.array([IM.start, IM.start + 1, IM.start + 2, IM.start + 3, I5.start, -1]),
    XM.start,
    np.array([IP.start, IP.start + 1, IP.start + 2, IP.start + 3, -1, I6.start]),
    XP.start,
)
"""Where in u each joint's impulse is (-1: none), sub-phases 1 and 3 (eqs. 19, 20), and where
xdot^-, xdot^+ start: :func:`~exo_envs.model.energy.weighted_impulse_work`'s layout."""


@dataclass
class DoubleSupportProblem:
    """Equations (21)-(29) at configuration x(T) between xdot^b and xdot^a."""

    A: np.ndarray
    J1: np.ndarray
    J2: np.ndarray
    xdot_before: np.ndarray  # xdot^b
    xdot_after: np.ndarray  # xdot^a, in the same (pre-relabelling) labels
    knee_locked: bool
    foot_heel: float  # l_f
    foot_toe: float  # L_f
    ankle_height: float  # l_y
    knee_constraints: bool | None = None  # (44); None: as the paper, for the biped alone only
    friction_coefficient: float | None = None  # |I_x| <= mu I_y for every impulsive reaction; None: unlimited
    ankle_impulses: str = "cop"  # (22)/(29) as equations, "sole" as inequalities, "free" (ANKLE_IMPULSES)

    @classmethod
    def at(cls, model, pin, x, xdot_before, xdot_next, **options) -> "DoubleSupportProblem":
        """The problem of ``model`` (a :class:`~exo_envs.model.parameters.BipedModel`) at the
        pre-impact configuration x, between xdot^b and the next single support's start
        ``xdot_next`` (the next step's labels: relabelled here), with the inertia and the ankles'
        Jacobians of ``pin`` (:class:`~exo_envs.model.pinocchio_model.PinocchioBiped`) there;
        ``options``: ``knee_constraints``, ``friction_coefficient``, ``ankle_impulses``."""
        J1, J2 = pin.ankle_jacobians(x)
        f = model.foot
        return cls(
            pin.mass_matrix(x), J1, J2, np.asarray(xdot_before), relabel_legs(np.asarray(xdot_next)),
            model.has_exoskeleton, f.heel, f.toe, f.ankle_height, **options,
        )  # fmt: skip

    def __post_init__(self):
        if self.ankle_impulses not in ANKLE_IMPULSES:
            raise ValueError(f"unknown ankle_impulses {self.ankle_impulses!r}; valid: {', '.join(ANKLE_IMPULSES)}")

    @property
    def foot(self) -> FootGeometry:
        return FootGeometry(heel=self.foot_heel, toe=self.foot_toe, ankle_height=self.ankle_height)

    def equations(self) -> tuple[np.ndarray, np.ndarray]:
        """E u = f: eqs. (21), (23), (24), (25), (26), (27), (28), and (22), (29) if
        ``ankle_impulses == "cop"``."""
        A, J1, J2 = self.A, self.J1, self.J2
        lf, Lf, ly = self.foot_heel, self.foot_toe, self.ankle_height
        system = LinearEquations(N_UNKNOWNS)
        eq = system.add

        eq(A @ self.xdot_before, (XM, A), (IM, -D[:, :4]), (I5, -D[:, 4]), (RM, -J1.T))  # (21)
        if self.ankle_impulses == "cop":
            eq(0.0, (I5, 1.0), (RM, -np.array([ly, Lf])))  # (22): I5^- = L_f I_r1y^- + l_y I_r1x^-
            eq(0.0, (I6, 1.0), (RP, -np.array([ly, -lf])))  # (29): I6^+ = -l_f I_r2y^+ + l_y I_r2x^+
        eq(np.zeros(2), (XM, J1))  # (23)
        if self.knee_locked:
            eq(0.0, (XM, D[:, 0]))  # (24)
        eq(np.zeros(7), (XP, A), (XM, -A), (IK, -D[:, 3]), (R2, -J2.T))  # (25)
        if self.knee_locked:
            eq(0.0, (XP, D[:, 3]))  # (26)
        else:
            eq(0.0, (IK, 1.0))  # no brake alone
        eq(np.zeros(2), (XP, J2))  # (27)
        eq(-A @ self.xdot_after, (XP, -A), (IP, -D[:, :4]), (I6, -D[:, 5]), (RP, -J2.T))  # (28)
        return system.matrices()

    def affine_solutions(self) -> tuple[np.ndarray, np.ndarray, float]:
        """u = u0 + N p: particular solution, orthonormal null-space basis and the
        consistency residual max|E u0 - f|."""
        return affine_solutions(*self.equations())

    # --- quantities of a solution u (batched over leading axes) -----------------------------
    def impulses(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """I^- = (I1..I5, 0) and I^+ = (I1..I4, 0, I6), eqs. (19), (20)."""
        zero = np.zeros(u.shape[:-1] + (1,))
        return (
            np.concatenate([u[..., IM], u[..., I5], zero], axis=-1),
            np.concatenate([u[..., IP], zero, u[..., I6]], axis=-1),
        )

    def joint_works(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """W_i^- and W_i^+ of eqs. (34)-(38) for every joint (..., 6) each."""
        Im, Ip = self.impulses(u)
        th_b, th_m = self.xdot_before @ D, u[..., XM] @ D
        th_p, th_a = u[..., XP] @ D, self.xdot_after @ D
        return impulse_work(Im, th_b, th_m), impulse_work(Ip, th_p, th_a)

    def work_and_gradient(self, u: np.ndarray, masks) -> tuple[float, np.ndarray]:
        """W_ds of one unknown vector u over the joints in ``masks`` (eqs. 33/41 of the works
        34-38) and its gradient dW_ds/du (31,), compiled: the twin of
        ``split_work(*self.joint_works(u), masks)`` (kinks: :func:`weighted_impulse_work`)."""
        theta_before, theta_after = self._boundary_joint_rates
        return weighted_impulse_work(u, D, theta_before, theta_after, _LAYOUT, masks)

    @functools.cached_property
    def _boundary_joint_rates(self) -> tuple[np.ndarray, np.ndarray]:
        """The joint rates (eq. 4) of xdot^b and xdot^a."""
        return self.xdot_before @ D, self.xdot_after @ D

    @property
    def knee_constraints_apply(self) -> bool:
        """(44) is imposed: as asked, or by default (the paper) for the biped alone."""
        return bool(self.knee_constraints or (self.knee_constraints is None and not self.knee_locked))

    def constraint_names(self) -> tuple[str, ...]:
        names = MARGIN_NAMES
        if self.knee_constraints_apply:
            names += KNEE_MARGIN_NAMES
        if self.ankle_impulses == "sole":
            names += COP_MARGIN_NAMES
        if self.friction_coefficient is not None:
            names += FRICTION_CONSTRAINT_NAMES
        return names

    def constraints(self, u: np.ndarray) -> np.ndarray:
        """Left-hand sides that must be >= 0: (43), (44) for the biped alone, the centres of
        pressure under the soles for ``"sole"``, friction cones if ``friction_coefficient``
        is set."""
        c = [
            impulse_margins(
                self.J1,
                self.J2,
                u[..., XM],
                u[..., XP],
                u[..., RM],
                u[..., R2],
                u[..., RP],
                self.knee_constraints_apply,
            )
        ]
        if self.ankle_impulses == "sole":
            c.append(cop_margins(u[..., 29], u[..., RM], u[..., 30], u[..., RP], self.foot))
        if self.friction_coefficient is not None:  # friction cones of section 3.4
            mu = self.friction_coefficient
            for sl in (RM, R2, RP):
                r = u[..., sl]
                c.append(np.stack([mu * r[..., 1] - r[..., 0], mu * r[..., 1] + r[..., 0]], axis=-1))
        return np.concatenate(c, axis=-1)


FRICTION_CONSTRAINT_NAMES = tuple(
    f"|{r}x| <= mu {r}y ({side})" for r in ("I_r1^-", "I_r2", "I_r2^+") for side in ("+", "-")
)
