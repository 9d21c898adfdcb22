"""The assist tree in Pinocchio: A, h of eq. (3) and the constrained dynamics of eqs.
(7)-(8) by Pinocchio's own ``constraintDynamics`` (the stance sole welded to the ground,
each cut welded shut, 6-D constraints in the sagittal plane), the oracle of
:class:`exo_envs.gait.assist_single_support.AssistSingleSupport`'s KKT solve (``tests/model``).

Coordinates: q_pin = P x with P from :data:`exo_envs.model.assist.urdf.JOINT_ANGLES`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from exo_envs.model.assist.parameters import N_COORDINATES, AssistParameters
from exo_envs.model.assist.urdf import JOINT_ANGLES, assist_urdf


class PinocchioAssist:
    """Pinocchio model and data of one :class:`AssistParameters`."""

    def __init__(self, params: AssistParameters):
        self.params = params
        self.pin_model = pin.buildModelFromXML(assist_urdf(params))
        self.data = self.pin_model.createData()
        names = [self.pin_model.names[j] for j in range(1, self.pin_model.njoints)]
        if self.pin_model.nq != N_COORDINATES or set(names) != set(JOINT_ANGLES):
            raise RuntimeError(f"unexpected joints in the URDF: {names}")
        self.P = np.zeros((N_COORDINATES, N_COORDINATES))
        for row, name in enumerate(names):
            for sign, k in JOINT_ANGLES[name]:
                self.P[self.pin_model.idx_qs[self.pin_model.getJointId(name)], k] = sign
        self.constraints = self._constraints()
        self.constraint_data = pin.StdVec_RigidConstraintData()
        for c in self.constraints:
            self.constraint_data.append(c.createData())
        pin.initConstraintDynamics(self.pin_model, self.data, self.constraints, self.constraint_data)

    def _frame(self, name):
        f = self.pin_model.frames[self.pin_model.getFrameId(name)]
        return f.parentJoint, f.placement

    def _constraints(self):
        out = pin.StdVec_RigidConstraintModel()
        j, placement = self._frame("sole_1")
        ground = pin.SE3(np.eye(3), placement.translation * 0)  # set at the state (see `constrained`)
        out.append(
            pin.RigidConstraintModel(
                pin.ContactType.CONTACT_6D, self.pin_model, j, placement, 0, ground, pin.ReferenceFrame.LOCAL
            )
        )
        for i in (1, 2):
            j1, p1 = self._frame(f"cut_up_{i}")
            j2, p2 = self._frame(f"cut_low_{i}")
            out.append(
                pin.RigidConstraintModel(
                    pin.ContactType.CONTACT_6D, self.pin_model, j1, p1, j2, p2, pin.ReferenceFrame.LOCAL
                )
            )
        return out

    def mass_matrix(self, x):
        """A(x) of eq. (3) in paper coordinates: P^T M P."""
        M = pin.crba(self.pin_model, self.data, self.P @ x)
        M = np.triu(M) + np.triu(M, 1).T
        return self.P.T @ M @ self.P

    def bias(self, x, xdot):
        """h(x, xdot) of eq. (3): P^T nle."""
        return self.P.T @ pin.nonLinearEffects(self.pin_model, self.data, self.P @ x, self.P @ xdot)

    def frame_position(self, x, name: str) -> np.ndarray:
        """(x, y) of a frame of the URDF in the paper's plane."""
        pin.framesForwardKinematics(self.pin_model, self.data, self.P @ x)
        return self.data.oMf[self.pin_model.getFrameId(name)].translation[[0, 2]].copy()

    def constrained_acceleration(self, x, xdot, accuracy: float = 1e-12) -> np.ndarray:
        """xddot of eqs. (7)-(8) with Gamma = 0, by ``pin.constraintDynamics`` (the stance
        sole welded where it is)."""
        q = self.P @ x
        pin.framesForwardKinematics(self.pin_model, self.data, q)
        sole = self.data.oMf[self.pin_model.getFrameId("sole_1")]
        self.constraints[0].joint2_placement = sole.copy()
        prox = pin.ProximalSettings(accuracy, 1e-10, 200)
        a = pin.constraintDynamics(
            self.pin_model,
            self.data,
            q,
            self.P @ xdot,
            np.zeros(N_COORDINATES),
            self.constraints,
            self.constraint_data,
            prox,
        )
        return np.linalg.solve(self.P, a)
