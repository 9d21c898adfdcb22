"""Single support of the biped in PyBullet (Aoustin & Formalskii 2017, eqs. 11-17 simulated).

The generated URDF (planar base) is loaded with a fixed base; the stance ankle is held by a
point-to-point constraint, the ankle torque follows the COP law (eq. 17) from the measured
ground reaction of the previous physics step, the exoskeleton's stance knee is held by a
brake (a zero-velocity motor whose torque is Gamma_1), every other joint is free: no
damping, no motors, no collision shapes. Ground contact of the swing foot is detected
geometrically (its sole against y = 0).

Touchdown: after mid-step (swing ankle ahead of the stance ankle), the swing knee reaching
full extension (theta4 = 0, the end of the designed swing, as in x(T); the state is
interpolated to that instant within the last physics step) with the sole
within ``ground_tolerance`` of the ground (the landing foot is then placed on the ground:
:meth:`BipedWorld.set_state` puts the stance sole at y = 0); or, for a foot that lands while its knee is
still bent, the sole's first downward crossing once it is ``ground_tolerance`` deep. A sole
below the ground before touchdown is a graded scuff (the nominal gaits skim the ground
during the last 25 ms and dip 1.3-1.5 mm below it; DESIGN.md).

The constraint solver splits the load between the ankle constraint and the knee brake in
an oscillating way at the physics rate; reactions and brake torques are reported as means
over ``sensor_window`` seconds (the impulse over the window is right).
"""

from __future__ import annotations

import math
import os
import tempfile

import numpy as np

from exo_envs.model.coordinates import from_pinocchio, joint_variables, relabel_legs, to_pinocchio
from exo_envs.model.gait import cop_abscissa
from exo_envs.model.geometry import joint_positions
from exo_envs.model.parameters import BipedModel
from exo_envs.model.urdf import biped_urdf

from .bullet import bullet_client, p, quiet
from .result import BLOWUP_RATE, FALL_HIP_HEIGHT, FALL_TRUNK_ANGLE, TOUCHDOWN_AFTER, SingleSupportResult

CARRIER_MASS = 1e-4
"""kg on each of the two massless links of the planar base (PyBullet needs mass)."""
MOVABLE_JOINTS = [0, 1, 2, 3, 4, 6, 7]  # base_x, base_z, trunk_pitch, hip_1, knee_1, hip_2, knee_2
SHIN_LINK = {1: 4, 2: 7}  # link index of each physical leg's shin
KNEE_JOINT = {1: 4, 2: 7}  # joint index of each physical leg's knee
HIP_JOINT = {1: 3, 2: 6}  # joint index of each physical leg's hip
ANKLE_LINK = {1: 5, 2: 8}  # link index of each physical leg's (massless) ankle


class BipedWorld:
    """One PyBullet client (DIRECT by default) with the biped loaded."""

    def __init__(
        self,
        model: BipedModel,
        step_period: float,
        max_duration: float,
        time_step: float = 5e-4,
        sensor_window: float = 2e-3,
        ground_tolerance: float = 1e-2,
        record_every: int = 0,
        connection_mode: int = p.DIRECT,
    ):
        """``step_period`` T (it times the COP's progression, eq. 17); ``max_duration`` ends a
        single support without touchdown; ``record_every`` > 0 records every n-th physics step
        in the result's trace."""
        self._arguments = (model, step_period, max_duration, time_step, sensor_window, ground_tolerance, record_every)
        self.model = model
        self.step_period, self.max_duration, self.record_every = float(step_period), float(max_duration), record_every
        self.time_step = time_step
        self.ground_tolerance = ground_tolerance
        self.window = max(1, int(round(sensor_window / time_step)))
        with quiet(1):
            self.client = bullet_client.BulletClient(connection_mode=connection_mode)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "biped.urdf")
            with open(path, "w") as f:
                f.write(biped_urdf(model, carrier_mass=CARRIER_MASS))
            self.body = self.client.loadURDF(path, useFixedBase=True, flags=p.URDF_USE_INERTIA_FROM_FILE)
        c = self.client
        n = c.getNumJoints(self.body)
        for link in range(-1, n):
            c.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0)
        c.setJointMotorControlArray(self.body, list(range(n)), p.VELOCITY_CONTROL, forces=[0.0] * n)
        c.setGravity(0, 0, -model.gravity)
        c.setTimeStep(time_step)
        c.setPhysicsEngineParameter(solverResidualThreshold=1e-12, globalCFM=0.0)
        self.stance_leg = 1
        self.constraint = None

    def close(self):
        if self.client is not None:
            self.client.disconnect()
            self.client = None

    def __getstate__(self):
        """A copy (``copy.deepcopy``, pickle) is a new world with its own DIRECT client: the
        state is placed anew at each single support, so the arguments are the whole state."""
        return self._arguments

    def __setstate__(self, arguments):
        self.__init__(*arguments)

    # --- state in the paper's coordinates (leg 1 = stance) -------------------------------
    def set_state(self, x: np.ndarray, xdot: np.ndarray, stance_leg: int):
        """Place the biped at paper state (x, xdot) with physical leg ``stance_leg`` on the
        ground at its ankle, and lock that knee if the model has the exoskeleton."""
        c = self.client
        self.stance_leg = stance_leg
        x = np.array(x, dtype=float)
        x[6] += self.model.foot.ankle_height - joint_positions(self.model, x)["ankle_1"][1]  # sole on y = 0
        phys = (lambda v: v) if stance_leg == 1 else relabel_legs
        for j, q, v in zip(MOVABLE_JOINTS, to_pinocchio(phys(x)), to_pinocchio(phys(xdot))):
            c.resetJointState(self.body, j, q, v)
        if self.constraint is not None:
            c.removeConstraint(self.constraint)
        ankle = joint_positions(self.model, x)["ankle_1"]
        pivot = [ankle[0], 0.0, ankle[1]]
        self.constraint = c.createConstraint(
            self.body, ANKLE_LINK[stance_leg], -1, -1, p.JOINT_POINT2POINT, [0, 0, 0], [0, 0, 0], pivot
        )
        c.changeConstraint(self.constraint, maxForce=1e7)
        for leg in (1, 2):
            braked = self.model.has_exoskeleton and leg == stance_leg
            c.setJointMotorControl2(
                self.body, KNEE_JOINT[leg], p.VELOCITY_CONTROL, targetVelocity=0.0, force=1e6 if braked else 0.0
            )
        self.stance_ankle = ankle
        self.start = (x, np.asarray(xdot, dtype=float))

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        js = self.client.getJointStates(self.body, MOVABLE_JOINTS)
        x = from_pinocchio(np.array([s[0] for s in js]))
        v = from_pinocchio(np.array([s[1] for s in js]))
        if self.stance_leg == 2:
            x, v = relabel_legs(x), relabel_legs(v)
        return x, v

    # --- one ballistic single support --------------------------------------------------------
    def single_support(self, x: np.ndarray, xdot: np.ndarray, stance_leg: int = 1) -> SingleSupportResult:
        """The engine protocol's call (:class:`exo_envs.sim.engine.SingleSupportEngine`):
        :meth:`set_state`, then :meth:`simulate`."""
        self.set_state(x, xdot, stance_leg)
        return self.simulate(self.record_every)

    def simulate(self, record_every: int = 0, detect_touchdown: bool = True) -> SingleSupportResult:
        """Simulate from the current state until touchdown, a fall, a blow-up or
        ``max_duration``; ``record_every`` > 0 records every n-th physics step.

        The loop does only what must be decided at each physics step (COP torque, blow-up,
        fall, scuff, touchdown) on PyBullet's own coordinates; the rest (paper coordinates,
        sensor means, W_ss, knee hyperextension, trace) is computed on the whole history."""
        cid, body, m, dt = self.client._client, self.body, self.model, self.time_step
        step_period, max_duration = self.step_period, self.max_duration
        ly = m.foot.ankle_height
        stance, swing = self.stance_leg, 3 - self.stance_leg
        shin, swing_ankle = SHIN_LINK[stance], ANKLE_LINK[swing]
        swing_knee = MOVABLE_JOINTS.index(KNEE_JOINT[swing])
        stance_knee = MOVABLE_JOINTS.index(KNEE_JOINT[stance])
        braked = m.has_exoskeleton
        hip_min, trunk_max = FALL_HIP_HEIGHT * m.leg_length + ly, FALL_TRUNK_ANGLE
        ahead_of = self.stance_ankle[0]
        n_max = int(np.ceil(max_duration / dt - 1e-9))
        q_hist, v_hist = np.empty((n_max, 7)), np.empty((n_max, 7))
        r_hist, brake_hist, gamma_hist = np.empty((n_max, 2)), np.empty(n_max), np.empty(n_max)
        cop = cop_abscissa(m, np.arange(n_max) * dt / step_period)
        rx = ry = 0.0
        scuff, dip, fraction = 0.0, None, 1.0
        knee_before = joint_variables(self.start[0])[3]  # swing knee, theta4
        event, reason, k = "timeout", "", n_max
        for i in range(n_max):
            gamma5 = cop[i] * ry + ly * rx  # eq. (17) with the last measured reaction
            # Gamma_5 counter-clockwise in the sagittal plane is about -y in the URDF frame
            p.applyExternalTorque(body, shin, (0.0, -gamma5, 0.0), p.WORLD_FRAME, physicsClientId=cid)
            p.stepSimulation(physicsClientId=cid)
            f = p.getConstraintState(self.constraint, physicsClientId=cid)
            rx, ry = -f[0], -f[2]
            js = p.getJointStates(body, MOVABLE_JOINTS, physicsClientId=cid)
            q, v = [s[0] for s in js], [s[1] for s in js]
            q_hist[i], v_hist[i], r_hist[i], gamma_hist[i] = q, v, (rx, ry), gamma5
            brake_hist[i] = js[stance_knee][3] if braked else 0.0
            if not math.isfinite(sum(q) + sum(v)) or max(map(abs, v)) > BLOWUP_RATE:
                event, reason, k = "blowup", "simulator state not finite or |velocity| too high", i
                break
            if q[1] < hip_min or abs(q[2]) > trunk_max:  # hip height, trunk pitch = q5
                event, reason, k = "fall", "hip too low or trunk past the fall angle", i + 1
                break
            ankle = p.getLinkState(body, swing_ankle, computeForwardKinematics=1, physicsClientId=cid)[4]
            sole, swing_ahead, t = ankle[2] - ly, ankle[0] > ahead_of, (i + 1) * dt
            if sole < 0 and not swing_ahead:
                scuff = max(scuff, -sole)
            elif detect_touchdown and swing_ahead and t > TOUCHDOWN_AFTER * step_period:
                if sole < 0:
                    scuff = max(scuff, -sole)
                    if dip is None:
                        dip = i + 1  # first downward crossing
                if sole < -self.ground_tolerance:
                    event, k = "touchdown", dip  # a real landing: touchdown at the crossing
                    break
                if q[swing_knee] <= 0 and abs(sole) < self.ground_tolerance:
                    event, k = "touchdown", i + 1  # swing knee fully extended, sole at the ground
                    if knee_before > 0:  # the instant of full extension within the last physics step
                        fraction = knee_before / (knee_before - q[swing_knee])
                    break
            knee_before = q[swing_knee]
        return self._result(
            event, reason, k, fraction, q_hist, v_hist, r_hist, brake_hist, gamma_hist, scuff, record_every
        )

    def _result(self, event, reason, k, fraction, q_hist, v_hist, r_hist, brake_hist, gamma_hist, scuff, record_every):
        """The single support's outcome from its first ``k`` physics steps (``k`` = 0: the
        blow-up came at once and the state before it is the start state), the event at
        ``fraction`` of the last one (the state interpolated linearly)."""
        m, dt, braked = self.model, self.time_step, self.model.has_exoskeleton
        to_paper = from_pinocchio if self.stance_leg == 1 else (lambda a: relabel_legs(from_pinocchio(a)))
        x0, xd0 = self.start
        x_hist = np.vstack([x0, to_paper(q_hist[:k])])
        xd_hist = np.vstack([xd0, to_paper(v_hist[:k])])
        before = max(k - 1, 0)
        x = x_hist[before] + fraction * (x_hist[k] - x_hist[before])
        xd = xd_hist[before] + fraction * (xd_hist[k] - xd_hist[before]) if event != "blowup" else np.zeros(7)
        r, brake, gamma5 = r_hist[:k], brake_hist[:k], gamma_hist[:k]
        r_mean, brake_mean = _window_mean(r, self.window), _window_mean(brake, self.window)
        settled = r_mean[self.window - 1 :]
        min_ry = settled[:, 1].min() if len(settled) else np.inf
        pushing = settled[settled[:, 1] > 0]
        max_fric = (np.abs(pushing[:, 0]) / pushing[:, 1]).max() if len(pushing) else 0.0
        theta = joint_variables(np.vstack([x_hist[1:k], x]))  # up to the event
        hyper = max(
            0.0, float((-theta[:, 3]).max(initial=0.0)), 0.0 if braked else float((-theta[:, 0]).max(initial=0.0))
        )  # swing knee, free stance knee
        step = np.full(k, dt)
        step[k - 1 :] *= fraction  # the event's share of the last physics step
        W_ss = float(np.abs(gamma5 * xd_hist[1:, 0]) @ step)  # eq. (31)
        trace = {}
        if record_every:
            rows = slice(record_every - 1, k, record_every)
            t = np.arange(1, k + 1) * dt
            trace = {
                "t": t[rows],
                "x": x_hist[1:][rows],
                "xdot": xd_hist[1:][rows],
                "reaction": r_mean[rows],
                "ankle_torque": gamma5[rows],
                "brake_torque": brake_mean[rows],
            }
        pos = joint_positions(m, x)
        return SingleSupportResult(
            event=event,
            duration=(k - 1 + fraction) * dt if k else 0.0,
            x=x,
            xdot=xd,
            W_ss=W_ss,
            step_length=float(pos["ankle_2"][0] - self.stance_ankle[0]),
            scuff_depth=float(scuff),
            min_vertical_reaction=float(min_ry),
            max_friction_ratio=float(max_fric),
            knee_hyperextension=float(hyper),
            reason=reason,
            trace=trace,
        )


def _window_mean(a: np.ndarray, window: int) -> np.ndarray:
    """Mean of each sample with the ``window - 1`` before it (the sample itself before that)."""
    c = np.concatenate([np.zeros((1,) + a.shape[1:]), np.cumsum(a, axis=0)])
    out = a.astype(float).copy()
    if len(a) >= window:
        out[window - 1 :] = (c[window:] - c[:-window]) / window
    return out
