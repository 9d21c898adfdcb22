"""The biped's dynamics in the paper's terms, computed by Pinocchio from the URDF.

``A(x)``, ``h(x, xdot)`` (eq. 2), ``J_r1``, ``J_r2`` and the drift terms ``Jdot_ri xdot``
(eq. 3) are Pinocchio's mass matrix, nonlinear effects and ankle-frame Jacobians mapped to
the paper's coordinates by ``q_pin = P x`` (:mod:`exo_envs.model.coordinates`):
``A = P^T M P``, ``h = P^T nle``, ``J_ri = J_pin,i P``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .coordinates import PAPER_TO_PINOCCHIO as P
from .parameters import BipedModel
from .urdf import biped_urdf

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_XZ = [0, 2]  # the sagittal plane in 3-D: URDF x and z


class PinocchioBiped:
    """Pinocchio model and data of one :class:`BipedModel`."""

    def __init__(self, model: BipedModel):
        self.biped = model
        self.pin_model = pin.buildModelFromXML(biped_urdf(model))
        self.data = self.pin_model.createData()
        self.ankle_frames = [self.pin_model.getFrameId(f"ankle_{i}") for i in (1, 2)]
        expected = ["base_x", "base_z", "trunk_pitch", "hip_1", "knee_1", "hip_2", "knee_2"]
        names = [self.pin_model.names[j] for j in range(1, self.pin_model.njoints)]
        if names != expected or self.pin_model.nq != 7:
            raise RuntimeError(f"unexpected joint order in the URDF: {names}")

    def mass_matrix(self, x: np.ndarray) -> np.ndarray:
        """A(x) of eq. (2)."""
        M = pin.crba(self.pin_model, self.data, P @ x)
        M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle only
        return P.T @ M @ P

    def bias(self, x: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        """h(x, xdot) of eq. (2)."""
        return P.T @ pin.nonLinearEffects(self.pin_model, self.data, P @ x, P @ xdot)

    def gravity(self, x: np.ndarray) -> np.ndarray:
        return P.T @ pin.computeGeneralizedGravity(self.pin_model, self.data, P @ x)

    def ankle_jacobians(self, x: np.ndarray) -> list[np.ndarray]:
        """[J_r1, J_r2] of eq. (2), each 2 x 7."""
        pin.computeJointJacobians(self.pin_model, self.data, P @ x)
        pin.updateFramePlacements(self.pin_model, self.data)
        return [pin.getFrameJacobian(self.pin_model, self.data, f, _WORLD)[_XZ] @ P for f in self.ankle_frames]

    def with_stance_foot_at_rest(self, x: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        """``xdot`` with its hip velocity set so that the stance ankle does not move,
        J_r1 xdot = 0 (single support, eq. 12 in velocity form)."""
        J1 = self.ankle_jacobians(x)[0]
        out = np.array(xdot, dtype=float)
        out[5:] = -np.linalg.solve(J1[:, 5:], J1[:, :5] @ out[:5])
        return out

    def ankle_drifts(self, x: np.ndarray, xdot: np.ndarray) -> list[np.ndarray]:
        """[Jdot_r1 xdot, Jdot_r2 xdot] of eq. (3): ankle accelerations at zero xddot."""
        v = P @ xdot
        pin.forwardKinematics(self.pin_model, self.data, P @ x, v, np.zeros_like(v))
        return [
            pin.getFrameClassicalAcceleration(self.pin_model, self.data, f, _WORLD).linear[_XZ].copy()
            for f in self.ankle_frames
        ]

    def kinetic_energy(self, x: np.ndarray, xdot: np.ndarray) -> float:
        return float(pin.computeKineticEnergy(self.pin_model, self.data, P @ x, P @ xdot))

    def potential_energy(self, x: np.ndarray) -> float:
        return float(pin.computePotentialEnergy(self.pin_model, self.data, P @ x))
