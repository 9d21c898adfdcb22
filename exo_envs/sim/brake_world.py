"""BrakeWalk-v0's single support in PyBullet: the biped driven by joint torques, its knee brakes
as PyBullet's own motors (Aoustin & Formalskii 2017's eqs. 2, 12, 14 and 17, simulated; the
exact twin is :mod:`exo_envs.sim.torque`).

The URDF and the stance foot are :class:`~exo_envs.sim.world.BipedWorld`'s: the stance ankle
held by a point-to-point constraint, no collision shapes. Here:

- the human's torques Gamma_1..Gamma_4 act on the knees and hips (TORQUE_CONTROL; the joints'
  angles are the paper's theta_i, eq. 4), Gamma_5 on the stance shin, cut to the COP law (17)
  at the sole's edge from the reaction measured at the previous physics step;
- a locked brake is a zero-velocity motor of force ``brake_torque`` on its knee: it holds up to
  that torque and slips beyond, against the knee's motion, so it never adds energy. The knee
  torque of the human acts beside it.

The touchdown and its impact are the task's (:mod:`exo_envs.task.brake_bullet`): this world only
steps, measures and is placed.
"""

from __future__ import annotations

import numpy as np

from exo_envs.model.coordinates import from_pinocchio, relabel_legs
from exo_envs.model.geometry import stance_state
from exo_envs.model.parameters import BipedModel

from .bullet import p
from .world import HIP_JOINT, KNEE_JOINT, MOVABLE_JOINTS, SHIN_LINK, BipedWorld


class BrakeWorld(BipedWorld):
    """One PyBullet client with the biped, stepped at ``time_step`` under given torques and brakes."""

    def __init__(self, model: BipedModel, step_period: float, time_step: float, brake_torque: float):
        super().__init__(model, step_period, max_duration=step_period, time_step=time_step)
        self._arguments = (model, step_period, time_step, brake_torque)  # a copy is a new world (BipedWorld)
        self.brake_torque = float(brake_torque)
        self.commands = (0, 0)
        self.reaction = np.zeros(2)

    def place(self, s: np.ndarray, stance_ankle_x: float, stance_leg: int, commands) -> None:
        """Put the biped at s = (q1..q5, dq1..dq5) on physical leg ``stance_leg``'s foot at
        ``stance_ankle_x``, with the brakes of the stance and the swing knee ``commands``."""
        x, xd = stance_state(self.model, s[:5], s[5:10], stance_ankle_x)
        self.set_state(x, xd, stance_leg)
        self.commands = (-1, -1)
        self.brake(commands)
        self.reaction = np.zeros(2)

    def brake(self, commands) -> None:
        """Lock (1) or free (0) the brakes of the stance and the swing knee."""
        commands = (int(commands[0]), int(commands[1]))
        if commands == self.commands:
            return
        knees = [KNEE_JOINT[self.stance_leg], KNEE_JOINT[3 - self.stance_leg]]
        forces = [self.brake_torque if on else 0.0 for on in commands]
        c = self.client
        c.setJointMotorControlArray(self.body, knees, p.VELOCITY_CONTROL, targetVelocities=[0, 0], forces=forces)
        self.commands = commands

    def physics_step(self, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        """One physics step under the human's torques ``gamma`` (Gamma_1..Gamma_5, N m): the
        state after it (paper x, xdot, leg 1 the stance leg), the ankle torque the sole
        transmitted (N m; the reaction before the step decides the cut) and the brakes'
        torques (stance knee, swing knee; N m). The reaction r1 of the step is :attr:`reaction`."""
        c, body, foot = self.client, self.body, self.model.foot
        stance, swing = self.stance_leg, 3 - self.stance_leg
        rx, ry = self.reaction
        ankle = float(gamma[4])
        if ry > 0:  # eq. (17) at the sole's edge when the centre of pressure would leave the sole
            edge = float(np.clip((ankle - foot.ankle_height * rx) / ry, -foot.heel, foot.toe))
            ankle = edge * ry + foot.ankle_height * rx
        joints = [KNEE_JOINT[stance], HIP_JOINT[stance], HIP_JOINT[swing], KNEE_JOINT[swing]]
        c.setJointMotorControlArray(body, joints, p.TORQUE_CONTROL, forces=[float(g) for g in gamma[:4]])
        c.applyExternalTorque(body, SHIN_LINK[stance], (0.0, -ankle, 0.0), p.WORLD_FRAME)
        c.stepSimulation()
        f = c.getConstraintState(self.constraint)
        self.reaction = np.array([-f[0], -f[2]])
        js = c.getJointStates(body, MOVABLE_JOINTS)
        x = from_pinocchio(np.array([j[0] for j in js]))
        xd = from_pinocchio(np.array([j[1] for j in js]))
        if stance == 2:
            x, xd = relabel_legs(x), relabel_legs(xd)
        brakes = np.array([js[MOVABLE_JOINTS.index(KNEE_JOINT[leg])][3] for leg in (stance, swing)])
        return x, xd, ankle, brakes
