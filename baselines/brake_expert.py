"""The expert of BrakeWalk-v0: virtual constraints on the periodic ballistic gait of the same
(L, T) [AF17, sec. 3.3], with the paper's brake rule (the stance knee locked from touchdown to
take-off, the swing knee free).

The stance foot's ankle cannot correct the body's fall over the foot: its torque is bounded by
the sole (the centre of pressure, eq. 17). So the expert does not track the gait in time. It
makes the shape of the body (the angles other than the stance leg's) follow the gait as a
function of the phase p, the hip's advance over the stance ankle scaled to [0, 1] over the step
(Westervelt, Grizzle & Koditschek, IEEE TAC 48(1), 2003: hybrid zero dynamics):

    y = H q - h_d(p),   ydd = -kp y - kd yd,

solved for the hip and knee torques (eq. 2 is affine in the torques); a locked knee is the
brake's. The ankle gives the gait's own torque at that phase (eq. 17's COP law) plus a feedback
on the phase rate, kept within the sole. On the reference itself this is the ballistic gait's
torques: Gamma_5 of eq. (17), the others zero. The passive impact (eqs. 25-26) leaves the
shape off the gait; that offset is blended out over the first ``blend`` of the next step.

One expert serves a single env (:meth:`predict`) or a batch of envs (:meth:`actions`, for the
native vector env and residual RL): it reads their states, ``env.unwrapped.batch``.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicHermiteSpline, interp1d

from exo_envs.sim.torque import HUMAN_TORQUES
from exo_envs.sim.torque_compiled import solve_batch


class BrakeExpert:
    """SB3-style policy: ``predict(obs, deterministic=True) -> (action, None)``."""

    def __init__(self, env, bandwidth: float = 10.0, phase_gain: float = 300.0, blend: float = 0.5):
        """``env``: BrakeWalk-v0, single or its native vector env. ``bandwidth``: the shape
        feedback's natural frequency (rad/s), critically damped; ``phase_gain``: N m of ankle
        torque per unit of phase rate (1/s) off the gait's; ``blend``: the phase by which the
        shape's offset after an impact has been blended out."""
        if not (bandwidth > 0 and phase_gain >= 0 and 0 < blend <= 1):
            raise ValueError(
                f"need bandwidth > 0, phase_gain >= 0, blend in (0, 1]; got {bandwidth}, {phase_gain}, {blend}"
            )
        self.env = env.unwrapped
        first = self.env.envs[0] if hasattr(self.env, "envs") else self.env
        self.config, m, gait = first.config, first.model, first.gait
        self.kp, self.kd, self.kv, self.blend = bandwidth**2, 2.0 * bandwidth, phase_gain, blend
        self.ls, self.lt, self.foot = m.shin.length, m.thigh.length, m.foot
        self.braked = self.config.brakes != "none"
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
        ends = dict(bounds_error=False, axis=0)
        self.ankle = interp1d(p, gait.ankle_torque, fill_value=(gait.ankle_torque[0], gait.ankle_torque[-1]), **ends)
        self.p_rate = interp1d(p, p_rate, fill_value=(p_rate[0], p_rate[-1]), **ends)
        self.reaction = interp1d(p, gait.reaction, fill_value=(gait.reaction[0], gait.reaction[-1]), **ends)
        self.P = first.batch.P
        self.offset = self.slope = self.last_time = None  # per env: the shape's blend since its touchdown
        self.last_stance_x = None

    def _hip(self, q, dq):
        """The hip's abscissa over the stance ankle and its rate."""
        ls, lt = self.ls, self.lt
        hx = -ls * np.sin(q[..., 0]) - lt * np.sin(q[..., 1])
        return hx, -ls * np.cos(q[..., 0]) * dq[..., 0] - lt * np.cos(q[..., 1]) * dq[..., 1]

    def _desired(self, p: np.ndarray):
        """h_d and its first two derivatives in p (N, 5 each; past the step's ends, on its end's slope)."""
        pc = np.clip(p, 0.0, 1.0)
        h, dh, ddh = self.h_d(pc), self.dh_d(pc), self.ddh_d(pc)
        outside = (p != pc)[:, None]
        return h + (p - pc)[:, None] * dh, dh, np.where(outside, 0.0, ddh)

    def _blended(self, p, h, dh, ddh):
        """h_d + c(p) with c = (e + k p) (1 - p / b)^3, k = e' + 3 e / b: c(0) = e, c'(0) = e', and c,
        c' zero from p = b on (e, e' the shape's offset and slope at the step's start)."""
        b, e = self.blend, self.offset
        k = self.slope + 3 * e / b
        w = np.clip(1 - p / b, 0.0, None)[:, None]
        A = e + k * p[:, None]
        sh = self.shape
        h[:, sh] += A * w**3
        dh[:, sh] += k * w**3 - 3 * A * w**2 / b
        ddh[:, sh] += -6 * k * w**2 / b + 6 * A * w / b**2

    def torques(self, S: np.ndarray, t: np.ndarray, new: np.ndarray | None = None) -> np.ndarray:
        """Gamma_1..Gamma_5 (N, 5), N m, at the states S (N, 10) = (q, dq), times t (N,) in their
        steps; ``new`` (N,) marks the rows whose step began since the last call (None: those whose
        time went back)."""
        S, t = np.atleast_2d(S), np.atleast_1d(t)
        n, sh = len(S), self.shape
        q, dq = S[:, :5], S[:, 5:10]
        hx, hx_rate = self._hip(q, dq)
        p, p_rate = (hx - self.hx0) / self.span, hx_rate / self.span
        grad = np.zeros((n, 5))  # dp/dq
        grad[:, 0], grad[:, 1] = -self.ls * np.cos(q[:, 0]) / self.span, -self.lt * np.cos(q[:, 1]) / self.span
        curvature = (self.ls * np.sin(q[:, 0]) * dq[:, 0] ** 2 + self.lt * np.sin(q[:, 1]) * dq[:, 1] ** 2) / self.span
        h, dh, ddh = self._desired(p)
        if self.last_time is None or len(self.last_time) != n:
            self.offset, self.slope, self.last_time = np.zeros((n, len(sh))), np.zeros((n, len(sh))), np.full(n, np.inf)
        new = t < self.last_time if new is None else new | (t < self.last_time)
        self.offset[new] = (q[:, sh] - h[:, sh])[new]
        self.slope[new] = ((dq[:, sh] - dh[:, sh] * p_rate[:, None]) / p_rate[:, None])[new]
        self.last_time = t.copy()
        self._blended(p, h, dh, ddh)
        y, y_rate = q[:, sh] - h[:, sh], dq[:, sh] - dh[:, sh] * p_rate[:, None]
        # ydd = C qdd - dh curvature - ddh p_rate^2, C = H - dh (dp/dq)
        C = np.eye(5)[sh][None] - dh[:, sh, None] * grad[:, None, :]
        target = -self.kp * y - self.kd * y_rate + dh[:, sh] * curvature[:, None] + ddh[:, sh] * p_rate[:, None] ** 2
        gamma = np.zeros((n, HUMAN_TORQUES))
        rx, ry = self.reaction(p).T
        f = self.foot  # the centre of pressure inside the sole at the gait's reaction (eq. 17)
        low, high = -f.heel * ry + f.ankle_height * rx, f.toe * ry + f.ankle_height * rx
        gamma[:, 4] = np.clip(self.ankle(p) + self.kv * (p_rate - self.p_rate(p)), low, high)
        # eq. (2) is affine in the torques: the free accelerations and one column per acting torque
        trials = np.repeat(gamma[:, None], 1 + len(self.acting), axis=1)
        for j, i in enumerate(self.acting):
            trials[:, 1 + j, i] += 1.0
        acc = solve_batch(np.repeat(S[:, :10], trials.shape[1], axis=0), trials.reshape(-1, 5), int(self.braked), 0,
                          self.P).reshape(n, trials.shape[1], 7)[:, :, :5]  # fmt: skip
        free, B = acc[:, 0], np.swapaxes(acc[:, 1:] - acc[:, :1], 1, 2)
        gamma[:, self.acting] = np.linalg.solve(C @ B, (target - np.einsum("nij,nj->ni", C, free))[..., None])[..., 0]
        return gamma

    def actions(self, rows=slice(None)) -> np.ndarray:
        """The actions (N, action size) of the batch's ``rows``: torques over their limits, and
        with learned brakes the paper's rule (stance knee locked, swing knee free)."""
        batch = self.env.batch
        stance_x = batch.ENV[rows, 0]  # moves at each touchdown, back to 0 at each reset
        new = (
            None
            if self.last_stance_x is None or len(self.last_stance_x) != len(stance_x)
            else stance_x != self.last_stance_x
        )
        self.last_stance_x = stance_x.copy()
        a = self.torques(batch.S[rows, :10], batch.ENV[rows, 1], new) / np.asarray(self.config.torque_limits)
        if self.config.brakes == "learned":
            a = np.column_stack([a, np.ones(len(a)), -np.ones(len(a))])
        return np.clip(a, -1.0, 1.0)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.actions()[0].astype(np.float32), None
