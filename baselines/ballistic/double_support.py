"""The instantaneous double support (seed 000, section 3.4) and its optimal impulses (sec. 4).

Three sub-phases at the configuration x(T), with leg 1 the hind (old stance) leg and leg 2
the front (landing) leg:

1. impulses I^- (the stance ankle's from the COP rule, eq. 22), the stance foot stays
   (eq. 23), braked stance knee (eq. 24): eq. (21), xdot^b -> xdot^-;
2. the passive inelastic impact of leg 2, its knee braked (eqs. 25-27): xdot^- -> xdot^+;
3. impulses I^+ (the front ankle's from eq. 29) bring xdot^+ to the next step's start
   xdot^a (eq. 28).

The unknowns of (21)-(29) form an affine set of dimension 2 with the exoskeleton and 3
alone (the paper's 31 - 29 and 30 - 27); without (22) and (29) (``ankle_impulses`` "sole"
or "free") two more. :func:`solve_double_support` parametrises it by
an orthonormal null-space basis and minimises W_ds (eq. 33 alone, eq. 41 with the
exoskeleton) under constraints (43), and (44) alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from exo_envs.model.coordinates import D
from exo_envs.model.energy import device_joint_masks, impulse_work, split_work
from exo_envs.model.impulses import (ANKLE_IMPULSES, COP_MARGIN_NAMES, KNEE_MARGIN_NAMES, MARGIN_NAMES, cop_margins,
                                    friction_required, impulse_margins)
from exo_envs.model.parameters import FootGeometry

# layout of the unknown vector u
XM, IM, RM = slice(0, 7), slice(7, 11), slice(11, 13)  # xdot^-, I^-_1..4, I_r1^-
XP, IK, R2 = slice(13, 20), slice(20, 21), slice(21, 23)  # xdot^+, I_4 (impact brake), I_r2
IP, RP = slice(23, 27), slice(27, 29)  # I^+_1..4, I_r2^+
I5, I6 = slice(29, 30), slice(30, 31)  # the ankle impulses I5^-, I6^+
N_UNKNOWNS = 31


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
        rows, rhs = [], []

        def eq(value, *blocks):
            """Append rows sum_k C_k u[slice_k] = value, blocks given as (slice, C_k)."""
            value = np.atleast_1d(value)
            block = np.zeros((len(value), N_UNKNOWNS))
            for sl, c in blocks:
                block[:, sl] += np.asarray(c).reshape(len(value), -1)
            rows.append(block)
            rhs.append(value)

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
        return np.vstack(rows), np.concatenate(rhs)

    def affine_solutions(self) -> tuple[np.ndarray, np.ndarray, float]:
        """u = u0 + N p: particular solution, orthonormal null-space basis and the
        consistency residual max|E u0 - f|."""
        E, f = self.equations()
        U, sv, Vt = np.linalg.svd(E)
        rank = int(np.sum(sv > 1e-10 * sv[0]))
        u0 = Vt[:rank].T @ ((U[:, :rank].T @ f) / sv[:rank])
        return u0, Vt[rank:].T, float(np.abs(E @ u0 - f).max())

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
        c = [impulse_margins(self.J1, self.J2, u[..., XM], u[..., XP], u[..., RM], u[..., R2], u[..., RP],
                             self.knee_constraints_apply)]
        if self.ankle_impulses == "sole":
            c.append(cop_margins(u[..., 29], u[..., RM], u[..., 30], u[..., RP], self.foot))
        if self.friction_coefficient is not None:  # friction cones of section 3.4
            mu = self.friction_coefficient
            for sl in (RM, R2, RP):
                r = u[..., sl]
                c.append(np.stack([mu * r[..., 1] - r[..., 0], mu * r[..., 1] + r[..., 0]], axis=-1))
        return np.concatenate(c, axis=-1)


FRICTION_CONSTRAINT_NAMES = tuple(f"|{r}x| <= mu {r}y ({side})" for r in ("I_r1^-", "I_r2", "I_r2^+") for side in ("+", "-"))


SLSQP_STARTS_PER_DIMENSION = 8
"""With more than 3 free parameters (ankle impulses "sole", "free") SLSQP runs from this many
scan points per dimension before the polish: the criterion has several local minima there
(at L = 0.5 m, T = 0.46 s alone, "sole": 289 J and 341 J)."""


@dataclass
class DoubleSupportSolution:
    """The optimal impulses and everything they imply."""

    W_ds: float  # human's energy (J), eq. (33) / (41)
    W_device: float  # actuated device's energy (J); 0 otherwise
    u: np.ndarray = field(repr=False)
    xdot_minus: np.ndarray = field(repr=False)
    xdot_plus: np.ndarray = field(repr=False)
    impulses_minus: np.ndarray = field(repr=False)  # I^- (6), N m s
    impulses_plus: np.ndarray = field(repr=False)  # I^+ (6)
    impact_brake: float = 0.0  # I_4 of eq. (25)
    reaction_minus: np.ndarray = field(default=None, repr=False)  # I_r1^- (2), N s
    reaction_impact: np.ndarray = field(default=None, repr=False)  # I_r2
    reaction_plus: np.ndarray = field(default=None, repr=False)  # I_r2^+
    works_minus: np.ndarray = field(default=None, repr=False)  # W_i^- (6)
    works_plus: np.ndarray = field(default=None, repr=False)
    constraint_values: np.ndarray = field(default=None, repr=False)
    equation_residual: float = 0.0
    free_dimension: int = 0
    kinetic_energy: dict = field(default_factory=dict)  # before/after each sub-phase (J)

    def friction_needed(self) -> dict[str, float]:
        """|I_x| / I_y of each impulsive ground reaction: the friction coefficient it needs
        (:func:`exo_envs.model.impulses.friction_required`)."""
        reactions = {"I_r1^-": self.reaction_minus, "I_r2": self.reaction_impact, "I_r2^+": self.reaction_plus}
        out = {name: friction_required(r) for name, r in reactions.items()}
        return out


def solve_double_support(
    problem: DoubleSupportProblem,
    human_masks: tuple[np.ndarray, np.ndarray],
    scan_points: int = 4096,
    seed: int = 0,
    starts: list[np.ndarray] = (),
    n_local_starts: int = 3,
) -> DoubleSupportSolution:
    """Minimise the human's W_ds over the affine solution set of (21)-(29) under (43)/(44).

    The criterion is piecewise smooth (absolute values, two branches of eq. 55), so the
    optimiser does not trust one local method: a quasi-random (Halton) scan of the
    null-space box picks ``n_local_starts`` starts, Nelder-Mead on an exact-penalty function
    moves across kinks, and SLSQP (SQP) polishes each result on the constraints; the best
    point wins. With more than 3 free parameters SLSQP first runs from
    ``SLSQP_STARTS_PER_DIMENSION`` scan points per dimension, its two best results joining
    the starts. ``starts``: more
    starting points u (e.g. the optimum of a more constrained reading, which is feasible
    here), projected onto the solution set.
    """
    u0, N, residual = problem.affine_solutions()
    k = N.shape[1]

    def cost(p):
        return split_work(*problem.joint_works(u0 + p @ N.T), human_masks)

    def violation(p):
        return np.clip(-problem.constraints(u0 + p @ N.T), 0, None).sum(-1)

    penalty = 1e4

    def merit(p):
        return cost(p) + penalty * violation(p)

    # scan: Halton points in a box scaled to the particular solution
    radius = 2.0 * max(1.0, float(np.abs(u0).max()))
    P = radius * (2 * qmc.Halton(d=k, seed=seed).random(scan_points) - 1)
    P = np.vstack([np.zeros((1, k)), P])
    ranked = P[np.argsort(merit(P))]
    extra = [N.T @ (np.asarray(u) - u0) for u in starts]
    if k > 3:  # the relaxed ankle readings: many local minima, so SLSQP from many scan points first
        found = []
        for p in ranked[:SLSQP_STARTS_PER_DIMENSION * k]:
            q = _slsqp(problem, cost, u0, N, p)
            if violation(q) <= 1e-9:
                found.append((cost(q), q))
        extra += [q for _, q in sorted(found, key=lambda f: f[0])[:2]]
    best_p, best_val = _polish(problem, cost, merit, violation, u0, N, np.vstack([ranked[:n_local_starts]] + extra),
                               np.zeros(k), merit(np.zeros(k)))
    return _solution(problem, u0 + N @ best_p, human_masks, residual, k)


def _slsqp(problem, cost, u0, N, p):
    """SQP from p on the constraints of ``problem`` (in null-space coordinates)."""
    return minimize(cost, p, method="SLSQP", constraints=[{"type": "ineq", "fun": lambda q: problem.constraints(u0 + N @ q)}],
                    options={"ftol": 1e-12, "maxiter": 200}).x


def _polish(problem, cost, merit, violation, u0, N, starts, best_p, best_val):
    """Nelder-Mead on the exact-penalty merit, then SLSQP on the constraints, from each
    start; the best feasible point (or the least infeasible) wins."""
    for p_start in starts:
        res = minimize(merit, p_start, method="Nelder-Mead",
                       options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 2000, "adaptive": True})
        p = res.x
        for cand in (p, _slsqp(problem, cost, u0, N, p)):
            if violation(cand) <= 1e-9 and cost(cand) < best_val - 1e-12:
                best_p, best_val = cand, cost(cand)
            elif violation(best_p) > 1e-9 and merit(cand) < merit(best_p):
                best_p, best_val = cand, merit(cand)
    return best_p, best_val


def _solution(problem, u, masks, residual, k) -> DoubleSupportSolution:
    Im, Ip = problem.impulses(u)
    w1, w3 = problem.joint_works(u)
    A = problem.A

    def ke(v):
        return float(0.5 * v @ A @ v)

    return DoubleSupportSolution(
        W_ds=float(split_work(w1, w3, masks)),
        W_device=float(split_work(w1, w3, device_joint_masks(problem.knee_locked, masks))),
        u=u,
        xdot_minus=u[XM],
        xdot_plus=u[XP],
        impulses_minus=Im,
        impulses_plus=Ip,
        impact_brake=float(u[IK][0]),
        reaction_minus=u[RM],
        reaction_impact=u[R2],
        reaction_plus=u[RP],
        works_minus=w1,
        works_plus=w3,
        constraint_values=problem.constraints(u),
        equation_residual=residual,
        free_dimension=k,
        kinetic_energy={
            "before": ke(problem.xdot_before), "after_sub1": ke(u[XM]),
            "after_impact": ke(u[XP]), "after_sub3": ke(problem.xdot_after),
        },
    )
