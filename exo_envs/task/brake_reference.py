"""BrakeWalk-v0's control step in plain Python: the reference twin of the compiled kernel
(:func:`exo_envs.task.brake_batch.control_step`, which ``tests/task/test_brake_reference.py``
compares with it), and the base of the PyBullet one (:mod:`exo_envs.task.brake_bullet`).

:class:`PlainBrakeBatch` holds a batch's arrays (those of
:class:`~exo_envs.task.brake_batch.BrakeBatch`), steps its rows one by one and does what every
engine shares: the stance foot's checks, the passive impact at touchdown (eqs. 25-26, the
locked knees held) and the relabelling of the legs. :class:`ReferenceBrakeBatch` steps the
dynamics of :class:`exo_envs.sim.torque.TorqueDynamics` by RK4, with the brakes' modes of
:mod:`exo_envs.sim.brakes` (hold up to ``brake_torque``, then slip) and the touchdown found
within the physics step, as the kernel does.
"""

from __future__ import annotations

import numpy as np

from exo_envs.model.chain import PlanarChain
from exo_envs.model.coordinates import D
from exo_envs.model.parameters import BipedModel
from exo_envs.sim.brakes import STICK_RATE, knee_rate
from exo_envs.sim.torque import TorqueDynamics

from .brake_batch import Out, Q

_SWAP = [3, 2, 1, 0, 4]  # q1 <-> q4, q2 <-> q3 (eq. 4's relabelling after an impact)


class PlainBrakeBatch:
    """The arrays of N envs (:class:`~exo_envs.task.brake_batch.BrakeBatch`'s) and :meth:`run`,
    a subclass's :meth:`_step` on each row."""

    def __init__(self, model: BipedModel, P: np.ndarray, n: int):
        self.P, self.n, self.model = P, n, model
        self.task = P[P.shape[0] - Q.SIZE :]
        self.S = np.zeros((n, 11))
        self.ENV = np.zeros((n, 4))  # stance ankle x, time in step, physical stance leg, step energy
        self.MODE = np.zeros((n, 2), np.int64)
        self.SIGMA = np.zeros((n, 2))
        self.CMD = np.zeros((n, 2), np.int64)
        self.OUT = np.zeros((n, Out.SIZE))
        self.W = np.zeros(n)
        self.dynamics = TorqueDynamics(PlanarChain.from_model(model))

    def run(self, rows, gamma: np.ndarray, commands: np.ndarray) -> np.ndarray:
        """One control step of ``rows`` with the human's torques (rows, 5) and the brakes'
        commands (rows, 2); their :class:`~exo_envs.task.brake_batch.Out` rows."""
        index = np.arange(self.n)[rows]
        for r, e in enumerate(index):
            self.CMD[e] = commands[r]
            self.OUT[e] = 0.0
            self._step(e, np.asarray(gamma[r], float))
            self.W[e] = self.OUT[e, Out.STEP_ENERGY] if self.OUT[e, Out.TOUCHDOWNS] > 0 else self.W[e]
        return self.OUT[index]

    def _step(self, e: int, gamma: np.ndarray) -> None:
        raise NotImplementedError

    def geometry(self, s: np.ndarray) -> tuple[float, float, float]:
        """Hip height, swing ankle abscissa (stance ankle at 0) and swing sole height of s."""
        m = self.model
        ls, lt, ly = m.shin.length, m.thigh.length, m.foot.ankle_height
        hip_x, hip_y = -ls * np.sin(s[0]) - lt * np.sin(s[1]), ly + ls * np.cos(s[0]) + lt * np.cos(s[1])
        return hip_y, hip_x + lt * np.sin(s[2]) + ls * np.sin(s[3]), hip_y - lt * np.cos(s[2]) - ls * np.cos(s[3]) - ly

    def landing(self, s: np.ndarray) -> float:
        """<= 0 when the swing foot lands (:func:`exo_envs.task.brake_batch._landing`)."""
        sole, clearance = self.geometry(s)[2], self.task[Q.CLEARANCE]
        return min(sole + clearance, max(sole - clearance, s[2] - s[3]))

    def foot_checks(self, reaction, cut: float, pen: np.ndarray) -> None:
        """The stance foot's graded violations at the reaction r1 (pulling, out of the friction
        cone) and ``cut``, the ankle torque asked beyond what the sole transmits."""
        rx, ry = reaction
        weight = self.task[Q.WEIGHT]
        pen[0] = max(pen[0], -ry / (0.01 * weight))
        if ry > 0:
            pen[1] = max(pen[1], (abs(rx) - self.task[Q.MU] * ry) / (0.01 * weight))
        pen[2] = max(pen[2], abs(cut) / 10.0)

    def impact(self, e: int, s: np.ndarray) -> np.ndarray:
        """The passive impact at state s (eqs. 25-26, the knees commanded locked held), the legs
        relabelled, the row's bookkeeping; s = (q, dq) on the new stance foot."""
        env, cmd, out = self.ENV[e], self.CMD[e], self.OUT[e]
        ls, lt = self.model.shin.length, self.model.thigh.length
        xd, impulses = self.dynamics.velocity_jump(*self.dynamics.full_state(s), 2, (bool(cmd[0]), bool(cmd[1])))
        trailing = ls * np.sin(s[0]) * xd[0] + lt * np.sin(s[1]) * xd[1] + xd[6]  # J_r1 xdot^+
        pen = out[Out.PENALTIES :]
        pen[6] = max(pen[6], 100.0 * max(0.0, -trailing) + max(0.0, -impulses[1]))
        step_length = lt * np.sin(s[2]) + ls * np.sin(s[3]) - ls * np.sin(s[0]) - lt * np.sin(s[1])
        env[0] += step_length
        env[2] = 1.0 - env[2]
        out[Out.TOUCHDOWNS] += 1
        out[Out.STEP_ENERGY], out[Out.STEP_LENGTH], out[Out.STEP_DURATION] = env[3], step_length, env[1]
        env[3] = 0.0
        mode = self.MODE[e]
        self.MODE[e] = [int(mode[1] != 0), int(mode[0] != 0)]  # a locked knee is at rest after the impact
        self.SIGMA[e] = self.SIGMA[e, ::-1].copy()
        cmd[:] = cmd[::-1].copy()
        return np.r_[s[_SWAP], xd[_SWAP]]


class ReferenceBrakeBatch(PlainBrakeBatch):
    """The control step on the exact dynamics, plain (the compiled kernel's twin)."""

    def _rate(self, s, gamma, slide, held):
        """ds/dt of (q, dq, E): eq. (2) with the slipping brakes' torques on the knees; dE/dt the
        human's power sum |Gamma_i dtheta_i/dt| (eqs. 31-32), the ankle's torque the transmitted one."""
        g = gamma + np.array([slide[0], 0.0, 0.0, slide[1], 0.0])
        xdd, r, lam, ankle = self.dynamics.solve(s, g, held)
        theta = s[5:10] @ D[:5, :5]
        power = np.abs(gamma[:4] * theta[:4]).sum() + abs(ankle * theta[4])
        return np.r_[s[5:10], xdd[:5], power], (r, lam, ankle)

    def _rk4(self, s, dt, gamma, slide, held):
        k1 = self._rate(s, gamma, slide, held)[0]
        k2 = self._rate(s + 0.5 * dt * k1, gamma, slide, held)[0]
        k3 = self._rate(s + 0.5 * dt * k2, gamma, slide, held)[0]
        k4 = self._rate(s + dt * k3, gamma, slide, held)[0]
        return s + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

    def _stop_knees(self, s, mode):
        """The held knees brought to rest by the inelastic jump on the stance foot."""
        held = (mode[0] == 1, mode[1] == 1)
        s[5:10] = self.dynamics.velocity_jump(*self.dynamics.full_state(s), 1, held)[0][:5]

    def _engage(self, s, mode, sigma, cmd):
        """:func:`exo_envs.sim.brakes.engage`."""
        for k in range(2):
            if cmd[k] == 0:
                mode[k] = 0
            elif mode[k] == 0:
                rate = knee_rate(s, k)
                if abs(rate) < STICK_RATE:
                    mode[k] = 1
                    self._stop_knees(s, mode)
                else:
                    mode[k], sigma[k] = 2, -np.sign(rate)

    def _hold_or_slip(self, s, mode, sigma, gamma):
        """:func:`exo_envs.sim.brakes.hold_or_slip`: the slipping torques and eq. (2)'s by-products."""
        brake = self.task[Q.BRAKE]
        for _ in range(3):
            slide = np.where(mode == 2, sigma * brake, 0.0)
            _, extra = self._rate(s, gamma, slide, (mode[0] == 1, mode[1] == 1))
            lam = extra[1]
            over = [k for k in range(2) if mode[k] == 1 and abs(lam[k]) > brake]
            if not over:
                break
            k = max(over, key=lambda k: abs(lam[k]))
            mode[k], sigma[k] = 2, np.sign(lam[k])
        return slide, extra

    def _hold_stopped(self, s, mode, sigma) -> float:
        """:func:`exo_envs.sim.brakes.hold_stopped`."""
        slip = 0.0
        for k in range(2):
            if mode[k] == 2:
                slip = max(slip, abs(knee_rate(s, k)))
                if sigma[k] * knee_rate(s, k) >= 0:
                    mode[k] = 1
                    self._stop_knees(s, mode)
        return slip

    def _touchdown_time(self, s, s1, gamma, slide, held, dt) -> float:
        """:func:`exo_envs.task.brake_batch._touchdown_time`: secant on the step size."""
        lo, f_lo, hi, f_hi = 0.0, self.landing(s), dt, self.landing(s1)
        if f_lo <= 0:
            return 0.0
        for _ in range(40):
            tau = hi - f_hi * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
            if not lo < tau < hi:
                tau = 0.5 * (lo + hi)
            f = self.landing(self._rk4(s, tau, gamma, slide, held))
            if f == 0.0 or hi - lo < 1e-12:
                return tau if f <= 0 else hi
            if f > 0:
                lo, f_lo = tau, f
            else:
                hi, f_hi = tau, f
        return hi

    def _step(self, e: int, gamma: np.ndarray) -> None:
        """:func:`exo_envs.task.brake_batch.control_step` of row ``e``."""
        s, env, mode, sigma, out = self.S[e].copy(), self.ENV[e], self.MODE[e], self.SIGMA[e], self.OUT[e]
        task = self.task
        dt, ls, lt = task[Q.DT], self.model.shin.length, self.model.thigh.length
        pen = out[Out.PENALTIES :]
        hip0 = env[0] - ls * np.sin(s[0]) - lt * np.sin(s[1])
        self.S[e] = s  # kept as it stands when the dynamics turn singular
        try:
            for _ in range(int(task[Q.SUBSTEPS])):
                self._engage(s, mode, sigma, self.CMD[e])
                slide, (r, lam, ankle) = self._hold_or_slip(s, mode, sigma, gamma)
                out[Out.BRAKE_TORQUE : Out.BRAKE_TORQUE + 2] = np.where(mode == 1, lam, slide)
                self.foot_checks(r, gamma[4] - ankle, pen)
                held = (mode[0] == 1, mode[1] == 1)
                s[10] = 0.0
                s1 = self._rk4(s, dt, gamma, slide, held)
                if not (np.all(np.isfinite(s1)) and np.all(np.abs(s1[5:10]) <= task[Q.RATE_MAX])):
                    out[Out.EVENT] = 2
                    self.S[e] = s
                    return
                hip_y, ahead, sole = self.geometry(s1)
                if self.landing(s1) <= 0 and ahead > 0 and env[1] + dt > task[Q.AFTER]:
                    tau = self._touchdown_time(s, s1, gamma, slide, held, dt)
                    s1 = self._rk4(s, tau, gamma, slide, held)
                    env[1] += tau
                    out[Out.ENERGY] += s1[10]
                    env[3] += s1[10]
                    s = np.r_[self.impact(e, s1[:10]), 0.0]
                    slide = np.where(mode == 2, sigma * task[Q.BRAKE], 0.0)
                    s1 = self._rk4(s, dt - tau, gamma, slide, (mode[0] == 1, mode[1] == 1))
                    env[1] = dt - tau
                    hip_y, ahead, sole = self.geometry(s1)
                else:
                    env[1] += dt
                    if sole < 0:
                        pen[5] = max(pen[5], 1000.0 * (-sole - task[Q.CLEARANCE]))
                out[Out.ENERGY] += s1[10]
                env[3] += s1[10]
                pen[4] = max(pen[4], self._hold_stopped(s1, mode, sigma))
                s = s1
                pen[3] = max(pen[3], -np.rad2deg(s[1] - s[0]), -np.rad2deg(s[2] - s[3]))
                if hip_y < task[Q.HIP_MIN] or abs(s[4]) > task[Q.TRUNK_MAX]:
                    out[Out.EVENT] = 1
                    break
        except np.linalg.LinAlgError:  # singular dynamics: a blow-up, as the kernel's
            out[Out.EVENT] = 2
            return
        self.S[e] = s
        out[Out.PROGRESS] = env[0] - ls * np.sin(s[0]) - lt * np.sin(s[1]) - hip0
