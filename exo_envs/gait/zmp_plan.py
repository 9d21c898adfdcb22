"""Seed 002's planned walk: the ZMP gait (:mod:`.zmp`, eqs. 12-25) turned into joint
trajectories by the task-prioritised IK (:mod:`.prioritised_ik`, eqs. 4-11) at the paper's
100 Hz, and the joint torques that move the lumped model so (its inverse dynamics). The 3-D
env's nominal motion and the baseline's (``baselines.zmp``) references."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pinocchio as pin

from exo_envs.model.exo3d import Exo3DParameters

from .prioritised_ik import PrioritisedIK
from .zmp import ZMPGait

TABLE_I_HIP_WIDTH = 0.0702
"""m: the hip width (= the ZMPs' separation 2 p_y) at which the generator's y_so is Table I's
8.28 mm (``ZMPGait.for_foot_separation``); the feet are then 60 mm wide."""
START = 0.5
"""s: where a walk starts, mid single support (t_s / 2 of Table I): the COM is at rest
sideways there, so a robot put down at rest is where the plan is (at t = 0 the plan's COM
already moves sideways at 0.18 m/s)."""


def table_i_model(hip_width: float = TABLE_I_HIP_WIDTH, v_m: float = 0.042) -> tuple[PrioritisedIK, ZMPGait]:
    """The IK of the lumped model with feet ``hip_width - 0.01`` m wide (at most 0.10 m) and
    the gait whose single-support ZMPs are under the hips."""
    ik = PrioritisedIK(Exo3DParameters(hip_width=hip_width, foot_width=min(0.10, hip_width - 0.01)))
    return ik, ZMPGait.for_foot_separation(ik.params.hip_width, v_m=v_m)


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
    gait: ZMPGait = None
    torques: np.ndarray = None  # (n, 8) N m: the planned motion's inverse dynamics (inverse_dynamics)

    def com_error(self) -> np.ndarray:
        """|IK COM - generator COM| (n, 3), m: how much of the COM task the IK met."""
        return np.abs(self.com_ik - self.com_des[:, :, 0])

    def targets(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The joints' position and rate references at time ``t`` (s): linear between the
        100 Hz samples, the sample period's rate as the rate (``k = int(t / T)``: at a sample
        time float rounding picks the period that ends or the one that starts there; the
        PyBullet walk's survival depends on it, docs/results.md, seed 002)."""
        T = self.t[1] - self.t[0]
        k = min(int(t / T), len(self.t) - 2)
        a = (t - self.t[k]) / T
        return (1 - a) * self.q[k, 7:] + a * self.q[k + 1, 7:], self.v[k + 1, 6:]

    def torque(self, t: float) -> np.ndarray:
        """The joints' feedforward torques (N m) at time ``t``: :attr:`torques`, linear between
        the samples."""
        T = self.t[1] - self.t[0]
        k = min(int(t / T), len(self.t) - 2)
        a = (t - self.t[k]) / T
        return (1 - a) * self.torques[k] + a * self.torques[k + 1]


def plan_walk(gait: ZMPGait, ik: PrioritisedIK, duration: float = 10.0) -> Plan:
    """Run the IK along the gait from a posture on both feet at the gait's start."""
    off = ik.sole_centre_offset()
    T = ik.T
    n = int(round(duration / T)) + 1
    left, right = np.r_[gait.foothold(0), 0.0] - off, np.r_[gait.foothold(-1), 0.0] - off
    q = ik.posture(gait.com(0.0)[:, 0], left, right)
    qs, vs, coms, zmps, stance, hi, lo, com_ik, roll = (
        [q],
        [np.zeros(14)],
        [gait.com(0.0)],
        [gait.zmp(0.0)],
        [],
        [0.0],
        [0.0],
        [],
        [],
    )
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
    qs, vs = np.array(qs), np.array(vs)
    return Plan(
        T * np.arange(n),
        qs,
        vs,
        np.array(coms),
        np.array(zmps),
        stance,
        np.array(hi),
        np.array(lo),
        np.array(com_ik),
        np.array(roll),
        ik.params,
        gait,
        inverse_dynamics(qs, vs, gait, ik),
    )


def inverse_dynamics(q: np.ndarray, v: np.ndarray, gait: ZMPGait, ik: PrioritisedIK) -> np.ndarray:
    """The joint torques (n, 8) of the planned motion, by Pinocchio's RNEA on
    M(q) a + h(q, v) = S^T tau + sum_c J_c^T lambda_c, with each sample's rate and acceleration
    the central differences of the IK's rates (``v[k]`` moves sample k - 1 to k). The floating
    base's six rows fix the contact wrenches lambda: the stance sole's alone in single
    support; in double support the least-norm pair, each foot weighted by its share of the
    ZMP's way from the old foot to the new one (eqs. 15-16)."""
    model, data = ik.model, ik.model.createData()
    T, n = ik.T, len(q)
    tau = np.zeros((n, 8))
    for k in range(n):
        after = v[min(k + 1, n - 1)]
        rate, acc = (0.5 * (v[k] + after), (after - v[k]) / T) if k > 0 else (after, np.zeros_like(after))
        b = pin.rnea(model, data, q[k], rate, acc)
        pin.computeJointJacobians(model, data, q[k])
        pin.updateFramePlacements(model, data)
        J = {s: pin.getFrameJacobian(model, data, ik.sole[s], pin.LOCAL) for s in ("left", "right")}
        _, single, local = gait.phase(k * T)
        stance = gait.stance_side(k * T)
        if single:
            lam = {stance: np.linalg.solve(J[stance][:, :6].T, b[:6])}
        else:
            share = local / gait.t_d  # of the ZMP's way to the new foot (the swing side's)
            weight = {stance: max(1.0 - share, 1e-3), ("right" if stance == "left" else "left"): max(share, 1e-3)}
            A = np.hstack([J["left"][:, :6].T, J["right"][:, :6].T])
            W = np.repeat([weight["left"], weight["right"]], 6)
            both = W * (A.T @ np.linalg.solve((A * W) @ A.T, b[:6]))
            lam = {"left": both[:6], "right": both[6:]}
        tau[k] = b[6:] - sum(J[s][:, 6:].T @ f for s, f in lam.items())
    return tau


def _roll(ik: PrioritisedIK) -> float:
    return float(np.rad2deg(pin.rpy.matrixToRpy(ik.frame("torso")[0].rotation)[0]))


@lru_cache(maxsize=8)
def cached_plan(hip_width: float, v_m: float, duration: float) -> Plan:
    """:func:`plan_walk` of :func:`table_i_model`, computed once per process (the env's nominal)."""
    ik, gait = table_i_model(hip_width, v_m)
    return plan_walk(gait, ik, duration)
