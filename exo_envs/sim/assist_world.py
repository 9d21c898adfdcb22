"""Aoustin 2015's single support in PyBullet: the generated tree URDF
(:mod:`exo_envs.model.assist.urdf`) with a fixed planar base, the stance foot welded to
the ground and each cut welded shut by ``createConstraint`` (``JOINT_FIXED``), every joint
free (no motors, no damping, no collision shapes). PyBullet integrates with its own
first-order scheme at ``time_step`` and holds the loops by its constraint solver, so the
loops drift; ``benchmarks/assist_agreement.py`` measures how much against the exact
engine. The step ends at T, as in :mod:`exo_envs.sim.assist`.
"""

from __future__ import annotations

import os
import tempfile

import numpy as np

from exo_envs.model.assist import AssistTree
from exo_envs.model.assist.parameters import Q5, Y_HIP
from exo_envs.model.assist.urdf import JOINT_ANGLES, assist_urdf

from .bullet import bullet_client, p, quiet
from .result import BLOWUP_RATE, FALL_HIP_HEIGHT, FALL_TRUNK_ANGLE, SingleSupportResult
from .world import CARRIER_MASS


class AssistWorld:
    """One PyBullet client with the assist tree loaded."""

    def __init__(self, tree: AssistTree, step_period: float, time_step: float = 5e-4):
        self._arguments = (tree, step_period, time_step)
        self.tree, self.T, self.time_step = tree, step_period, time_step
        with quiet(1):
            self.client = bullet_client.BulletClient(connection_mode=p.DIRECT)
        c = self.client
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "assist.urdf")
            with open(path, "w") as f:
                f.write(assist_urdf(tree.params, carrier_mass=CARRIER_MASS))
            self.body = c.loadURDF(path, useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
        n = c.getNumJoints(self.body)
        self.link = {c.getJointInfo(self.body, j)[12].decode(): j for j in range(n)}
        names = [c.getJointInfo(self.body, j)[1].decode() for j in range(n)]
        self.movable = [j for j in range(n) if names[j] in JOINT_ANGLES]
        # joint values = M x (paper coordinates)
        self.M = np.zeros((len(self.movable), 15))
        for row, j in enumerate(self.movable):
            for sign, k in JOINT_ANGLES[names[j]]:
                self.M[row, k] = sign
        for link in range(-1, n):
            c.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0)
        c.setJointMotorControlArray(self.body, list(range(n)), p.VELOCITY_CONTROL, forces=[0.0] * n)
        c.setGravity(0, 0, -tree.params.gravity)
        c.setTimeStep(time_step)
        c.setPhysicsEngineParameter(solverResidualThreshold=1e-12, globalCFM=0.0, numSolverIterations=200)
        for i in (1, 2):  # the cuts, welded
            cid = c.createConstraint(
                self.body,
                self.link[f"cut_up_{i}"],
                self.body,
                self.link[f"cut_low_{i}"],
                p.JOINT_FIXED,
                [0, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
            )
            c.changeConstraint(cid, maxForce=1e7)
        self.foot = None

    def close(self):
        if self.client is not None:
            self.client.disconnect()
            self.client = None

    def __getstate__(self):
        """A copy (``copy.deepcopy``, pickle) is a new world with its own client: the state is
        placed anew at each single support, so the arguments are the whole state."""
        return self._arguments

    def __setstate__(self, arguments):
        self.__init__(*arguments)

    def set_state(self, x: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        """Place the tree at (x, xdot) (stance leg = URDF leg 1), its stance sole on the ground
        (x shifted vertically by the sole's height, as :class:`~exo_envs.sim.world.BipedWorld`
        does: PyBullet's steps end a fraction of a millimetre off it, and the offsets would add
        up from step to step), and weld the stance sole. Returns x as placed."""
        c = self.client
        x = np.array(x, dtype=float)
        x[Y_HIP] -= self.tree.point(x, "stance_sole")[1]
        for j, q, v in zip(self.movable, self.M @ x, self.M @ xdot):
            c.resetJointState(self.body, j, q, v)
        if self.foot is not None:
            c.removeConstraint(self.foot)
        sole = self.tree.point(x, "stance_sole")
        orn = c.getLinkState(self.body, self.link["sole_1"], computeForwardKinematics=1)[5]
        self.foot = c.createConstraint(
            self.body,
            self.link["sole_1"],
            -1,
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            [0, 0, 0],
            [sole[0], 0.0, sole[1]],
            childFrameOrientation=orn,
        )
        c.changeConstraint(self.foot, maxForce=1e7)
        return x

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        js = self.client.getJointStates(self.body, self.movable)
        q, v = np.array([s[0] for s in js]), np.array([s[1] for s in js])
        return np.linalg.solve(self.M, q), np.linalg.solve(self.M, v)

    def single_support(self, x: np.ndarray, xdot: np.ndarray, stance_leg: int = 1) -> SingleSupportResult:
        """From (x, xdot) for T (or to a fall or a blow-up); the trace holds the states. The
        tree's stance leg is always URDF leg 1 (``stance_leg`` changes nothing)."""
        x = self.set_state(x, xdot)
        c, dt = self.client, self.time_step
        n = int(round(self.T / dt))
        prm = self.tree.params
        hip_min = FALL_HIP_HEIGHT * prm.leg_length + prm.foot.ankle_height
        X, Xd, ry = [x], [xdot], []
        event, reason = "touchdown", ""
        for _ in range(n):
            c.stepSimulation()
            xi, vi = self.state()
            ry.append(-c.getConstraintState(self.foot)[2])
            if not (np.all(np.isfinite(xi)) and np.all(np.isfinite(vi))) or np.abs(vi).max() > BLOWUP_RATE:
                event, reason = "blowup", "simulator state not finite or a rate too high"
                break
            X.append(xi)
            Xd.append(vi)
            if xi[Y_HIP] - self.tree.point(xi, "stance_sole")[1] < hip_min or abs(xi[Q5]) > FALL_TRUNK_ANGLE:
                event, reason = "fall", "hip too low or trunk past the fall angle"
                break
        X, Xd = np.array(X), np.array(Xd)
        sole = self.tree.point(X[1:-1], "swing_sole")[:, 1] if len(X) > 2 else np.zeros(1)
        end = X[-1]
        return SingleSupportResult(
            event=event,
            duration=(len(X) - 1) * dt,
            x=end,
            xdot=Xd[-1],
            W_ss=0.0,
            step_length=float(self.tree.point(end, "swing_sole")[0] - self.tree.point(end, "stance_sole")[0]),
            scuff_depth=float(max(0.0, -sole.min())),
            min_vertical_reaction=float(min(ry) if ry else 0.0),
            max_friction_ratio=float("nan"),
            knee_hyperextension=0.0,
            reason=reason,
            trace={
                "t": dt * np.arange(len(X)),
                "x": X,
                "xdot": Xd,
                "loop_residual": np.abs(self.tree.loop_residuals(X)).max(-1),
            },
        )
