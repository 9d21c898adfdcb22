"""The instantaneous double support (Aoustin & Formalskii 2017, section 3.4) and its optimal impulses (sec. 4).

Three sub-phases at the configuration x(T), with leg 1 the hind (old stance) leg and leg 2
the front (landing) leg:

1. impulses I^- (the stance ankle's from the COP rule, eq. 22), the stance foot stays
   (eq. 23), braked stance knee (eq. 24): eq. (21), xdot^b -> xdot^-;
2. the passive inelastic impact of leg 2, its knee braked (eqs. 25-27): xdot^- -> xdot^+;
3. impulses I^+ (the front ankle's from eq. 29) bring xdot^+ to the next step's start
   xdot^a (eq. 28).

The unknowns of (21)-(29) form an affine set (:class:`exo_envs.model.double_support.DoubleSupportProblem`);
:func:`solve_double_support` parametrises it by an orthonormal null-space basis and
minimises W_ds (eq. 33 alone, eq. 41 with the exoskeleton) under constraints (43), and
(44) alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc
from threadpoolctl import ThreadpoolController

from exo_envs.model.double_support import IK, R2, RM, RP, XM, XP, DoubleSupportProblem
from exo_envs.model.energy import device_joint_masks, split_work
from exo_envs.model.impulses import reaction_frictions

SLSQP_STARTS_PER_DIMENSION = 8
"""With more than 3 free parameters (ankle impulses "sole", "free") SLSQP runs from this many
scan points per dimension before the polish: the criterion has several local minima there
(at L = 0.5 m, T = 0.46 s alone, "sole": 289 J and 341 J)."""

BLAS = ThreadpoolController()
"""numpy's and scipy's BLAS libraries. SLSQP's iterates depend on BLAS's summation order,
which depends on its thread count, and its local minima are far apart (Aoustin 2015's knees
under (19): 17.755 J on 2 threads, 17.633 J on 1): the optimiser runs on one BLAS thread, so
that its optimum is the same on any number of cores, serially or in a Ray worker."""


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
        (:func:`exo_envs.model.impulses.reaction_frictions`)."""
        return reaction_frictions(self.reaction_minus, self.reaction_impact, self.reaction_plus)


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
    extra = [N.T @ (np.asarray(u) - u0) for u in starts]

    weights = tuple(np.asarray(m, dtype=float) for m in human_masks)

    def cost(u):  # one point compiled, a batch (the scan) in numpy: the same W_ds
        if u.ndim == 1:
            return problem.work_and_gradient(u, weights)[0]
        return split_work(*problem.joint_works(u), human_masks)

    best_p = minimise_on_affine_set(
        u0,
        N,
        cost,
        problem.constraints,
        scan_points,
        seed,
        extra,
        n_local_starts,
        SLSQP_STARTS_PER_DIMENSION if N.shape[1] > 3 else 0,
        gradient=lambda u: problem.work_and_gradient(u, weights)[1],
    )
    return _solution(problem, u0 + N @ best_p, human_masks, residual, N.shape[1])


@BLAS.wrap(limits=1, user_api="blas")
def minimise_on_affine_set(
    u0,
    N,
    cost,
    constraints,
    scan_points: int = 4096,
    seed: int = 0,
    extra_starts=(),
    n_local_starts: int = 3,
    slsqp_starts_per_dimension: int = 0,
    local_only: bool = False,
    gradient=None,
) -> np.ndarray:
    """The p minimising ``cost(u0 + N p)`` (batched over leading axes) under
    ``constraints(u) >= 0``: a Halton scan of the null-space box ranks start points by an
    exact-penalty merit; with ``slsqp_starts_per_dimension``, SLSQP first runs from that many
    scan points per dimension and its two best feasible results join the starts; from the
    ``n_local_starts`` best scan points and ``extra_starts``, Nelder-Mead on the merit (it
    crosses the criterion's kinks) then SLSQP polish; the best feasible point wins (else the
    least infeasible). ``local_only``: SLSQP from ``extra_starts`` alone (a replanning
    expert's, whose previous optimum is near), the full search if none ends feasible.
    ``gradient``: d cost / du at one u, for SLSQP (default: its finite differences).
    ``constraints`` must be affine in u (:func:`affine_constraints`). Shared by both papers'
    double supports."""
    k = N.shape[1]

    def cost_p(p):
        return cost(u0 + p @ N.T)

    jac_p = None if gradient is None else (lambda p: N.T @ gradient(u0 + N @ p))

    c0, G = affine_constraints(constraints, u0, N)

    def constraints_p(p):
        return c0 + p @ G.T

    def violation(p):
        return np.clip(-constraints_p(p), 0, None).sum(-1)

    penalty = 1e4

    def merit(p):
        return cost_p(p) + penalty * violation(p)

    if local_only and len(extra_starts):
        found = [q for q in (_slsqp(cost_p, constraints_p, G, p, jac_p) for p in extra_starts) if violation(q) <= 1e-9]
        if found:
            return min(found, key=cost_p)

    radius = 2.0 * max(1.0, float(np.abs(u0).max()))  # a box scaled to the particular solution
    P = radius * (2 * qmc.Halton(d=k, seed=seed).random(scan_points) - 1)
    P = np.vstack([np.zeros((1, k)), P])
    ranked = P[np.argsort(merit(P))]
    extra = list(extra_starts)
    if slsqp_starts_per_dimension:  # many local minima: SLSQP from many scan points first
        found = []
        for p in ranked[: slsqp_starts_per_dimension * k]:
            q = _slsqp(cost_p, constraints_p, G, p, jac_p)
            if violation(q) <= 1e-9:
                found.append((cost_p(q), q))
        extra += [q for _, q in sorted(found, key=lambda f: f[0])[:2]]
    best_p, _ = _polish(
        cost_p,
        constraints_p,
        G,
        merit,
        violation,
        np.vstack([ranked[:n_local_starts]] + extra),
        np.zeros(k),
        merit(np.zeros(k)),
        jac_p,
    )
    return best_p


AFFINE_PROBE = 0.37
"""The null-space coordinate of the point at which :func:`affine_constraints` checks affinity."""


def affine_constraints(constraints, u0, N) -> tuple[np.ndarray, np.ndarray]:
    """(c0, G) with ``constraints(u0 + N p) = c0 + G p``: every constraint of (43), (44), the
    soles' centres of pressure and the friction cones is affine in u (checked at a probe)."""
    k = N.shape[1]
    values = constraints(u0 + np.vstack([np.zeros(k), np.eye(k), np.full((1, k), AFFINE_PROBE)]) @ N.T)
    c0, G = values[0], (values[1:-1] - values[0]).T
    scale = max(1.0, float(np.abs(values).max()))
    if not np.allclose(values[-1], c0 + G @ np.full(k, AFFINE_PROBE), rtol=0, atol=1e-9 * scale):
        raise ValueError("minimise_on_affine_set needs constraints affine in u")
    return c0, G


def _slsqp(cost, constraints, G, p, jac=None):
    """SQP from p on ``constraints(p) >= 0`` (null-space coordinates; constant Jacobian G);
    ``jac``: the cost's gradient (None: finite differences)."""
    return minimize(
        cost,
        p,
        jac=jac,
        method="SLSQP",
        constraints=[{"type": "ineq", "fun": constraints, "jac": lambda q: G}],
        options={"ftol": 1e-12, "maxiter": 200},
    ).x


def _polish(cost, constraints, G, merit, violation, starts, best_p, best_val, jac=None):
    """Nelder-Mead on the exact-penalty merit, then SLSQP on the constraints, from each
    start; the best feasible point (or the least infeasible) wins."""
    for p_start in starts:
        res = minimize(
            merit,
            p_start,
            method="Nelder-Mead",
            options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 2000, "adaptive": True},
        )
        p = res.x
        for cand in (p, _slsqp(cost, constraints, G, p, jac)):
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
            "before": ke(problem.xdot_before),
            "after_sub1": ke(u[XM]),
            "after_impact": ke(u[XP]),
            "after_sub3": ke(problem.xdot_after),
        },
    )
