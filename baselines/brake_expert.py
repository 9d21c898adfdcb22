"""The expert of BrakeWalk-v0: virtual constraints on the periodic ballistic gait of the same
(L, T) [AF17, sec. 3.3], with the paper's brake rule (the stance knee locked from touchdown to
take-off, the swing knee free).

The stance foot's ankle cannot correct the body's fall over the foot: its torque is bounded by
the sole (the centre of pressure, eq. 17). So the expert does not track the gait in time. It
makes the shape of the body (the angles other than the stance leg's) follow the gait as a
function of the phase p, the hip's advance over the stance ankle scaled to [0, 1] over the step
(Westervelt, Grizzle & Koditschek, IEEE TAC 48(1), 2003: hybrid zero dynamics):

    y = H q - h_d(p),   ydd = -kp y - kd yd,

solved for the hip and knee torques (eq. 2 is affine in the torques:
:meth:`exo_envs.sim.torque.TorqueDynamics.solve`); a locked knee is the brake's. The ankle
gives the gait's own torque at that phase (eq. 17's COP law) plus a feedback on the phase rate
that keeps it within the sole. On the reference itself this is the ballistic gait's torques:
Gamma_5 of eq. (17), the others zero. The passive impact (eqs. 25-26) leaves the rates off the
reference's start, and the feedback brings the shape back.

It reads the env through ``env.unwrapped.state``, ``.gait``, ``.model`` and ``.dynamics``.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicHermiteSpline, interp1d

from exo_envs.sim.torque import HUMAN_TORQUES


class BrakeExpert:
    """SB3-style policy: ``predict(obs, deterministic=True) -> (action, None)``."""

    def __init__(self, env, bandwidth: float = 10.0, phase_gain: float = 300.0, blend: float = 0.5):
        """``bandwidth``: the shape feedback's natural frequency (rad/s), critically damped;
        ``phase_gain``: N m of ankle torque per unit of phase rate (1/s) off the gait's;
        ``blend``: the phase by which the shape's offset after an impact has been blended out."""
        if not (bandwidth > 0 and phase_gain >= 0 and 0 < blend <= 1):
            raise ValueError(
                f"need bandwidth > 0, phase_gain >= 0, blend in (0, 1]; got {bandwidth}, {phase_gain}, {blend}"
            )
        self.env = env.unwrapped
        self.kp, self.kd, self.kv, self.blend = bandwidth**2, 2.0 * bandwidth, phase_gain, blend
        self.correction = None  # the blend of the current step: a polynomial in p per shape angle
        self.last_time = np.inf
        m, gait = self.env.model, self.env.gait
        self.ls, self.lt = m.shin.length, m.thigh.length
        self.braked = self.env.config.brakes != "none"
        # the shape: every angle but the stance leg's (q2 too when the knee is locked: q2 = q1)
        self.shape = [2, 3, 4] if self.braked else [1, 2, 3, 4]
        self.acting = [1, 2, 3] if self.braked else [0, 1, 2, 3]  # Gamma_2..4 (and Gamma_1 if the knee is free)
        q, dq = gait.x[:, :5], gait.xdot[:, :5]
        hx, hx_rate = self._hip(q, dq)
        self.hx0, self.span = hx[0], hx[-1] - hx[0]
        p, p_rate = (hx - self.hx0) / self.span, hx_rate / self.span
        if not np.all(np.diff(p) > 0):
            raise ValueError("the gait's hip does not advance monotonically over the step: no phase")
        self.h_d = CubicHermiteSpline(p, q, dq / p_rate[:, None], axis=0)
        self.dh_d, self.ddh_d = self.h_d.derivative(1), self.h_d.derivative(2)
        self.ankle = interp1d(
            p, gait.ankle_torque, bounds_error=False, fill_value=(gait.ankle_torque[0], gait.ankle_torque[-1])
        )
        self.p_rate = interp1d(p, p_rate, bounds_error=False, fill_value=(p_rate[0], p_rate[-1]))
        self.reaction = interp1d(
            p, gait.reaction, axis=0, bounds_error=False, fill_value=(gait.reaction[0], gait.reaction[-1])
        )
        self.foot = m.foot

    def _hip(self, q, dq):
        """The hip's abscissa over the stance ankle and its rate."""
        ls, lt = self.ls, self.lt
        hx = -ls * np.sin(q[..., 0]) - lt * np.sin(q[..., 1])
        return hx, -ls * np.cos(q[..., 0]) * dq[..., 0] - lt * np.cos(q[..., 1]) * dq[..., 1]

    def _desired(self, p: float):
        """h_d and its first two derivatives in p (past the step's ends, on its end's slope)."""
        if 0.0 <= p <= 1.0:
            return self.h_d(p), self.dh_d(p), self.ddh_d(p)
        end = 0.0 if p < 0 else 1.0
        slope = self.dh_d(end)
        return self.h_d(end) + (p - end) * slope, slope, np.zeros(5)

    def torques(self, s: np.ndarray) -> np.ndarray:
        """Gamma_1..Gamma_5 (N m) at state s = (q, dq)."""
        dyn, stuck = self.env.dynamics, (self.braked, False)
        q, dq = s[:5], s[5:10]
        ls, lt = self.ls, self.lt
        hx, hx_rate = self._hip(q, dq)
        p, p_rate = (hx - self.hx0) / self.span, hx_rate / self.span
        grad = np.array([-ls * np.cos(q[0]), -lt * np.cos(q[1]), 0, 0, 0]) / self.span  # dp/dq
        curvature = (ls * np.sin(q[0]) * dq[0] ** 2 + lt * np.sin(q[1]) * dq[1] ** 2) / self.span  # dq^T (d2p/dq2) dq
        h, dh, ddh = self._desired(p)
        sh = self.shape
        if self.correction is None:  # a new step: blend the shape's offset and its slope out
            self.correction = self._blend(q[sh] - h[sh], (dq[sh] - dh[sh] * p_rate) / p_rate)
        if p < self.blend:
            h, dh, ddh = h.copy(), dh.copy(), ddh.copy()
            for j, c in zip(sh, self.correction):
                h[j] += c(p)
                dh[j] += c.deriv(1)(p)
                ddh[j] += c.deriv(2)(p)
        y, y_rate = q[sh] - h[sh], dq[sh] - dh[sh] * p_rate
        # ydd = C qdd - dh curvature - ddh p_rate^2, C = H - dh (dp/dq)
        C = np.eye(5)[sh] - np.outer(dh[sh], grad)
        target = -self.kp * y - self.kd * y_rate + dh[sh] * curvature + ddh[sh] * p_rate**2
        gamma = np.zeros(HUMAN_TORQUES)
        rx, ry = self.reaction(p)
        f = self.foot  # the centre of pressure inside the sole at the gait's reaction (eq. 17)
        gamma[4] = np.clip(self.ankle(p) + self.kv * (p_rate - self.p_rate(p)), -f.heel * ry + f.ankle_height * rx,
                           f.toe * ry + f.ankle_height * rx)  # fmt: skip
        free = dyn.solve(s, gamma, stuck)[0][:5]
        B = np.column_stack([dyn.solve(s, gamma + np.eye(HUMAN_TORQUES)[i], stuck)[0][:5] - free for i in self.acting])
        gamma[self.acting] = np.linalg.lstsq(C @ B, target - C @ free, rcond=None)[0]
        return gamma

    def _blend(self, offset: np.ndarray, slope: np.ndarray) -> list[np.poly1d]:
        """c(p) = (e + (e' + 3 e / b) p) (1 - p / b)^3 per angle: c(0) = e, c'(0) = e', and c,
        c' zero at p = b (the blend's end)."""
        w = np.poly1d([-1.0 / self.blend, 1.0]) ** 3
        return [np.poly1d([d + 3 * e / self.blend, e]) * w for e, d in zip(offset, slope)]

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        s, t = self.env.state
        if t < self.last_time:  # a touchdown (or a new episode) since the last call
            self.correction = None
        self.last_time = t
        action = self.torques(s) / np.asarray(self.env.config.torque_limits)
        if self.env.config.brakes == "learned":
            action = np.r_[action, 1.0, -1.0]  # the paper's rule
        return np.clip(action, -1.0, 1.0), None
