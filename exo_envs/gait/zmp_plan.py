"""Soliman et al.'s planned walk: the ZMP gait (:mod:`.zmp`, eqs. 12-25) turned into joint
trajectories by the task-prioritised IK (:mod:`.prioritised_ik`, eqs. 4-11) at the paper's
100 Hz, and the joint torques that move the lumped model so (its inverse dynamics). The 3-D
env's nominal motion and the baseline's (``baselines.zmp``) references.

The generator's COM is a linear inverted pendulum's: the whole body's ZMP misses it by the
legs' and the trunk's own dynamics (11 mm rms at Table I's speed, 0.1 m at 0.4 m/s). With
``zmp_passes`` > 0 the plan is corrected as Kajita et al. (ICRA 2003, sec. IV) correct theirs:
the ZMP error of the planned motion, measured by :func:`multibody_zmp`, is cancelled by a COM
offset through the cart-table model (:func:`cart_table_offset`), and the IK is run again."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pinocchio as pin
from scipy.linalg import solve_banded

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
ZMP_PASSES = 4
"""Passes of the multibody ZMP correction in the balanced walk's plan (the rms error falls
from 11 to 1 mm at Table I's speed, docs/results.md)."""
ZMP_RELAXATION = 0.5
"""Share of each pass's cart-table offset applied (1 diverges at 0.4 m/s: the IK does not
move the multibody ZMP as the cart table does)."""


def table_i_model(
    hip_width: float = TABLE_I_HIP_WIDTH, v_m: float = 0.042, t_s: float = 1.0
) -> tuple[PrioritisedIK, ZMPGait]:
    """The IK of the lumped model with feet ``hip_width - 0.01`` m wide (at most 0.10 m) and
    the gait whose single-support ZMPs are under the hips, its single support ``t_s`` s long
    (Table I's 1 s; at 0.3-0.4 m/s it puts the step beyond the stance leg, docs/results.md)."""
    ik = PrioritisedIK(Exo3DParameters(hip_width=hip_width, foot_width=min(0.10, hip_width - 0.01)))
    return ik, ZMPGait.for_foot_separation(ik.params.hip_width, v_m=v_m, t_s=t_s)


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
    com_offset: np.ndarray = None  # (n, 2) m: the COM's x, y offset from the generator's (plan_walk's zmp_passes)

    def com_error(self) -> np.ndarray:
        """|IK COM - COM reference| (n, 3), m (the generator's COM plus :attr:`com_offset`): how much
        of the COM task the IK met."""
        return np.abs(self.com_ik - self.com_des[:, :, 0])

    def targets(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The joints' position and rate references at time ``t`` (s): linear between the
        100 Hz samples, the sample period's rate as the rate (``k = int(t / T)``: at a sample
        time float rounding picks the period that ends or the one that starts there; the
        PyBullet walk's survival depends on it, docs/results.md, Soliman et al.)."""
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


def plan_walk(gait: ZMPGait, ik: PrioritisedIK, duration: float = 10.0, zmp_passes: int = 0) -> Plan:
    """Run the IK along the gait from a posture on both feet at the gait's start; then
    ``zmp_passes`` times, offset the COM references by :data:`ZMP_RELAXATION` of the
    cart-table offset that cancels the plan's multibody ZMP error after :data:`START`, and run
    the IK again (module docstring)."""
    n = int(round(duration / ik.T)) + 1
    offset = np.zeros((n, 2))
    plan = _track(gait, ik, offset)
    for _ in range(zmp_passes):
        error = multibody_zmp(plan, ik) - plan.zmp_des
        error[: int(round(START / ik.T))] = 0.0  # the standing start's transient
        offset = offset + ZMP_RELAXATION * cart_table_offset(-error, gait.z_b, ik.T, gait.gravity)
        plan = _track(gait, ik, offset)
    return plan


def _track(gait: ZMPGait, ik: PrioritisedIK, offset: np.ndarray) -> Plan:
    """The IK along the gait, the COM's x, y references moved by ``offset`` (n, 2) m and their
    rates by its central differences."""
    off = ik.sole_centre_offset()
    T, n = ik.T, len(offset)
    offset_rate = np.gradient(offset, T, axis=0) if n > 1 else np.zeros_like(offset)

    def com_at(i: int) -> np.ndarray:
        com = gait.com(i * T)
        com[:2, 0] += offset[i]
        com[:2, 1] += offset_rate[i]
        return com

    left, right = np.r_[gait.foothold(0), 0.0] - off, np.r_[gait.foothold(-1), 0.0] - off
    q = ik.posture(com_at(0)[:, 0], left, right)
    qs, vs, coms, zmps, stance, hi, lo, com_ik, roll = (
        [q],
        [np.zeros(14)],
        [com_at(0)],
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
        feet, com = gait.feet(t + T), com_at(i + 1)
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
        offset,
    )


def _rate_and_acceleration(v: np.ndarray, k: int, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample k's rate and acceleration: the central differences of the IK's rates (``v[k]``
    moves sample k - 1 to k); at k = 0 no acceleration."""
    after = v[min(k + 1, len(v) - 1)]
    return (0.5 * (v[k] + after), (after - v[k]) / T) if k > 0 else (after, np.zeros_like(after))


def multibody_zmp(plan: Plan, ik: PrioritisedIK) -> np.ndarray:
    """(n, 2) m: the ZMP of the planned whole-body motion, from the rate of its centroidal
    momentum (Pinocchio's ``computeCentroidalMomentumTimeVariation``): the ground wrench is
    f = dh_lin + m g e_z with moment n = dh_ang about the COM c, and the point p of the ground
    where its horizontal moment vanishes is p_x = c_x - (n_y + c_z f_x) / f_z,
    p_y = c_y + (n_x - c_z f_y) / f_z."""
    model, data = ik.model, ik.model.createData()
    weight = pin.computeTotalMass(model) * plan.gait.gravity
    zmp = np.empty((len(plan.q), 2))
    for k in range(len(plan.q)):
        rate, acc = _rate_and_acceleration(plan.v, k, ik.T)
        dh = pin.computeCentroidalMomentumTimeVariation(model, data, plan.q[k], rate, acc)
        c, (fx, fy, fz), (nx, ny, _) = data.com[0], dh.linear + np.r_[0.0, 0.0, weight], dh.angular
        zmp[k] = c[0] - (ny + c[2] * fx) / fz, c[1] + (nx - c[2] * fy) / fz
    return zmp


def cart_table_offset(zmp_shift: np.ndarray, z_b: float, T: float, gravity: float) -> np.ndarray:
    """(n, k) m: the COM offset dc whose cart-table ZMP dc - (z_b / g) dc'' (Kajita et al. 2003,
    eq. (3)) is ``zmp_shift`` (n, k), sampled every ``T`` s, with dc = 0 at both ends: central
    second differences, one tridiagonal solve."""
    n, a = len(zmp_shift), z_b / gravity / T**2
    bands = np.zeros((3, n))
    bands[0, 2:], bands[1, 1:-1], bands[2, :-2] = -a, 1.0 + 2.0 * a, -a
    bands[1, [0, -1]] = 1.0
    rhs = np.array(zmp_shift, dtype=float)
    rhs[[0, -1]] = 0.0
    return solve_banded((1, 1), bands, rhs)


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
        rate, acc = _rate_and_acceleration(v, k, T)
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
def cached_plan(hip_width: float, v_m: float, duration: float, zmp_passes: int = 0, t_s: float = 1.0) -> Plan:
    """:func:`plan_walk` of :func:`table_i_model`, computed once per process (the env's nominal)."""
    ik, gait = table_i_model(hip_width, v_m, t_s)
    return plan_walk(gait, ik, duration, zmp_passes)
