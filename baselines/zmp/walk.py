"""Seed 002's walk: the ZMP gait (:mod:`.generator`) turned into joint trajectories by the
task-prioritised IK (:mod:`.ik`) at the paper's 100 Hz, then tracked in PyBullet (in place
of the paper's MSC.ADAMS) by position-controlled motors at ``TRACKING_RATE`` with the
URDF's torque limits, feet in real contact with the ground; the ZMP is measured from the
contact forces.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from exo_envs.model.exo3d import exo3d_urdf
from exo_envs.model.exo3d.urdf import EFFORT, VELOCITY
from exo_envs.sim.world import quiet

from .generator import ZMPGait
from .ik import PrioritisedIK

with quiet(2):
    import pybullet as p
    import pybullet_data
    from pybullet_utils import bullet_client

TRACKING_RATE = 1000.0
"""Physics and motor rate (Hz); the references are the IK's 100 Hz samples, interpolated."""
POSITION_GAIN, VELOCITY_GAIN = 0.3, 1.0
"""PyBullet's position-control gains (its normalised Kp, Kd)."""
FRICTION = 1.0


@dataclass
class Plan:
    """The IK's joint trajectories and what they were asked to do, at 100 Hz."""

    t: np.ndarray
    q: np.ndarray  # (n, 15) Pinocchio configurations
    v: np.ndarray  # (n, 14)
    com_des: np.ndarray  # (n, 3, 3): x, y, z rows; position, velocity, acceleration
    zmp_des: np.ndarray  # (n, 2)
    stance: list = field(default_factory=list)
    high_residual: np.ndarray = None
    low_residual: np.ndarray = None
    com_ik: np.ndarray = None  # the IK's own COM (n, 3)
    torso_roll_ik: np.ndarray = None  # deg
    params: object = None


def plan_walk(gait: ZMPGait, ik: PrioritisedIK, duration: float = 10.0) -> Plan:
    """Run the IK along the gait from a posture on both feet at the gait's start."""
    off = ik.sole_centre_offset()
    T = ik.T
    n = int(round(duration / T)) + 1
    left, right = np.r_[gait.foothold(0), 0.0] - off, np.r_[gait.foothold(-1), 0.0] - off
    q = ik.posture(gait.com(0.0)[:, 0], left, right)
    qs, vs, coms, zmps, stance, hi, lo, com_ik, roll = [q], [np.zeros(14)], [gait.com(0.0)], [gait.zmp(0.0)], [], [0.0], [0.0], [], []
    ik.update(q)
    com_ik.append(ik.com(q))
    roll.append(_roll(ik))
    for i in range(n - 1):
        t = i * T
        k, _, _ = gait.phase(t)
        st = gait.stance_side(t)
        sw = "right" if st == "left" else "left"
        feet, com = gait.feet(t + T), gait.com(t + T)
        hold = pin.SE3(np.eye(3), np.r_[gait.foothold(k), 0.0] - off)
        s = ik.step(q, st, com[:, :2].T, feet[sw][0] - off, feet[sw][1], stance_pose=hold)
        q = s.q
        ik.update(q)
        qs.append(q), vs.append(s.v), coms.append(com), zmps.append(gait.zmp(t + T)), stance.append(st)
        hi.append(s.high_residual), lo.append(s.low_residual), com_ik.append(ik.com(q)), roll.append(_roll(ik))
    return Plan(T * np.arange(n), np.array(qs), np.array(vs), np.array(coms), np.array(zmps), stance, np.array(hi),
                np.array(lo), np.array(com_ik), np.array(roll), ik.params)


def _roll(ik: PrioritisedIK) -> float:
    return float(np.rad2deg(pin.rpy.matrixToRpy(ik.frame("torso")[0].rotation)[0]))


@dataclass
class Walk:
    """What PyBullet did with the plan, at the tracking rate."""

    t: np.ndarray
    com: np.ndarray  # (n, 3)
    zmp: np.ndarray  # (n, 2), the contact forces' centre of pressure over one IK period, NaN without contact
    torso_roll: np.ndarray  # deg
    feet: dict  # side -> (n, 3) sole-point positions
    contact_force: np.ndarray  # total normal force (N)
    fell: bool
    tracking_error: np.ndarray  # max |q_ref - q| over the joints (rad)
    zmp_margin: np.ndarray = None  # (n,) the ZMP's distance inside the support polygon (m), NaN in the air
    torso_yaw: np.ndarray = None  # deg

    def yaw_drift(self) -> float:
        """deg: the pelvis's heading at the end against the start."""
        return float(self.torso_yaw[-1] - self.torso_yaw[0])

    def min_margin(self) -> float:
        return float(np.nanmin(self.zmp_margin)) if np.isfinite(self.zmp_margin).any() else float("nan")


def support_margin(point: np.ndarray, corners: np.ndarray) -> float:
    """Signed distance (m) of ``point`` inside the convex hull of ``corners`` (k, 2): positive
    inside, negative outside (the support polygon of the feet in contact)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(corners)
    return float(-np.max(hull.equations[:, :2] @ point + hull.equations[:, 2]))


def sole_corners(params, position, orientation) -> np.ndarray:
    """The four corners (4, 2) of a sole on the ground, from the sole frame's pose."""
    R = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    local = np.array([[x, y, 0.0] for x in (-params.heel, params.foot_length - params.heel)
                      for y in (-params.foot_width / 2, params.foot_width / 2)])
    return (np.asarray(position) + local @ R.T)[:, :2]


def simulate(plan: Plan, ik: PrioritisedIK, rate: float = TRACKING_RATE, start: float = 0.0) -> Walk:
    """Track the plan's joints in PyBullet from the plan's state at ``start`` (s: its
    configuration and rates, base included); stop on a fall (pelvis below 0.5 m).

    Start at mid single support (``gait.t_s / 2``, :data:`START`): the COM is at rest
    laterally there, so a robot put down at rest is where the plan is. At t = 0 the plan's
    COM already moves sideways at 0.18 m/s: a start from rest there hops off both feet."""
    with quiet(1):
        c = bullet_client.BulletClient(connection_mode=p.DIRECT)
    try:
        return _simulate(c, plan, ik, rate, start)
    finally:
        c.disconnect()


def _simulate(c, plan: Plan, ik: PrioritisedIK, rate: float, start: float) -> Walk:
    import os
    import tempfile

    c.setAdditionalSearchPath(pybullet_data.getDataPath())
    plane = c.loadURDF("plane.urdf")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "exo3d.urdf")
        with open(path, "w") as f:
            f.write(exo3d_urdf(ik.params))
        body = c.loadURDF(path, flags=p.URDF_USE_INERTIA_FROM_FILE)
    c.setGravity(0, 0, -ik.params.gravity)
    c.setTimeStep(1.0 / rate)
    names = [c.getJointInfo(body, j)[1].decode() for j in range(c.getNumJoints(body))]
    pin_names = [ik.model.names[j] for j in range(2, ik.model.njoints)]
    joints = [names.index(n) for n in pin_names]
    links = {c.getJointInfo(body, j)[12].decode(): j for j in range(c.getNumJoints(body))}
    for j in range(-1, c.getNumJoints(body)):
        c.changeDynamics(body, j, lateralFriction=FRICTION)
    c.changeDynamics(plane, -1, lateralFriction=FRICTION)
    # the base: PyBullet places the pelvis's centre of mass and takes world-frame rates;
    # Pinocchio's free-flyer rates are the base origin's, in the base frame
    k0 = int(round(start / ik.T))
    q0, v0 = plan.q[k0], plan.v[k0]
    R = pin.Quaternion(q0[6], *q0[3:6]).toRotationMatrix()
    com_local = np.array([0, 0, ik.params.segments["upper_body"].com])
    c.resetBasePositionAndOrientation(body, q0[:3] + R @ com_local, q0[3:7])
    c.resetBaseVelocity(body, R @ (v0[:3] + np.cross(v0[3:6], com_local)), R @ v0[3:6])
    for j, qj, vj in zip(joints, q0[7:], v0[6:]):
        c.resetJointState(body, j, qj, vj)
    forces = [EFFORT[n.split("_", 1)[1]] for n in pin_names]
    steps = int(round((plan.t[-1] - plan.t[k0]) * rate))
    out = dict(t=[], com=[], zmp=[], roll=[], left=[], right=[], fz=[], err=[], moment=[], support=[], yaw=[])
    foot_links = {links[f"{side}_foot"]: side for side in ("left", "right")}
    fell = False
    for i in range(steps + 1):
        t = plan.t[k0] + i / rate
        k = min(int(t / ik.T), len(plan.t) - 2)
        a = (t - plan.t[k]) / ik.T
        q_ref = (1 - a) * plan.q[k, 7:] + a * plan.q[k + 1, 7:]
        v_ref = plan.v[k + 1, 6:]
        c.setJointMotorControlArray(body, joints, p.POSITION_CONTROL, targetPositions=q_ref, targetVelocities=v_ref,
                                    forces=forces, positionGains=[POSITION_GAIN] * 8, velocityGains=[VELOCITY_GAIN] * 8)
        c.stepSimulation()
        js = c.getJointStates(body, joints)
        qa = np.array([s[0] for s in js])
        pos, orn = c.getBasePositionAndOrientation(body)
        Rb = np.array(c.getMatrixFromQuaternion(orn)).reshape(3, 3)
        qp = np.r_[np.array(pos) - Rb @ np.array([0, 0, ik.params.segments["upper_body"].com]), orn, qa]
        out["com"].append(pin.centerOfMass(ik.model, ik.data, qp).copy())
        rpy = np.rad2deg(pin.rpy.matrixToRpy(Rb))
        out["roll"].append(rpy[0])
        out["yaw"].append(rpy[2])
        contacts = c.getContactPoints(body, plane)
        fz = sum(cp[9] for cp in contacts)
        out["moment"].append(sum(cp[9] * np.array(cp[6][:2]) for cp in contacts) if contacts else np.zeros(2))
        out["fz"].append(fz)
        soles = {side: c.getLinkState(body, links[f"{side}_sole"])[4:6] for side in ("left", "right")}
        for side in ("left", "right"):
            out[side].append(soles[side][0])
        touching = sorted({foot_links[cp[3]] for cp in contacts if cp[3] in foot_links and cp[9] > 0})
        out["support"].append(np.vstack([sole_corners(ik.params, *soles[side]) for side in touching])
                              if touching else None)
        out["t"].append(t)
        out["err"].append(np.abs(q_ref - qa).max())
        if qp[2] < 0.5:
            fell = True
            break
    # the ZMP as a force plate sampling at the IK's rate would see it: the centre of pressure of
    # the contact forces summed over one sampling period (PyBullet's 4 box corners trade the
    # load from edge to edge between physics steps; their instantaneous CoP jumps by a foot width)
    window = max(1, int(round(ik.T * rate)))
    kernel = np.ones(window) / window
    fz = np.convolve(out["fz"], kernel, mode="same")
    moment = np.stack([np.convolve(np.array(out["moment"])[:, i], kernel, mode="same") for i in range(2)], axis=1)
    zmp = np.where(fz[:, None] > 1e-6, moment / np.maximum(fz, 1e-12)[:, None], np.nan)
    margin = np.array([support_margin(z, corners) if corners is not None and np.isfinite(z).all() else np.nan
                       for z, corners in zip(zmp, out["support"])])
    return Walk(np.array(out["t"]), np.array(out["com"]), zmp, np.array(out["roll"]),
                {s: np.array(out[s]) for s in ("left", "right")}, np.array(out["fz"]), fell, np.array(out["err"]),
                margin, np.array(out["yaw"]))
