"""Soliman et al.'s lumped human + exoskeleton in PyBullet (in place of the paper's MSC.ADAMS): a
floating pelvis, 8 motors with the URDF's torque limits, box feet in real contact with a
plane. Physics at ``rate`` Hz; each :meth:`Exo3DWorld.step` is one physics step towards joint
targets; :meth:`Exo3DWorld.measure` reads what a robot's sensors would (the ZMP as a force
plate sampling every ``zmp_window`` s would see it).

Two servos: ``"position"``, PyBullet's position motors (a velocity constraint that closes
the gap at up to the torque limit within a few physics steps: stiff), and ``"torque"``, a
joint PD of finite stiffness around a feedforward torque, tau = tau_ff + K_p (q_ref - q) +
K_d (v_ref - v), clipped at the limits (the computed-torque servo of a torque-controlled
exoskeleton; the plan's feedforward is :attr:`exo_envs.gait.zmp_plan.Plan.torques`)."""

from __future__ import annotations

import collections
import os
import tempfile

import numpy as np
import pinocchio as pin
from scipy.spatial import ConvexHull

from exo_envs.model.exo3d import Exo3DParameters, exo3d_urdf
from exo_envs.model.exo3d.urdf import EFFORT

from .bullet import bullet_client, p, pybullet_data, quiet

RATE = 1000.0
"""Physics and motor rate (Hz)."""
POSITION_GAIN, VELOCITY_GAIN = 0.3, 1.0
"""PyBullet's position-control gains (its normalised Kp, Kd)."""
SERVO_STIFFNESS, SERVO_DAMPING = 2000.0, 50.0
"""N m/rad, N m s/rad: the torque servo's PD (a 5 mrad target error costs 10 N m, against the
stance knee's 170 N m of feedforward)."""
SERVOS = ("position", "torque")
FRICTION = 1.0
"""Coulomb friction of the feet and the ground."""
SOLE_STIFFNESS, SOLE_DAMPING = 1.0e7, 1.5e5
"""N/m, N s/m: the soles' contact, a stiff, lossy rubber (0.12 mm under the 123 kg; damping
ratio 2 for the whole mass). PyBullet's default rigid contact lets a foot rock from edge
to edge: the walk then falls from 4 of 5 start times (docs/results.md, Soliman et al.); ``None``: that."""
ZMP_WINDOW = 0.01
"""s over which the contact forces' centre of pressure is averaged (PyBullet's 4 box corners
trade the load from edge to edge between physics steps)."""
FALL_HEIGHT = 0.5
"""m: the pelvis below this is a fall."""
FALL_ROLL = 45.0
"""deg: a torso roll beyond this is a fall (the robot is on its side)."""


def support_margin(point: np.ndarray, corners: np.ndarray) -> float:
    """Signed distance (m) of ``point`` inside the convex hull of ``corners`` (k, 2): positive
    inside, negative outside (the support polygon of the feet in contact)."""
    hull = ConvexHull(corners)
    return float(-np.max(hull.equations[:, :2] @ point + hull.equations[:, 2]))


def sole_corners(params: Exo3DParameters, position, orientation) -> np.ndarray:
    """The four corners (4, 2) of a sole, from its sole frame's pose (the point under the ankle)."""
    R = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    local = np.array(
        [
            [x, y, 0.0]
            for x in (-params.heel, params.foot_length - params.heel)
            for y in (-params.foot_width / 2, params.foot_width / 2)
        ]
    )
    return (np.asarray(position) + local @ R.T)[:, :2]


class Exo3DWorld:
    """One DIRECT PyBullet client with the model of ``params`` on a plane. Joint order: the
    Pinocchio model's (``pin_model.names[2:]``)."""

    def __reduce_ex__(self, protocol):
        """Refused: the walk's contact state lives in the physics client and does not move to
        another one (a copy would share client 0 with the original)."""
        raise TypeError("an ExoWalk3D env (its PyBullet world) cannot be copied or pickled; make a new env")

    def __init__(
        self,
        params: Exo3DParameters,
        pin_model,
        rate: float = RATE,
        position_gain: float = POSITION_GAIN,
        velocity_gain: float = VELOCITY_GAIN,
        friction: float = FRICTION,
        sole_contact: tuple[float, float] | None = (SOLE_STIFFNESS, SOLE_DAMPING),
        servo: str = "position",
        servo_gains: tuple[float, float] = (SERVO_STIFFNESS, SERVO_DAMPING),
    ):
        if servo not in SERVOS:
            raise ValueError(f"servo must be one of {SERVOS}, got {servo!r}")
        self.params, self.pin_model, self.pin_data = params, pin_model, pin_model.createData()
        self.rate, self.gains = float(rate), (float(position_gain), float(velocity_gain))
        self.servo, self.servo_gains = servo, (float(servo_gains[0]), float(servo_gains[1]))
        with quiet(1):
            self.client = bullet_client.BulletClient(connection_mode=p.DIRECT)
        c = self.client
        c.setAdditionalSearchPath(pybullet_data.getDataPath())
        self.plane = c.loadURDF("plane.urdf")
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "exo3d.urdf")
            with open(path, "w") as f:
                f.write(exo3d_urdf(params))
            self.body = c.loadURDF(path, flags=p.URDF_USE_INERTIA_FROM_FILE)
        c.setGravity(0, 0, -params.gravity)
        c.setTimeStep(1.0 / self.rate)
        names = [c.getJointInfo(self.body, j)[1].decode() for j in range(c.getNumJoints(self.body))]
        self.joint_names = [pin_model.names[j] for j in range(2, pin_model.njoints)]
        self.joints = [names.index(n) for n in self.joint_names]
        links = {c.getJointInfo(self.body, j)[12].decode(): j for j in range(c.getNumJoints(self.body))}
        self.sole_links = {side: links[f"{side}_sole"] for side in ("left", "right")}
        self.foot_links = {links[f"{side}_foot"]: side for side in ("left", "right")}
        for j in range(-1, c.getNumJoints(self.body)):
            c.changeDynamics(self.body, j, lateralFriction=friction)
        c.changeDynamics(self.plane, -1, lateralFriction=friction)
        if sole_contact is not None:
            for link in self.foot_links:
                c.changeDynamics(self.body, link, contactStiffness=sole_contact[0], contactDamping=sole_contact[1])
        self.forces = [EFFORT[n.split("_", 1)[1]] for n in self.joint_names]
        if servo == "torque":  # PyBullet's default velocity motors off: the PD alone drives the joints
            c.setJointMotorControlArray(self.body, self.joints, p.VELOCITY_CONTROL, forces=[0.0] * len(self.joints))
        self.com_local = np.array([0.0, 0.0, params.segments["upper_body"].com])  # PyBullet's base is the pelvis COM
        self.window = collections.deque(maxlen=max(1, int(round(ZMP_WINDOW * self.rate))))
        self.t = 0.0

    def close(self):
        if self.client is not None:
            self.client.disconnect()
            self.client = None

    def reset(self, q: np.ndarray, v: np.ndarray, t: float = 0.0):
        """Put the robot at Pinocchio configuration ``q`` (15) and rates ``v`` (14: the base
        origin's, in the base frame, then the joints')."""
        c = self.client
        R = pin.Quaternion(q[6], *q[3:6]).toRotationMatrix()
        c.resetBasePositionAndOrientation(self.body, q[:3] + R @ self.com_local, q[3:7])
        c.resetBaseVelocity(self.body, R @ (v[:3] + np.cross(v[3:6], self.com_local)), R @ v[3:6])
        for j, qj, vj in zip(self.joints, q[7:], v[6:]):
            c.resetJointState(self.body, j, qj, vj)
        self.window.clear()
        self.t = float(t)

    def step(
        self, q_ref: np.ndarray, v_ref: np.ndarray, push: np.ndarray | None = None, tau_ff: np.ndarray | None = None
    ) -> float:
        """One physics step of the servo towards ``q_ref`` (rates ``v_ref``; the torque servo
        adds ``tau_ff``, N m), with ``push`` (N, world frame) on the pelvis at its centre of
        mass during it; returns the actuators' energy of the step, sum |tau qdot| dt (J,
        non-regenerative)."""
        c = self.client
        if push is not None:  # at the base's COM, world frame; PyBullet clears it after each step
            at = c.getBasePositionAndOrientation(self.body)[0]
            c.applyExternalForce(self.body, -1, list(map(float, push)), list(at), p.WORLD_FRAME)
        if self.servo == "torque":
            tau = self._pd(q_ref, v_ref, tau_ff)
            c.setJointMotorControlArray(self.body, self.joints, p.TORQUE_CONTROL, forces=tau)
        else:
            kp, kd = self.gains
            c.setJointMotorControlArray(
                self.body,
                self.joints,
                p.POSITION_CONTROL,
                targetPositions=q_ref,
                targetVelocities=v_ref,
                forces=self.forces,
                positionGains=[kp] * 8,
                velocityGains=[kd] * 8,
            )
        c.stepSimulation()
        self.t += 1.0 / self.rate
        contacts = c.getContactPoints(self.body, self.plane)
        fz = sum(cp[9] for cp in contacts)
        moment = sum((cp[9] * np.array(cp[6][:2]) for cp in contacts), np.zeros(2))
        touching = frozenset(self.foot_links[cp[3]] for cp in contacts if cp[3] in self.foot_links and cp[9] > 0)
        self.window.append((fz, moment, touching))
        states = c.getJointStates(self.body, self.joints)
        applied = tau if self.servo == "torque" else [s[3] for s in states]
        return float(sum(abs(t * s[1]) for t, s in zip(applied, states))) / self.rate

    def _pd(self, q_ref, v_ref, tau_ff) -> np.ndarray:
        """The torque servo's command (N m), clipped at the joints' limits."""
        states = self.client.getJointStates(self.body, self.joints)
        q, v = np.array([s[0] for s in states]), np.array([s[1] for s in states])
        kp, kd = self.servo_gains
        tau = kp * (np.asarray(q_ref) - q) + kd * (np.asarray(v_ref) - v)
        if tau_ff is not None:
            tau = tau + tau_ff
        return np.clip(tau, -np.asarray(self.forces), self.forces)

    def configuration(self) -> tuple[np.ndarray, np.ndarray]:
        """The Pinocchio configuration (15) and the joint rates (8)."""
        c = self.client
        states = c.getJointStates(self.body, self.joints)
        pos, orn = c.getBasePositionAndOrientation(self.body)
        R = np.array(c.getMatrixFromQuaternion(orn)).reshape(3, 3)
        q = np.r_[np.array(pos) - R @ self.com_local, orn, [s[0] for s in states]]
        return q, np.array([s[1] for s in states])

    def velocity(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Pinocchio's rates (14: the base origin's in the base frame, then the joints') at
        configuration ``q`` with joint rates ``dq``: :meth:`reset`'s conversion inverted."""
        lin, ang = (np.array(x) for x in self.client.getBaseVelocity(self.body))
        R = pin.Quaternion(q[6], *q[3:6]).toRotationMatrix()
        w = R.T @ ang
        return np.r_[R.T @ lin - np.cross(w, self.com_local), w, dq]

    def measure(self) -> dict:
        """What the sensors read now: configuration, joint rates, COM and its velocity, torso
        roll/pitch/yaw (deg), base rates (world), soles, the ZMP over the last ``ZMP_WINDOW`` and
        its margin inside the support polygon of the feet in contact during that window (NaN in
        the air)."""
        c = self.client
        q, dq = self.configuration()
        pin.centerOfMass(self.pin_model, self.pin_data, q, self.velocity(q, dq))
        rpy = np.rad2deg(pin.rpy.matrixToRpy(pin.Quaternion(q[6], *q[3:6]).toRotationMatrix()))
        lin, ang = c.getBaseVelocity(self.body)
        soles = {side: c.getLinkState(self.body, link)[4:6] for side, link in self.sole_links.items()}
        fz = sum(w[0] for w in self.window)
        zmp = sum((w[1] for w in self.window), np.zeros(2)) / fz if fz > 1e-6 else np.full(2, np.nan)
        # the feet in contact at any step of the window: the averaged CoP lies in their hull
        touching = frozenset().union(*(w[2] for w in self.window))
        margin = (
            support_margin(zmp, np.vstack([sole_corners(self.params, *soles[s]) for s in sorted(touching)]))
            if touching and np.isfinite(zmp).all()
            else np.nan
        )
        return {
            "q": q,
            "dq": dq,
            "com": self.pin_data.com[0].copy(),
            "com_velocity": self.pin_data.vcom[0].copy(),
            "rpy": rpy,
            "base_velocity": np.array(lin),
            "base_angular_velocity": np.array(ang),
            "soles": {s: np.array(v[0]) for s, v in soles.items()},
            "normal_force": self.window[-1][0] if self.window else 0.0,
            "zmp": zmp,
            "zmp_margin": margin,
            "fell": bool(q[2] < FALL_HEIGHT or abs(rpy[0]) > FALL_ROLL),
        }

    def camera_image(self, width: int = 320, height: int = 240) -> np.ndarray:
        """An RGB frame (PyBullet's TinyRenderer) looking at the pelvis from the side."""
        c = self.client
        pos = np.array(c.getBasePositionAndOrientation(self.body)[0])
        target = [pos[0], pos[1], 0.55]
        view = c.computeViewMatrixFromYawPitchRoll(target, distance=2.6, yaw=50.0, pitch=-12.0, roll=0.0, upAxisIndex=2)
        proj = c.computeProjectionMatrixFOV(fov=50.0, aspect=width / height, nearVal=0.05, farVal=20.0)
        _, _, rgba, _, _ = c.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER)
        return np.asarray(rgba, np.uint8).reshape(height, width, 4)[..., :3]
