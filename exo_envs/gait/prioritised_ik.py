"""Task-prioritised inverse kinematics of Soliman et al. (section II-B, eqs. 4-11) on Pinocchio.

The support foot is fixed in the world (the paper writes the kinematics in the support
foot's frame): its 6-D Jacobian's null space N (14 x 8) leaves exactly the 8 actuated
joints, and every task is written on those 8 rates z (v = N z). Two strict levels:

1. high: the COM's x, y rates and the swing sole's linear rate (5 tasks), met exactly by
   z1 = J1^+ Xdot_aug1 (eq. 9, the prior solution);
2. low: the COM's z rate, the torso's and the swing foot's angular rates (7 tasks), with
   the 3 rates left: z = z1 + P1 b*, P1 = I - J1^+ J1 (eq. 9), b* minimising eq. (11),
   ||Xdot_aug2 - J2 (z1 + P1 b)||^2 + alpha psi(qdot), by Newton steps.

Xdot_aug = Xdot_des + Omega (X_des - X) (CLIK, eq. 10; the orientation error is log3).
psi is a log barrier on the joint rates that keep each joint inside its range over one
sampling period T (the paper's ROM, section II-B-6). 12 tasks > 8 joints: the low level is
met only in the least-squares sense; :class:`IKStep` records how much of each level is met.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg import null_space

from exo_envs.model.exo3d import Exo3DParameters, exo3d_urdf

OMEGA = 50.0
"""The CLIK gain Omega = 50 I (Table I)."""
ALPHA = 1e-5
"""The barrier weight alpha (Table I)."""
SAMPLING = 0.01
"""T, the IK's sampling period (s, Table I)."""
DAMPING = 0.02
"""Damping of the high level's inverse (eq. 9's pseudo-inverse, damped: near the stretched
swing knee at landing J1 is ill-conditioned and the plain one jumps by 0.3 rad a sample)."""
LOW_DAMPING = 0.1
"""Damping of the low level's least squares (eq. 11 plus lambda^2 ||b||^2). Its torso task is
unreachable (the 4-DoF legs roll the torso to carry the COM over the support foot), and
undamped its answer jumped every 0.1-0.2 s (joint accelerations of 1,000-2,600 rad/s^2, a
hopping robot in PyBullet)."""
_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass
class IKStep:
    q: np.ndarray
    v: np.ndarray
    high_residual: float  # ||Xdot_aug1 - J1 z|| (m/s)
    low_residual: float  # ||Xdot_aug2 - J2 z||


class PrioritisedIK:
    """The kinematics of the lumped model and the two-level IK."""

    def __init__(
        self,
        params: Exo3DParameters | None = None,
        omega: float = OMEGA,
        alpha: float = ALPHA,
        sampling: float = SAMPLING,
        low_damping: float = None,
    ):
        self.params = params or Exo3DParameters()
        self.model = pin.buildModelFromXML(exo3d_urdf(self.params), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self.omega, self.alpha, self.T = omega, alpha, sampling
        self.low_damping = LOW_DAMPING if low_damping is None else low_damping
        self.sole = {s: self.model.getFrameId(f"{s}_sole") for s in ("left", "right")}
        self.torso = self.model.getFrameId("pelvis")
        self.lo = self.model.lowerPositionLimit[7:].copy()
        self.hi = self.model.upperPositionLimit[7:].copy()

    # --- kinematics ------------------------------------------------------------------------
    def update(self, q):
        pin.computeJointJacobians(self.model, self.data, q)
        pin.framesForwardKinematics(self.model, self.data, q)
        pin.centerOfMass(self.model, self.data, q)

    def frame(self, name: str):
        fid = self.sole[name] if name in self.sole else self.torso
        return self.data.oMf[fid], pin.getFrameJacobian(self.model, self.data, fid, _WORLD)

    def com(self, q) -> np.ndarray:
        return pin.centerOfMass(self.model, self.data, q).copy()

    def sole_centre_offset(self) -> np.ndarray:
        """The sole's centre (the ZMP point) ahead of the sole point under the ankle."""
        return np.array([self.params.foot_length / 2 - self.params.heel, 0.0, 0.0])

    # --- eqs. (9)-(11) ---------------------------------------------------------------------
    def step(self, q, stance: str, com_des, swing_des, swing_rate_des, torso_rot=np.eye(3), stance_pose=None) -> IKStep:
        """One sampling period: desired COM (position, velocity) (2, 3), the swing sole's
        position and rate (its sole point under the ankle), upright torso and flat feet;
        ``stance_pose`` (pin.SE3) where the support sole is held (default: where it is)."""
        swing = "right" if stance == "left" else "left"
        self.update(q)
        M_st, Js = self.frame(stance)
        if stance_pose is None:
            stance_pose = M_st.copy()
        # the support foot held where it is (its CLIK keeps the finite steps from drifting)
        v0 = np.linalg.pinv(Js) @ (
            self.omega
            * np.r_[stance_pose.translation - M_st.translation, pin.log3(stance_pose.rotation @ M_st.rotation.T)]
        )
        N = null_space(Js)  # (14, 8): the 8 actuated joints' room
        Jc_full = pin.jacobianCenterOfMass(self.model, self.data, q)
        M_sw, Jsw_full = self.frame(swing)
        M_t, Jt_full = self.frame("torso")
        Jc, Jsw, Jt = Jc_full @ N, Jsw_full @ N, Jt_full @ N
        c = self.data.com[0]
        # high level: COM x, y and the swing sole's position (CLIK, eq. 10)
        X1 = np.r_[
            com_des[1, :2] + self.omega * (com_des[0, :2] - c[:2]),
            swing_rate_des + self.omega * (swing_des - M_sw.translation),
        ]
        X1 -= np.vstack([Jc_full[:2], Jsw_full[:3]]) @ v0
        J1 = np.vstack([Jc[:2], Jsw[:3]])
        # low level: COM z, the torso's and the swing foot's orientation (flat, upright)
        X2 = np.r_[
            com_des[1, 2] + self.omega * (com_des[0, 2] - c[2]),
            self.omega * pin.log3(torso_rot @ M_t.rotation.T),
            self.omega * pin.log3(M_sw.rotation.T),
        ]
        X2 -= np.vstack([Jc_full[2:3], Jt_full[3:], Jsw_full[3:]]) @ v0
        J2 = np.vstack([Jc[2:3], Jt[3:], Jsw[3:]])
        U, sv, Vt = np.linalg.svd(J1, full_matrices=False)
        z1 = Vt.T @ (sv / (sv**2 + DAMPING**2) * (U.T @ X1))  # damped near the stretched swing knee
        P1 = np.eye(8) - Vt.T @ Vt  # an exact projector: the low level cannot disturb the high one
        b = self._low_level(q, N, z1, P1, J2, X2)
        z = z1 + P1 @ b
        qa = q[7:]
        rates = np.clip(v0[6:] + (N @ z)[6:], (self.lo - qa) / self.T, (self.hi - qa) / self.T)  # the ROM, exactly
        z = np.linalg.solve(N[6:], rates - v0[6:])
        v = v0 + N @ z
        return IKStep(
            pin.integrate(self.model, q, v * self.T),
            v,
            float(np.linalg.norm(X1 - J1 @ z)),
            float(np.linalg.norm(X2 - J2 @ z)),
        )

    def _low_level(self, q, N, z1, P1, J2, X2, iterations: int = 8):
        """b* of eq. (11) by damped Newton steps on the quadratic plus alpha psi."""
        A = J2 @ P1
        r0 = X2 - J2 @ z1
        qa = q[7:]
        lo_rate, hi_rate = (self.lo - qa) / self.T, (self.hi - qa) / self.T
        S = N[6:]  # actuated joint rates = S z

        def rates(b):
            return S @ (z1 + P1 @ b)

        damp = self.low_damping**2 * np.eye(8)
        b = np.linalg.solve(A.T @ A + damp, A.T @ r0)
        for _ in range(iterations):
            qd = rates(b)
            if not np.all((qd > lo_rate) & (qd < hi_rate)):  # pull back inside the ROM
                b *= 0.5
                continue
            g_psi = -1 / (qd - lo_rate) + 1 / (hi_rate - qd)
            h_psi = 1 / (qd - lo_rate) ** 2 + 1 / (hi_rate - qd) ** 2
            G = S @ P1
            grad = -2 * A.T @ (r0 - A @ b) + 2 * damp @ b + self.alpha * G.T @ g_psi
            H = 2 * A.T @ A + 2 * damp + self.alpha * G.T @ (h_psi[:, None] * G)
            db = -np.linalg.solve(H, grad)
            b = b + db
            if np.abs(db).max() < 1e-12:
                break
        return b

    # --- the starting posture ---------------------------------------------------------------
    def posture(self, com, left, right, iterations: int = 400) -> np.ndarray:
        """A configuration with both soles flat at ``left``, ``right`` (the sole points under
        the ankles), the COM at ``com`` and the torso upright (Gauss-Newton, soles first)."""
        q = pin.neutral(self.model)
        q[:3] = [com[0], com[1], com[2] + 0.03]
        q[7:] = np.tile([0.3, 0.0, 0.6, 0.3], 2)  # knees bent
        for _ in range(iterations):
            self.update(q)
            e, J = [], []
            for side, target in (("left", left), ("right", right)):
                M, Jf = self.frame(side)
                e += [10 * (target - M.translation), 10 * pin.log3(M.rotation.T)]
                J += [10 * Jf[:3], 10 * Jf[3:]]
            M_t, Jt = self.frame("torso")
            e += [10 * (com - self.data.com[0]), 0.1 * pin.log3(M_t.rotation.T)]  # the torso gives way
            J += [10 * pin.jacobianCenterOfMass(self.model, self.data, q), 0.1 * Jt[3:]]
            e, J = np.concatenate(e), np.vstack(J)
            if np.abs(e).max() < 1e-10:
                break
            dv = np.linalg.solve(J.T @ J + 1e-4 * np.eye(J.shape[1]), J.T @ e)  # Levenberg-Marquardt
            q = pin.integrate(self.model, q, dv * min(1.0, 0.1 / np.abs(dv).max()))  # at most 0.1 per step
        return q
