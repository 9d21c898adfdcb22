"""The ballistic single support of the biped in its assist device (Aoustin 2015, section 3.1):
eqs. (7)-(8) with Gamma = 0, the stance foot flat and fixed, both loops closed, and the
boundary value problem that makes it a periodic step.

Eq. (7)-(8) as one KKT solve per stage: ``[A, -C^T; C, 0] [xddot; lambda] = [-h; -Cdot
xdot]`` with C = [J_r1; J_1; J_2] (9 x 15), lambda = (r_1, m_1z, f_c1, f_c2). Six degrees of
freedom: the BVP shoots on the six rates u with xdot(0) = N u, N a basis of the null space
of C at x(0), and meets the six independent angles (q1, q2, q3, q4, q5, q7) of x(T); the
device angles follow from the closed loops. Same fixed-step DOP853 grid and complex-step
Newton as Aoustin & Formalskii 2017's :mod:`exo_envs.gait.bvp`.

Boundary configuration (the paper gives none numerically, "similar to human
configurations"): both human legs straight, both soles flat on the ground L apart, the
front leg the stance leg at t = 0, the trunk at Aoustin & Formalskii 2017's -3 deg, each device leg closed
with its knee ahead (:func:`boundary_configuration`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import null_space

from exo_envs.model.assist import AssistParameters, AssistTree, close_device_leg, joint_variables, relabel_legs
from exo_envs.model.assist.parameters import Q1, Q2, Q3, Q4, Q5, Q7, X_HIP, Y_HIP
from exo_envs.model.gait import TRUNK_ANGLE

from .assist_compiled import CompiledAssist
from .assist_single_support import AssistSingleSupport
from .bvp import CONVERGED_FACTOR, SHOOTING, damped_newton
from .checks import assist_checks
from .integrate import MAX_STEP, integrate, n_steps

_COMPLEX_STEP = 1e-30
INDEPENDENT = [Q1, Q2, Q3, Q4, Q5, Q7]
"""The angles the BVP meets at T (the rest follow from the constraints)."""
BRANCHES = {"straight": (0.0, 0.1, -0.1), "flexed": (0.6, 0.9, 0.3)}
"""The BVP's branches at L = 0.45 m, T = 0.5 s, each with the swing-knee flexions (rad) of
the linear guesses that reach it (:meth:`AssistBVP.guess`): ``"straight"``, the swing knee
within 1 deg of straight (the paper's "slight flexion of the swing leg", section 5.1), and
``"flexed"``, the swing knee flexing 73 deg. A third root, the swing knee bending backwards
60 deg (from the guess -0.3), is not a human gait and is never kept."""
DEFAULT_BRANCH = "straight"
"""The branch the text supports (docs/assist.md, "The BVP's branches"): section 5.1's slight
swing-knee flexion and small device-knee flexions, the leg tip over the ground, and knees-only
W^ad of (19) within 2 % of the paper's."""
STRAIGHT_KNEE = np.deg2rad(10.0)
"""Largest |theta_5| (swing knee) of the straight branch; beyond it a step is flexed
(theta_5 < 0) or hyperextended (theta_5 > 0)."""


def swing_knee_branch(motion: "AssistMotion") -> str:
    """``"straight"``, ``"flexed"`` or ``"hyperextended"``: the branch of a solved step by
    its swing knee theta_5 (negative: flexion)."""
    theta5 = motion.joint_angles()[:, 4]
    if theta5.max() > STRAIGHT_KNEE:
        return "hyperextended"
    return "flexed" if theta5.min() < -STRAIGHT_KNEE else "straight"


def boundary_configuration(tree: AssistTree, step_length: float, trunk_angle: float = TRUNK_ANGLE) -> np.ndarray:
    """x(0): straight human legs at +-alpha, soles flat on y = 0 ``step_length`` apart, the
    stance (front) ankle's sole point at the origin, device legs closed, knees ahead.
    x(T) is its legs relabelled with the hip moved by L (:func:`final_configuration`)."""
    p = tree.params
    if not 0 < step_length < 2 * p.leg_length:
        raise ValueError(f"step length must be in (0, {2 * p.leg_length:.3f}) m, got {step_length}")
    alpha = np.arcsin(step_length / (2 * p.leg_length))
    x = np.zeros(15)
    x[[Q1, Q2]] = alpha
    x[[Q3, Q4]] = -alpha
    x[Q5] = trunk_angle
    x[X_HIP] = -p.leg_length * np.sin(alpha)
    x[Y_HIP] = p.foot.ankle_height + p.leg_length * np.cos(alpha)
    return close_device_leg(tree, close_device_leg(tree, x, 1), 2)


def final_configuration(x0: np.ndarray, step_length: float) -> np.ndarray:
    """x(T): x(0) with the legs swapped, one step ahead (section 3.1)."""
    xT = relabel_legs(x0).copy()
    xT[X_HIP] += step_length
    return xT


@dataclass
class AssistMotion:
    """A solved (or failed) single support on its integration grid."""

    converged: bool
    residual: float
    iterations: int
    x0: np.ndarray
    xT: np.ndarray
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    xdot: np.ndarray = field(repr=False)
    reaction: np.ndarray = field(repr=False)  # (n, 9): r_1x, r_1y, m_1z, f_c1 (3), f_c2 (3)
    zmp: np.ndarray = field(repr=False)  # ahead of the stance ankle, m

    @property
    def initial_velocity(self) -> np.ndarray:
        """xdot^a (stance leg 1)."""
        return self.xdot[0]

    @property
    def final_velocity(self) -> np.ndarray:
        """xdot^b."""
        return self.xdot[-1]

    def joint_angles(self) -> np.ndarray:
        return joint_variables(self.x)

    @property
    def branch(self) -> str:
        """:func:`swing_knee_branch` of this step."""
        return swing_knee_branch(self)


class AssistBVP:
    """Shooting on the six free initial rates of the ballistic step at (L, T)."""

    def __init__(
        self,
        params: AssistParameters | None = None,
        step_length: float = 0.45,
        step_period: float = 0.5,
        max_step: float = MAX_STEP,
        trunk_angle: float = TRUNK_ANGLE,
        shooting: str = "compiled",
        start: np.ndarray | None = None,
    ):
        """``shooting``: the flow of the Newton iterations, ``"compiled"``
        (:meth:`exo_envs.gait.assist_compiled.CompiledAssist.flow`) or ``"complex_step"``
        (numpy, the reference twin); both differentiate the discrete flow by complex steps.
        ``start`` replaces x(0) by a measured configuration (stance foot flat, loops closed;
        a replanning expert's): the step then meets the nominal x(T)'s angles."""
        if not np.isfinite(step_period) or step_period <= 0:
            raise ValueError(f"step period must be > 0 s, got {step_period}")
        if shooting not in SHOOTING:
            raise ValueError(f"unknown shooting {shooting!r}; valid: {', '.join(SHOOTING)}")
        self.tree = AssistTree.from_parameters(params or AssistParameters())
        self.dynamics = AssistSingleSupport(self.tree)
        self.compiled = CompiledAssist(self.tree) if shooting == "compiled" else None
        self.L, self.T = step_length, step_period
        self.x0 = boundary_configuration(self.tree, step_length, trunk_angle)
        self.xT = final_configuration(self.x0, step_length)
        if start is not None:
            self.x0 = np.asarray(start, dtype=np.float64).copy()
        self.steps = n_steps(step_period, max_step)
        C, _ = self.dynamics.constraints(self.x0, np.zeros(15))
        self.N = null_space(C)  # (15, 6)

    def initial_state(self, u):
        return np.concatenate([self.x0, self.N @ u], -1)

    def residual(self, u, jacobian: bool = True):
        """F(u) = q(T)[independent] - x(T)[independent] and dF/du by complex steps."""
        s0 = self.initial_state(np.asarray(u))[None]
        if jacobian:
            s0 = np.tile(s0.astype(complex), (len(u), 1))
            s0[:, 15:] += 1j * _COMPLEX_STEP * self.N.T
        with np.errstate(all="ignore"):
            if self.compiled is not None:
                sT = self.compiled.flow(s0, self.T, self.steps)
            else:
                try:
                    sT = integrate(self.dynamics.rate, s0, self.T, self.steps)
                except np.linalg.LinAlgError:
                    sT = np.full_like(s0, np.nan)
        F = np.real(sT[0, INDEPENDENT]) - self.xT[INDEPENDENT]
        if not jacobian:
            return F
        return F, np.imag(sT[:, INDEPENDENT]).T / _COMPLEX_STEP

    def guess(self, knee_bend: float) -> np.ndarray:
        """Rates of the straight-line motion from x(0) to x(T), the swing knee flexing by
        ``knee_bend sin(pi t / T)`` (its rate at 0), projected on the constraints."""
        xdot = (self.xT - self.x0) / self.T
        xdot[Q4] -= knee_bend * np.pi / self.T
        return np.linalg.lstsq(self.N, xdot, rcond=None)[0]

    def rate_jacobian(self, u) -> np.ndarray:
        """dF/dxdot(0) at the initial rates N u (on the constraints' tangent space): a
        Jacobian that another start's BVP can reuse in its own coordinates (its N)."""
        return self.residual(u)[1] @ self.N.T

    def solve(
        self,
        tol: float = 1e-10,
        warm_start: "AssistMotion | None" = None,
        branch: str = DEFAULT_BRANCH,
        rate_jacobian: np.ndarray | None = None,
    ) -> AssistMotion:
        """Newton from the warm start's rates, else from the branch's guesses in turn
        (:data:`BRANCHES`); the first converged solution on ``branch`` whose swing leg tip
        (the sole under the ankle) stays over the ground is kept, else the best failure.
        ``rate_jacobian`` (:meth:`rate_jacobian` of a nearby step, e.g. the periodic one):
        first the chord method from the warm start, that Jacobian held fixed and the flow
        real (one trajectory per iteration instead of seven complex ones)."""
        if branch not in BRANCHES:
            raise ValueError(f"unknown branch {branch!r}; valid: {', '.join(BRANCHES)}")
        full = self.residual
        seeds = []  # (start, residual with its Jacobian)
        if warm_start is not None:
            u_warm = np.linalg.lstsq(self.N, warm_start.initial_velocity, rcond=None)[0]
            if rate_jacobian is not None:
                chord = rate_jacobian @ self.N
                seeds.append((u_warm, lambda u: (self.residual(u, jacobian=False), chord)))
            seeds.append((u_warm, full))
        seeds += [(self.guess(kb), full) for kb in BRANCHES[branch]]
        best, iterations = None, 0
        for u0, residual in seeds:
            u, norm, it = damped_newton(residual, u0, tol)
            iterations += it
            converged = bool(norm <= CONVERGED_FACTOR * tol)
            if best is not None and norm >= best.residual and not converged:
                continue  # a failure no better than what we have
            motion = self.trajectory(u, converged, norm, iterations)
            if converged and motion.branch == branch and assist_checks(self.tree, motion)["swing_sole_over_ground"].ok:
                best = motion
                break
            motion.converged = False  # another branch's root, or under the ground: not this branch's step
            if best is None or norm < best.residual:
                best = motion
        best.iterations = iterations
        return best

    def roots(self, starts: int = 60, seed: int = 0, tol: float = 1e-10) -> list[AssistMotion]:
        """Every root a multi-start finds: Newton from the branches' guesses
        (:data:`BRANCHES`), the backward-bending guess (-1.5 rad), and ``starts`` random
        perturbations of them (N(0, 0.5) on the six free rates); distinct roots (rates apart
        by more than 1e-6), the least swing-knee flexion first."""
        rng = np.random.default_rng(seed)
        guesses = [self.guess(kb) for kb in (*sorted({kb for b in BRANCHES.values() for kb in b}), -1.5)]
        starts_u = guesses + [guesses[k % len(guesses)] + rng.normal(0, 0.5, 6) for k in range(starts)]
        found: list[np.ndarray] = []
        motions = []
        for u0 in starts_u:
            with np.errstate(all="ignore"):
                u, norm, it = damped_newton(self.residual, u0, tol)
            if not (np.isfinite(norm) and norm <= CONVERGED_FACTOR * tol):
                continue
            if any(np.abs(u - r).max() < 1e-6 for r in found):
                continue
            found.append(u)
            motions.append(self.trajectory(u, True, norm, it))
        return sorted(motions, key=lambda m: -m.joint_angles()[:, 4].min())

    def trajectory(self, u, converged: bool, residual: float, iterations: int) -> AssistMotion:
        if self.compiled is not None:
            t = np.linspace(0.0, self.T, self.steps + 1)
            s = self.compiled.trajectory(self.initial_state(u), self.T, self.steps)
        else:
            t, s = integrate(self.dynamics.rate, self.initial_state(u), self.T, self.steps, record=True)
        x, xdot = s[:, :15], s[:, 15:]
        lam = np.full((len(s), 9), np.nan)  # (r_1, m_1z, f_c1, f_c2); NaN where the motion failed
        finite = np.isfinite(s).all(-1)
        try:
            _, lam[finite] = self.dynamics.solve(x[finite], xdot[finite])
        except np.linalg.LinAlgError:  # a diverged guess that ran into a singular configuration
            pass
        return AssistMotion(
            converged, float(residual), iterations, self.x0, self.xT, t, x, xdot, lam, self.dynamics.zmp(lam)
        )


@functools.lru_cache(maxsize=16)
def periodic_assist_step(
    params: AssistParameters = AssistParameters(),
    step_length: float = 0.45,
    step_period: float = 0.5,
    trunk_angle: float = TRUNK_ANGLE,
    branch: str = DEFAULT_BRANCH,
) -> AssistMotion:
    """The periodic ballistic single support at (L, T) on ``branch`` (:data:`BRANCHES`;
    cached: the solver's and the env's). Raises ``ValueError`` if the BVP does not converge
    there."""
    motion = AssistBVP(params, step_length, step_period, trunk_angle=trunk_angle).solve(branch=branch)
    if not motion.converged:
        where = f"the assist BVP at L={step_length} m, T={step_period} s"
        if motion.residual > 1e-8:
            raise ValueError(f"{where} did not converge (best residual {motion.residual:.2e} rad)")
        why = "puts the swing leg tip under the ground" if motion.branch == branch else f"is {motion.branch}"
        raise ValueError(f"{where} has no root on the {branch} branch: the one found {why}")
    return motion
