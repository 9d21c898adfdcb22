"""Aoustin 2015's reference solver: the ballistic BVP of the biped in its assist device and the
optimal impulses of its instantaneous double support for a distribution of the device's
impulsive torques, minimising (17) W^b or (19) W^b + W^ad (section 5.2)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from baselines.ballistic.double_support import BLAS, minimise_on_affine_set
from exo_envs.gait.assist import DEFAULT_BRANCH, AssistMotion, periodic_assist_step
from exo_envs.model.assist import AssistParameters, AssistTree, relabel_legs
from exo_envs.model.assist.double_support import (
    CONSTRAINT_NAMES,
    DISTRIBUTIONS,
    FP,
    IM,
    IP,
    R2,
    RM,
    RP,
    AssistDoubleSupport,
)
from exo_envs.model.gait import TRUNK_ANGLE

CRITERIA = ("human", "total")
"""``"human"``: eq. (17), W^b; ``"total"``: eq. (19), W^b + W^ad."""
TIE_BREAK = 1e-3
"""Weight of W^ad under (17): the device's impulses cost the human nothing, so without it
W^ad at a (17) optimum is undefined (DESIGN.md); this picks the least W^ad among the optima."""


@dataclass
class AssistSolution:
    """One distribution's optimal double support and the step it closes."""

    distribution: str
    criterion: str
    W_b: float  # eq. (17), J
    W_ad: float  # eq. (18), J
    motion: AssistMotion = field(repr=False)
    problem: AssistDoubleSupport = field(repr=False)
    u: np.ndarray = field(repr=False)
    free_dimension: int = 0
    equation_residual: float = 0.0

    @property
    def W(self) -> float:
        return self.W_b + self.W_ad

    @property
    def impulses_minus(self) -> np.ndarray:
        return self.u[IM]

    @property
    def impulses_plus(self) -> np.ndarray:
        return self.u[IP]

    def constraint_values(self) -> dict[str, float]:
        return dict(zip(CONSTRAINT_NAMES, map(float, self.problem.constraints(self.u))))

    @property
    def admissible(self) -> bool:
        return bool(np.all(self.problem.constraints(self.u) >= -1e-9))

    def summary(self) -> dict:
        w1, w3 = self.problem.joint_works(self.u)
        return {
            "distribution": self.distribution,
            "criterion": self.criterion,
            "W_b_J": self.W_b,
            "W_ad_J": self.W_ad,
            "W_J": self.W,
            "admissible": self.admissible,
            "free_dimension": self.free_dimension,
            "equation_residual": self.equation_residual,
            "impulses_minus_Nms": self.u[IM].tolist(),
            "impulses_plus_Nms": self.u[IP].tolist(),
            "joint_works_J": (w1 + w3).tolist(),
            "constraints": self.constraint_values(),
            "reactions_Ns": {"I_r1^-": self.u[RM].tolist(), "I_r2": self.u[R2].tolist(), "I_r2^+": self.u[RP].tolist()},
            "loop_impulses_plus_Ns": self.u[FP].tolist(),
            "kinetic_energy_J": self.problem.kinetic_energies(self.u),
        }


def double_support_problem(motion: AssistMotion, tree: AssistTree, distribution: str = "none") -> AssistDoubleSupport:
    """Eqs. (9)-(14) at the motion's x(T): xdot^b its end, xdot^a its start relabelled."""
    if distribution not in DISTRIBUTIONS:
        raise ValueError(f"unknown distribution {distribution!r}; valid: {', '.join(DISTRIBUTIONS)}")
    return AssistDoubleSupport.at(
        tree, motion.x[-1], motion.final_velocity, relabel_legs(motion.initial_velocity), DISTRIBUTIONS[distribution]
    )


LOCAL_STARTS = 6
"""Local searches from the best scan points: with 3, knees-only (19) lands on W = 25.33 J on
some machines and 24.81 J on others (round-off picks the basin); with 6, 24.81 J on both."""


def solve_assist(
    distribution: str = "none",
    criterion: str = "human",
    params: AssistParameters | None = None,
    step_length: float = 0.45,
    step_period: float = 0.5,
    scan_points: int = 2048,
    seed: int = 0,
    starts=(),
    trunk_angle: float = TRUNK_ANGLE,
    branch: str = DEFAULT_BRANCH,
    motion: AssistMotion | None = None,
) -> AssistSolution:
    """The optimal double support of ``distribution`` under ``criterion`` (:data:`CRITERIA`).
    ``starts``: solutions u of other problems at the same step that lie in this one's set
    (a sub-distribution's, or the other criterion's) as extra starting points. Without
    them, (17) starts from the (19) optimum too: (17) is nearly flat along the device's
    impulses (only the tie-break weighs them), where a scan alone stalls. ``branch``: the
    ballistic step's (:data:`exo_envs.gait.assist.BRANCHES`). ``motion``: the step to close, if
    not the periodic step the BVP finds from its guesses (a continuation's root)."""
    if criterion not in CRITERIA:
        raise ValueError(f"unknown criterion {criterion!r}; valid: {', '.join(CRITERIA)}")
    params = params or AssistParameters()
    if criterion == "human" and not starts:
        starts = [
            solve_assist(
                distribution,
                "total",
                params,
                step_length,
                step_period,
                scan_points,
                seed,
                trunk_angle=trunk_angle,
                branch=branch,
                motion=motion,
            ).u
        ]
    if motion is None:
        motion = periodic_assist_step(params, step_length, step_period, trunk_angle, branch)
    problem = double_support_problem(motion, AssistTree.from_parameters(params), distribution)
    u, dimension, residual = optimal_impulses(problem, criterion, scan_points, seed, starts)
    W_b, W_ad = problem.works(u)
    return AssistSolution(distribution, criterion, float(W_b), float(W_ad), motion, problem, u, dimension, residual)


@BLAS.wrap(limits=1, user_api="blas")
def optimal_impulses(
    problem: AssistDoubleSupport,
    criterion: str = "human",
    scan_points: int = 2048,
    seed: int = 0,
    starts=(),
    n_local_starts: int = LOCAL_STARTS,
    local_only: bool = False,
) -> tuple[np.ndarray, int, float]:
    """The u of (9)-(14) minimising (17) (with :data:`TIE_BREAK`) or (19) under the sign
    constraints: ``(u, free parameters, consistency residual)``; ``starts``: solutions u of
    nearby problems (projected onto this one's affine set); ``local_only``: SLSQP from them
    alone (:func:`~baselines.ballistic.double_support.minimise_on_affine_set`)."""
    u0, N, residual = problem.affine_solutions()
    weight = 1.0 if criterion == "total" else TIE_BREAK

    def cost(u):  # one point compiled, a batch (the scan) in numpy: the same criterion
        if u.ndim == 1:
            return problem.weighted_work(u, weight)[0]
        W_b, W_ad = problem.works(u)
        return W_b + weight * W_ad

    p = minimise_on_affine_set(
        u0,
        N,
        cost,
        problem.constraints,
        scan_points,
        seed,
        [N.T @ (np.asarray(u) - u0) for u in starts],
        n_local_starts=n_local_starts,
        local_only=local_only,
        gradient=lambda u: problem.weighted_work(u, weight)[1],
    )
    return u0 + N @ p, N.shape[1], residual


def solve_histogram(
    params: AssistParameters | None = None,
    step_length: float = 0.45,
    step_period: float = 0.5,
    scan_points: int = 2048,
    progress=None,
    branch: str = DEFAULT_BRANCH,
) -> dict[tuple[str, str], AssistSolution]:
    """Every distribution under both criteria (Figs. 11-12). Each optimisation also starts
    from the same criterion's optima of the distributions it contains and from its own
    distribution's optima (all lie in its solution set), so a larger distribution never reports a worse optimum than a
    smaller one by a local minimum; a second pass re-solves each with the other
    criterion's final optimum."""
    found: dict[tuple[str, str], AssistSolution] = {}

    def starts(d, c):
        subsets = [k for k in DISTRIBUTIONS if set(DISTRIBUTIONS[k]) < set(DISTRIBUTIONS[d])]
        return [found[k, c].u for k in subsets if (k, c) in found] + [
            found[k].u for k in ((d, "total"), (d, "human")) if k in found
        ]

    for sweep in range(2):
        for d in DISTRIBUTIONS:
            for c in ("total", "human"):
                sol = solve_assist(
                    d, c, params, step_length, step_period, scan_points, starts=starts(d, c), branch=branch
                )
                if (d, c) not in found or _cost(sol) < _cost(found[d, c]) - 1e-12:
                    found[d, c] = sol
                if progress:
                    progress(
                        f"pass {sweep + 1}/2 {d:13s} {c:5s}: "
                        f"W^b {found[d, c].W_b:8.4f} J, W^ad {found[d, c].W_ad:8.4f} J"
                    )
    return found


def _cost(sol: AssistSolution) -> float:
    return sol.W if sol.criterion == "total" else sol.W_b + TIE_BREAK * sol.W_ad
