"""The boundary value problem of the ballistic step (Aoustin & Formalskii 2017, section 3.3).

Find the initial joint velocities such that the ballistic motion (11)-(18) started from
x(0) reaches x(T) at time T: five unknowns for the biped alone, four with the braked knee
(theta1_dot(0) = 0). Newton shooting with the exact Jacobian of the discrete flow
(complex step through the fixed-step integrator); a collocation solution of the same BVP
(``scipy.integrate.solve_bvp``) from a human-like guess (swing knee bent forward) seeds it
when no warm start is given, which selects the human-like branch. The branch is then
checked a posteriori (:func:`exo_envs.gait.checks.gait_checks`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_bvp
from scipy.interpolate import CubicHermiteSpline

from exo_envs.model.chain import PlanarChain
from exo_envs.model.energy import single_support_work
from exo_envs.model.gait import TRUNK_ANGLE, boundary_configurations
from exo_envs.model.parameters import BipedModel

from .checks import Check, gait_checks
from .compiled import flow_batch, flow_record, parameters
from .compiled import rate as compiled_rate
from .integrate import ballistic_step, integrate, n_steps
from .single_support import SingleSupport

_COMPLEX_STEP = 1e-30
CONVERGED_FACTOR = 10.0
"""A BVP counts as converged when its residual is within this factor of the Newton tolerance."""
SHOOTING = ("complex_step", "compiled")
GUESS_KNEE_BEND = 0.7
"""Peak swing-knee flexion (rad) of the collocation guess: selects the human-like branch."""
SEED_KNEE_BENDS = (GUESS_KNEE_BEND, 0.9, 0.5, 1.1, 0.35)
"""Knee bends tried in turn until the solution's swing knee bends forward."""
NEWTON_ITERATIONS = 12
"""Newton's iteration budget from a seed (damped: each iteration halves its step until |F| falls)."""
WARM_START_ITERATIONS = 6
"""Newton iterations from a warm start's own rates before its continuation is tried: near
it Newton converges in at most 4 (the expert's replanning, reset noise 0.03); along a sweep
of the biped alone it may creep for 12 to a miss (1.4e-9 at T = 0.44 s), the continuation
then converging in 1-2."""


def damped_newton(residual, u0: np.ndarray, tol: float = 1e-10, max_iter: int = NEWTON_ITERATIONS):
    """Newton iterations on ``residual(u) -> (F, dF/du)`` with step halving until |F|_inf
    falls by a quarter of the step; returns (u, |F|_inf, iterations)."""
    u = np.asarray(u0, dtype=float)
    F, J = residual(u)
    norm = np.abs(F).max() if np.all(np.isfinite(F)) else np.inf
    it = 0
    while norm > tol and it < max_iter:
        it += 1
        try:
            du = np.linalg.solve(J, -F)
        except (np.linalg.LinAlgError, ValueError):
            break
        lam = 1.0
        while lam > 1 / 64:
            u_try = u + lam * du
            F_try, J_try = residual(u_try)
            if np.all(np.isfinite(F_try)) and np.abs(F_try).max() < (1 - 0.25 * lam) * norm:
                break
            lam /= 2
        else:
            break
        u, F, J, norm = u_try, F_try, J_try, np.abs(F_try).max()
    return u, norm, it


@dataclass
class BallisticMotion:
    """A solved (or failed) single support: the trajectory on a fine grid and its energy."""

    converged: bool
    residual: float  # max |q(T) - q_target| (rad)
    iterations: int
    initial_velocity: np.ndarray  # xdot^a, paper coordinates (7)
    final_velocity: np.ndarray  # xdot^b (7)
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)  # (n, 7)
    xdot: np.ndarray = field(repr=False)  # (n, 7)
    reaction: np.ndarray = field(repr=False)  # r1 (n, 2), N
    brake_torque: np.ndarray = field(repr=False)  # Gamma_1 (n,), N m
    ankle_torque: np.ndarray = field(repr=False)  # Gamma_5 (n,), N m
    W_ss: float = float("nan")
    checks: dict[str, Check] = field(default_factory=dict)
    message: str = ""


def start_rate_basis(knee_locked: bool) -> np.ndarray:
    """S with the single support's initial joint rates dq1..dq5 = S u: u = (dq1 = dq2, dq3,
    dq4, dq5) with the braked stance knee (theta1_dot = 0), u = dq1..dq5 alone."""
    if not knee_locked:
        return np.eye(5)
    S = np.eye(5)[:, [0, 2, 3, 4]]
    S[1, 0] = 1.0
    return S


class BallisticBVP:
    """Shooting on the initial joint velocities for one model, step length and period."""

    def __init__(
        self,
        model: BipedModel,
        step_length: float,
        step_period: float,
        max_step: float | None = None,
        trunk_angle: float = TRUNK_ANGLE,
        start: np.ndarray | None = None,
        shooting: str = "complex_step",
    ):
        """``start`` replaces the angles of x(0) (an off-nominal start: the expert's replanning).
        ``shooting``: the flow of the Newton iterations and of the recorded motion,
        ``"complex_step"`` (the reference, numpy) or ``"compiled"``
        (:mod:`exo_envs.gait.compiled`, the expert's); both differentiate the discrete flow
        exactly by complex steps."""
        if shooting not in SHOOTING:
            raise ValueError(f"unknown shooting {shooting!r}; valid: {', '.join(SHOOTING)}")
        self.shooting = shooting
        self.model = model
        self.dynamics = SingleSupport(PlanarChain.from_model(model), step_period)
        self.T = step_period
        self.x0, self.xT = boundary_configurations(model, step_length, trunk_angle)
        if start is not None:
            self.x0 = np.concatenate([np.asarray(start, float)[:5], self.x0[5:]])
        locked = self.dynamics.knee_locked
        self.steps = n_steps(step_period, ballistic_step(locked) if max_step is None else max_step)
        # initial rates w = S u; residual on the angles `free` at T
        self.S = start_rate_basis(locked)
        self.free = [0, 2, 3, 4] if locked else [0, 1, 2, 3, 4]
        self._P = parameters(model, step_period) if shooting == "compiled" else None

    # --- shooting -------------------------------------------------------------------------
    def initial_state(self, u: np.ndarray) -> np.ndarray:
        return np.concatenate([self.x0[:5], self.S @ u])

    def residual(self, u: np.ndarray, jacobian: bool = True):
        """F(u) = q(T)[free] - x(T)[free] and, with ``jacobian``, dF/du (complex steps, one
        batch row per unknown, through the numpy or the compiled flow)."""
        s0 = self.initial_state(u)[None]
        if jacobian:
            s0 = np.tile(s0.astype(complex), (len(u), 1))
            s0[:, 5:] += 1j * _COMPLEX_STEP * self.S.T
        sT = self._flow(s0)
        F = np.real(sT[0, self.free]) - self.xT[self.free]
        if not jacobian:
            return F
        return F, np.imag(sT[:, self.free]).T / _COMPLEX_STEP

    def _flow(self, batch: np.ndarray) -> np.ndarray:
        """States (q, dq) at T of a batch of initial states; NaN where the motion fails."""
        if self.shooting == "compiled":
            with_work = np.hstack([batch, np.zeros((len(batch), 1), batch.dtype)])  # + W_ss, unused here
            return flow_batch(with_work, self._P, self.T / self.steps, self.steps)[:, :10]
        with np.errstate(all="ignore"):  # a diverging guess shows as a non-finite residual
            try:
                return integrate(self.dynamics.rate, batch, self.T, self.steps)
            except np.linalg.LinAlgError:  # a singular configuration on the way: not a solution
                return np.full(batch.shape, np.nan, batch.dtype)

    def newton(self, u0: np.ndarray, tol: float = 1e-10, max_iter: int = NEWTON_ITERATIONS):
        """Damped Newton iterations on :meth:`residual`; returns (u, |F|_inf, iterations)."""
        return damped_newton(self.residual, u0, tol, max_iter)

    # --- seeding --------------------------------------------------------------------------
    def collocation_guess(self, knee_bend: float = GUESS_KNEE_BEND, nodes: int = 41) -> np.ndarray:
        """Initial joint rates from ``solve_bvp`` started at a human-like guess: angles
        linear in time, the swing knee flexed by ``knee_bend * sin(pi t / T)``."""
        t = np.linspace(0.0, self.T, nodes)
        s = t / self.T
        dq = self.xT[:5] - self.x0[:5]
        q = self.x0[:5, None] + dq[:, None] * s
        w = np.repeat(dq[:, None] / self.T, nodes, axis=1)
        q[3] -= knee_bend * np.sin(np.pi * s)
        w[3] -= knee_bend * np.pi / self.T * np.cos(np.pi * s)
        return self._collocate(t, np.vstack([q, w]))

    def continuation_guess(self, previous: "BallisticMotion", nodes: int = 41) -> np.ndarray:
        """Initial joint rates from ``solve_bvp`` started at a neighbouring solution, its time
        rescaled to T and its boundary angles blended onto this problem's."""
        s_prev = previous.t / previous.t[-1]
        s = np.linspace(0.0, 1.0, nodes)
        q_prev = np.array([np.interp(s, s_prev, previous.x[:, i]) for i in range(5)])
        w_prev = np.array([np.interp(s, s_prev, previous.xdot[:, i]) for i in range(5)])
        x0p, xTp = previous.x[0, :5], previous.x[-1, :5]
        q = q_prev + np.outer(self.x0[:5] - x0p, 1 - s) + np.outer(self.xT[:5] - xTp, s)
        w = w_prev * previous.t[-1] / self.T + np.outer(self.xT[:5] - xTp - self.x0[:5] + x0p, np.ones(nodes)) / self.T
        return self._collocate(s * self.T, np.vstack([q, w]))

    def _collocate(self, t: np.ndarray, y: np.ndarray) -> np.ndarray:
        locked = self.dynamics.knee_locked

        def bc(ya, yb):
            start = ya[:5] - self.x0[:5]
            end = yb[self.free] - self.xT[self.free]
            return np.concatenate([start, [ya[5] - ya[6]] if locked else [], end])

        with np.errstate(all="ignore"):
            try:
                sol = solve_bvp(lambda tt, yy: self.dynamics.rate(tt, yy.T).T, bc, t, y, tol=1e-6, max_nodes=2000)
            except np.linalg.LinAlgError:  # the guess crosses a singular configuration
                return np.linalg.lstsq(self.S, y[5:, 0], rcond=None)[0]
        return np.linalg.lstsq(self.S, sol.sol(0.0)[5:], rcond=None)[0]

    def solve(self, warm_start: "BallisticMotion | None" = None, tol: float = 1e-10) -> BallisticMotion:
        """Solve the BVP on the human-like branch.

        Seeds, in order: the initial rates of a neighbouring solution ``warm_start`` and
        their continuation (along a sweep, or the expert's replanning), then human-like
        guesses with several knee bends. The first converged
        solution whose swing knee bends forward is kept; otherwise the last converged one
        (its checks say what is wrong), otherwise the best failure."""
        seeds = []  # (guess, Newton's iteration budget)
        if warm_start is not None:  # its own initial rates (cheap, enough near it), then its continuation
            seeds += [
                (
                    lambda: np.linalg.lstsq(self.S, warm_start.initial_velocity[:5], rcond=None)[0],
                    WARM_START_ITERATIONS,
                ),
                (lambda: self.continuation_guess(warm_start), NEWTON_ITERATIONS),
            ]
        seeds += [(lambda kb=kb: self.collocation_guess(kb), NEWTON_ITERATIONS) for kb in SEED_KNEE_BENDS]
        best, iterations = None, 0
        for seed, budget in seeds:
            u, norm, it = self.newton(seed(), tol=tol, max_iter=budget)
            iterations += it
            converged = bool(norm <= CONVERGED_FACTOR * tol)
            if converged or best is None or (not best.converged and norm < best.residual):
                motion = self.trajectory(u, converged, norm, iterations)
                if best is None or converged or not best.converged:
                    best = motion
                if converged and motion.checks["swing_knee_bends_forward"].ok:
                    break
        best.iterations = iterations
        return best

    # --- the solved motion ------------------------------------------------------------------
    def trajectory(self, u: np.ndarray, converged: bool, residual: float, iterations: int, samples: int = 2001):
        """Record the motion from the initial rates ``S u`` on a fine time grid."""
        dyn = self.dynamics
        with np.errstate(all="ignore"):
            if self.shooting == "compiled":
                t_steps = np.linspace(0.0, self.T, self.steps + 1)
                states = flow_record(np.append(self.initial_state(u), 0.0), self._P, self.T / self.steps, self.steps)
                s_steps = states[:, :10]
                rates = np.stack([compiled_rate(tt, ss, self._P)[0][:10] for tt, ss in zip(t_steps, states)])
            else:
                t_steps, s_steps = integrate(dyn.rate, self.initial_state(u), self.T, self.steps, record=True)
                rates = np.stack([dyn.rate(tt, ss) for tt, ss in zip(t_steps, s_steps)])
            t = np.linspace(0.0, self.T, samples)
            s = CubicHermiteSpline(t_steps, s_steps, rates, axis=0)(t)
            s[-1] = s_steps[-1]
            x, xdot = dyn.full_state(s)
            _, reaction, brake, gamma5 = dyn.solve(t, s)
        motion = BallisticMotion(
            converged=converged,
            residual=float(residual),
            iterations=iterations,
            initial_velocity=xdot[0],
            final_velocity=xdot[-1],
            t=t,
            x=x,
            xdot=xdot,
            reaction=reaction,
            brake_torque=brake,
            ankle_torque=gamma5,
            W_ss=single_support_work(t, gamma5, xdot[:, 0]),
            message="" if converged else f"shooting did not converge: residual {residual:.3e} rad",
        )
        if converged:
            motion.checks = gait_checks(self.model, motion)
        return motion


@functools.lru_cache(maxsize=32)
def periodic_gait(model: BipedModel, step_length: float, step_period: float) -> BallisticMotion:
    """The periodic ballistic step at (L, T) on the human-like branch (cached: it defines
    every env's start state). Raises ``ValueError`` if the BVP does not converge."""
    motion = BallisticBVP(model, step_length, step_period).solve()
    if not motion.converged:
        raise ValueError(f"no periodic ballistic gait at L={step_length} m, T={step_period} s: {motion.message}")
    return motion
