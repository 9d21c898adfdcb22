"""Ballistic single support (Aoustin & Formalskii 2017, eqs. 11-18) and its boundary value problem (sec. 3.3).

State ``s = (q1..q5, dq1..dq5)``: the five absolute angles and their rates; the hip follows
from the stance leg (its ankle is fixed at ``(0, l_y)``), so the stance-foot constraint
(12) holds by construction at position and velocity level and the acceleration solves

    A xddot - [D5 l_y + J_r11^T, D5 l_x + J_r12^T] r1 - D1 Gamma_1 = -h     (18)
    J_r1 xddot = -Jdot_r1 xdot                                              (12)
    Gamma_1 = 0 (13, biped alone)   or   D1^T xddot = 0 (14, braked knee)

for ``xddot``, the ground reaction ``r1`` and the brake torque ``Gamma_1``. Everything is
vectorised over a leading batch axis and analytic, so the shooting Jacobian is obtained
exactly by complex-step differentiation through the fixed-step integrator (the discrete
variational equations), in the same batched pass as the residual.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.model.chain import PlanarChain
from exo_envs.model.coordinates import D
from exo_envs.model.gait import ankle_torque, cop_abscissa
from exo_envs.model.geometry import stance_state


@dataclass(frozen=True)
class SingleSupport:
    """Equations (11)-(18) for one model and step period."""

    chain: PlanarChain
    step_period: float

    @property
    def knee_locked(self) -> bool:
        """Eq. (14) (exoskeleton brake) instead of eq. (13)."""
        return self.chain.model.has_exoskeleton

    def full_state(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Paper coordinates x and xdot (7 each) of a reduced state ``s``: the hip sits
        where the stance leg puts it, its ankle fixed at (0, l_y)."""
        return stance_state(self.chain.model, s[..., :5], s[..., 5:])

    def solve(self, t, s: np.ndarray):
        """xddot (..., 7), r1 (..., 2), Gamma_1 (...,) and Gamma_5 (...,) at time t."""
        m = self.chain.model
        x, xd = self.full_state(s)
        terms = self.chain.terms(x, xd)
        J1 = terms.J1
        lx = np.asarray(cop_abscissa(m, np.asarray(t) / self.step_period))
        ly = m.foot.ankle_height
        n = 10 if self.knee_locked else 9
        K = np.zeros(x.shape[:-1] + (n, n), dtype=terms.A.dtype)
        K[..., :7, :7] = terms.A
        K[..., :7, 7] = -(J1[..., 0, :] + ly * D[:, 4])
        K[..., :7, 8] = -(J1[..., 1, :] + lx[..., None] * D[:, 4])
        K[..., 7:9, :7] = J1
        rhs = np.zeros(x.shape[:-1] + (n,), dtype=terms.A.dtype)
        rhs[..., :7] = -terms.h
        rhs[..., 7:9] = -terms.drift1
        if self.knee_locked:
            K[..., :7, 9] = -D[:, 0]
            K[..., 9, :7] = D[:, 0]
        sol = np.linalg.solve(K, rhs[..., None])[..., 0]
        r1 = sol[..., 7:9]
        brake = sol[..., 9] if self.knee_locked else np.zeros_like(sol[..., 0])
        return sol[..., :7], r1, brake, ankle_torque(lx, ly, r1)

    def rate(self, t, s: np.ndarray) -> np.ndarray:
        """ds/dt."""
        xdd = self.solve(t, s)[0]
        return np.concatenate([s[..., 5:], xdd[..., :5]], axis=-1)
