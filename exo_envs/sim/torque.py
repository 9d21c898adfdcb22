"""Single support of Aoustin & Formalskii 2017's biped driven by joint torques, with brake-lock knees: the
dynamics of BrakeWalk-v0, plain and readable (the compiled twin, which ``tests/sim`` compare
with it, is :mod:`exo_envs.sim.torque_compiled`).

The state is ``s = (q1..q5, dq1..dq5)``, the stance ankle at rest at (0, l_y) (eq. 12). Eq. (2)
with the human's torques Gamma_1..Gamma_5 given (the swing foot is massless, so Gamma_6 acts on
nothing in single support) and a brake holding each knee k of the set ``stuck``:

    A xddot + h = D Gamma + J_r1^T r1 + sum_k D_k lambda_k        (2)
    J_r1 xddot = -Jdot_r1 xdot                                     (12)
    D_k^T xddot = 0, k stuck                                       (14)

(k = 0 the stance knee theta_1, k = 1 the swing knee theta_4; lambda_k is the brake's torque.)
The flat stance foot transmits Gamma_5 only while the centre of pressure l_x = (Gamma_5 - l_y
r_1x) / r_1y stays under the sole, in [-l_f, L_f]: a larger torque is cut to the COP law (17)
at the sole's edge, where the foot would start to tip.

The touchdown of the swing foot is the paper's passive impact (sub-phase 2, eqs. 25-26): no
torque of the human, the reaction impulse I_r2 at the new stance foot and an impulsive torque
I_k at each locked knee:

    A (xdot^+ - xdot^-) = J_r2^T I_r2 + sum_k D_k I_k,   J_r2 xdot^+ = 0,   D_k^T xdot^+ = 0.

A brake that starts to hold a moving knee stops it the same way (:meth:`velocity_jump` with
J_r1 instead of J_r2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.model.chain import PlanarChain
from exo_envs.model.coordinates import D
from exo_envs.model.geometry import stance_state

BRAKE_JOINTS = (0, 3)
"""The joint (column of D, eq. 7) each brake holds: theta_1 (stance knee), theta_4 (swing knee)."""
HUMAN_TORQUES = 5
"""Gamma_1..Gamma_5 of eq. (2): stance knee, stance hip, swing hip, swing knee, stance ankle."""


@dataclass(frozen=True)
class TorqueDynamics:
    """Eqs. (2), (12), (14) with joint torques, and the velocity jumps of (25)-(26)."""

    chain: PlanarChain

    def full_state(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Paper coordinates x, xdot (7 each) of ``s``, the stance ankle at (0, l_y)."""
        return stance_state(self.chain.model, s[:5], s[5:10])

    def solve(self, s: np.ndarray, gamma: np.ndarray, stuck) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """xddot (7), r1 (2), the brakes' torques lambda (2; 0 for a brake not holding) and the
        ankle torque the sole transmits (N m) at state s under the torques ``gamma``
        (Gamma_1..Gamma_5, N m) with the brakes ``stuck`` (2 bools) holding their knees."""
        x, xd = self.full_state(s)
        t = self.chain.terms(x, xd)
        foot = self.chain.model.foot
        held = [BRAKE_JOINTS[k] for k in range(2) if stuck[k]]
        n = 9 + len(held)
        K = np.zeros((n, n))
        K[:7, :7] = t.A
        K[:7, 7:9] = -t.J1.T
        K[7:9, :7] = t.J1
        rhs = np.zeros(n)
        rhs[:7] = D[:, :HUMAN_TORQUES] @ gamma - t.h
        rhs[7:9] = -t.drift1
        for i, j in enumerate(held):
            K[:7, 9 + i] = -D[:, j]
            K[9 + i, :7] = D[:, j]
        sol = np.linalg.solve(K, rhs)
        ankle = float(gamma[4])
        rx, ry = sol[7:9]
        cop = (ankle - foot.ankle_height * rx) / ry if ry > 0 else 0.0
        edge = float(np.clip(cop, -foot.heel, foot.toe))
        if edge != cop:  # the COP law (17) at the sole's edge: Gamma_5 = l_x r_1y + l_y r_1x
            K[:7, 7:9] -= np.outer(D[:, 4], [foot.ankle_height, edge])
            sol = np.linalg.solve(K, rhs - np.r_[D[:, 4] * gamma[4], np.zeros(n - 7)])
            ankle = edge * sol[8] + foot.ankle_height * sol[7]
        lam = np.zeros(2)
        lam[[k for k in range(2) if stuck[k]]] = sol[9:]
        return sol[:7], sol[7:9], lam, ankle

    def rate(self, s: np.ndarray, gamma: np.ndarray, stuck) -> np.ndarray:
        """ds/dt."""
        return np.concatenate([s[5:10], self.solve(s, gamma, stuck)[0][:5]])

    def velocity_jump(self, x: np.ndarray, xdot: np.ndarray, foot: int, locked) -> tuple[np.ndarray, np.ndarray]:
        """xdot after an inelastic jump that brings the ankle of leg ``foot`` (1 or 2) and every
        ``locked`` knee (2 bools) to rest, and the impulses (I_r (2), I_k of each knee (2)):
        eqs. (25)-(26) for ``foot = 2``."""
        t = self.chain.terms(x, xdot)
        J = t.J1 if foot == 1 else t.J2
        held = [BRAKE_JOINTS[k] for k in range(2) if locked[k]]
        n = 9 + len(held)
        K = np.zeros((n, n))
        K[:7, :7] = t.A
        K[:7, 7:9] = -J.T
        K[7:9, :7] = J
        rhs = np.zeros(n)
        rhs[:7] = t.A @ xdot
        for i, j in enumerate(held):
            K[:7, 9 + i] = -D[:, j]
            K[9 + i, :7] = D[:, j]
        sol = np.linalg.solve(K, rhs)
        impulses = np.zeros(2)
        impulses[[k for k in range(2) if locked[k]]] = sol[9:]
        return sol[:7], np.concatenate([sol[7:9], impulses])
