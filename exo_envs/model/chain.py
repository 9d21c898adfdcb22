"""Closed-form dynamics of the planar 5-link chain in the paper's coordinates (eq. 2).

This is the fast implementation: vectorised over a leading batch axis and analytic in the
state (it accepts complex arrays, so complex-step derivatives of anything built on it are
exact). :class:`exo_envs.model.pinocchio_model.PinocchioBiped` computes the same terms
from the generated URDF; ``tests/model`` checks that the two agree.

Every link ``k`` has its centre of mass at ``hip + sum_j a[k, j] e(q_j)`` (see
:func:`exo_envs.model.coordinates.link_direction`), so with ``C = a^T diag(m) a`` and
``b = a^T m`` the kinetic energy ``1/2 xdot^T A xdot`` gives

- ``A[i, j] = C_ij cos(q_i - q_j) + delta_ij J_i`` (angles),
  ``A[i, xy] = b_i (-cos q_i, -sin q_i)``, ``A[xy, xy] = M I_2``;
- ``h_i = sum_j C_ij sin(q_i - q_j) qdot_j^2 - g b_i sin q_i``,
  ``h_xy = sum_j b_j (sin q_j, -cos q_j) qdot_j^2 + (0, M g)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .geometry import joint_positions
from .parameters import BipedModel


class ChainTerms(NamedTuple):
    """The terms of eqs. (2)-(3) at one state (batched)."""

    A: np.ndarray
    h: np.ndarray
    J1: np.ndarray
    J2: np.ndarray
    drift1: np.ndarray
    drift2: np.ndarray


@dataclass(frozen=True)
class PlanarChain:
    """Constant coefficients of the chain built from a :class:`BipedModel`."""

    model: BipedModel
    a: np.ndarray  # (5 links, 5 angles) centre-of-mass lever arms
    masses: np.ndarray  # (5,)
    inertias: np.ndarray  # (5,) central
    C: np.ndarray  # (5, 5)
    b: np.ndarray  # (5,)
    total_mass: float

    @classmethod
    def from_model(cls, model: BipedModel) -> "PlanarChain":
        shin, thigh, trunk = model.shin, model.thigh, model.trunk
        a = np.zeros((5, 5))
        a[0, 0], a[0, 1] = -shin.com, -thigh.length  # stance shin
        a[1, 1] = -thigh.com  # stance thigh
        a[2, 2] = -thigh.com  # swing thigh
        a[3, 2], a[3, 3] = -thigh.length, -shin.com  # swing shin
        a[4, 4] = trunk.com  # trunk with payload
        masses = np.array([shin.mass, thigh.mass, thigh.mass, shin.mass, trunk.mass])
        inertias = np.array([shin.inertia, thigh.inertia, thigh.inertia, shin.inertia, trunk.inertia])
        return cls(
            model=model,
            a=a,
            masses=masses,
            inertias=inertias,
            C=a.T @ np.diag(masses) @ a,
            b=a.T @ masses,
            total_mass=float(masses.sum()),
        )

    # --- eq. (2) and (3) terms -------------------------------------------------------------
    def terms(self, x: np.ndarray, xdot: np.ndarray) -> "ChainTerms":
        """A, h (eq. 2), J_r1, J_r2 and Jdot_ri xdot (eq. 3) in one pass (shared trig)."""
        q, w2 = x[..., :5], xdot[..., :5] ** 2
        g, ls, lt = self.model.gravity, self.model.shin.length, self.model.thigh.length
        c, s = np.cos(q), np.sin(q)
        cdq = c[..., :, None] * c[..., None, :] + s[..., :, None] * s[..., None, :]  # cos(qi - qj)
        sdq = s[..., :, None] * c[..., None, :] - c[..., :, None] * s[..., None, :]  # sin(qi - qj)
        batch, dtype = q.shape[:-1], np.result_type(x, xdot)
        A = np.zeros(batch + (7, 7), dtype=dtype)
        A[..., :5, :5] = self.C * cdq + np.diag(self.inertias)
        A[..., :5, 5] = A[..., 5, :5] = -self.b * c
        A[..., :5, 6] = A[..., 6, :5] = -self.b * s
        A[..., 5, 5] = A[..., 6, 6] = self.total_mass
        h = np.empty(batch + (7,), dtype=dtype)
        h[..., :5] = np.einsum("...ij,...j->...i", self.C * sdq, w2) - g * self.b * s
        h[..., 5] = np.sum(self.b * s * w2, axis=-1)
        h[..., 6] = self.total_mass * g - np.sum(self.b * c * w2, axis=-1)
        J1 = np.zeros(batch + (2, 7), dtype=dtype)
        J2 = np.zeros_like(J1)
        for J, (shin, thigh) in ((J1, (0, 1)), (J2, (3, 2))):
            J[..., 0, shin], J[..., 1, shin] = ls * c[..., shin], ls * s[..., shin]
            J[..., 0, thigh], J[..., 1, thigh] = lt * c[..., thigh], lt * s[..., thigh]
            J[..., 0, 5] = J[..., 1, 6] = 1.0
        # Jdot xdot = -ls e''(q_shin) dq_shin^2 - lt e''(q_thigh) dq_thigh^2, e'' = -e
        ex, ey = -s * w2, c * w2
        drift1 = np.stack([ls * ex[..., 0] + lt * ex[..., 1], ls * ey[..., 0] + lt * ey[..., 1]], axis=-1)
        drift2 = np.stack([ls * ex[..., 3] + lt * ex[..., 2], ls * ey[..., 3] + lt * ey[..., 2]], axis=-1)
        return ChainTerms(A, h, J1, J2, drift1, drift2)

    def mass_matrix(self, x: np.ndarray) -> np.ndarray:
        """A(x) of eq. (2), shape (..., 7, 7)."""
        return self.terms(x, np.zeros_like(x)).A

    def bias(self, x: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        """h(x, xdot) of eq. (2): Coriolis, centrifugal and gravity terms, shape (..., 7)."""
        return self.terms(x, xdot).h

    def ankle_jacobians(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """J_r1, J_r2 of eq. (2): d(ankle)/dx, each (..., 2, 7)."""
        t = self.terms(x, np.zeros_like(x))
        return t.J1, t.J2

    def ankle_drifts(self, x: np.ndarray, xdot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Jdot_r1 xdot and Jdot_r2 xdot of eq. (3), each (..., 2)."""
        t = self.terms(x, xdot)
        return t.drift1, t.drift2

    def ankle_positions(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ankle of leg 1 (q1, q2) and of leg 2 (q3, q4), each (..., 2)."""
        p = joint_positions(self.model, x)
        return p["ankle_1"], p["ankle_2"]

    # --- energy ----------------------------------------------------------------------------
    def kinetic_energy(self, x: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        return 0.5 * np.einsum("...i,...ij,...j->...", xdot, self.mass_matrix(x), xdot)

    def potential_energy(self, x: np.ndarray) -> np.ndarray:
        g = self.model.gravity
        return g * (self.total_mass * x[..., 6] + np.sum(self.b * np.cos(x[..., :5]), axis=-1))
