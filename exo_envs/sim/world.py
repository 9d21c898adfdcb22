"""Single support of the biped in PyBullet (seed 000, eqs. 11-17 simulated).

The generated URDF (planar base) is loaded with a fixed base; the stance ankle is held by a
point-to-point constraint, the ankle torque follows the COP law (eq. 17) from the measured
ground reaction of the previous physics step, the exoskeleton's stance knee is held by a
brake (a zero-velocity motor whose torque is Gamma_1), every other joint is free: no
damping, no motors, no collision shapes. Ground contact of the swing foot is detected
geometrically (its sole against y = 0).

Touchdown: after mid-step (swing ankle ahead of the stance ankle), the swing knee reaching
full extension (theta4 = 0, the end of the designed swing, as in x(T)) with the sole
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

import os
import tempfile
from dataclasses import dataclass, field

import numpy as np
import pybullet as p
from pybullet_utils import bullet_client

from exo_envs.model.coordinates import from_pinocchio, joint_variables, relabel_legs, to_pinocchio
from exo_envs.model.gait import cop_abscissa
from exo_envs.model.geometry import joint_positions
from exo_envs.model.parameters import BipedModel
from exo_envs.model.urdf import biped_urdf

CARRIER_MASS = 1e-4
"""kg on each of the two massless links of the planar base (PyBullet needs mass)."""
_MOVABLE = [0, 1, 2, 3, 4, 6, 7]  # base_x, base_z, trunk_pitch, hip_1, knee_1, hip_2, knee_2
_SHIN = {1: 4, 2: 7}  # link index of each physical leg's shin
_KNEE = {1: 4, 2: 7}  # joint index of each physical leg's knee
_ANKLE = {1: 5, 2: 8}


@dataclass
class SingleSupportResult:
    """What one simulated single support produced (paper coordinates, stance = leg 1)."""

    event: str  # "touchdown", "fall", "timeout" or "blowup"
    duration: float
    x: np.ndarray  # state at the event
    xdot: np.ndarray
    W_ss: float  # eq. (31), J
    step_length: float  # swing ankle ahead of the stance ankle at the event, m
    scuff_depth: float  # deepest swing sole below ground before touchdown, m (>= 0)
    min_vertical_reaction: float  # N
    max_friction_ratio: float  # max |r_x| / r_y
    knee_hyperextension: float  # max hyperextension of a free knee, rad (>= 0)
    reason: str = ""
    trace: dict = field(default_factory=dict, repr=False)  # recorded samples if asked


class BipedWorld:
    """One PyBullet client (DIRECT by default) with the biped loaded."""

    def __init__(self, model: BipedModel, time_step: float = 5e-4, sensor_window: float = 2e-3,
                 ground_tolerance: float = 1e-2, connection_mode: int = p.DIRECT):
        self.model = model
        self.time_step = time_step
        self.ground_tolerance = ground_tolerance
        self.window = max(1, int(round(sensor_window / time_step)))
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

    # --- state in the paper's coordinates (leg 1 = stance) -------------------------------
    def set_state(self, x: np.ndarray, xdot: np.ndarray, stance_leg: int):
        """Place the biped at paper state (x, xdot) with physical leg ``stance_leg`` on the
        ground at its ankle, and lock that knee if the model has the exoskeleton."""
        c = self.client
        self.stance_leg = stance_leg
        x = np.array(x, dtype=float)
        x[6] += self.model.foot.ankle_height - joint_positions(self.model, x)["ankle_1"][1]  # sole on y = 0
        phys = (lambda v: v) if stance_leg == 1 else relabel_legs
        for j, q, v in zip(_MOVABLE, to_pinocchio(phys(x)), to_pinocchio(phys(xdot))):
            c.resetJointState(self.body, j, q, v)
        if self.constraint is not None:
            c.removeConstraint(self.constraint)
        ankle = joint_positions(self.model, x)["ankle_1"]
        self.constraint = c.createConstraint(self.body, _ANKLE[stance_leg], -1, -1, p.JOINT_POINT2POINT,
                                             [0, 0, 0], [0, 0, 0], [ankle[0], 0.0, ankle[1]])
        c.changeConstraint(self.constraint, maxForce=1e7)
        for leg in (1, 2):
            braked = self.model.has_exoskeleton and leg == stance_leg
            c.setJointMotorControl2(self.body, _KNEE[leg], p.VELOCITY_CONTROL, targetVelocity=0.0,
                                    force=1e6 if braked else 0.0)
        self.stance_ankle = ankle

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        js = self.client.getJointStates(self.body, _MOVABLE)
        x = from_pinocchio(np.array([s[0] for s in js]))
        v = from_pinocchio(np.array([s[1] for s in js]))
        if self.stance_leg == 2:
            x, v = relabel_legs(x), relabel_legs(v)
        return x, v

    # --- one ballistic single support --------------------------------------------------------
    def single_support(self, step_period: float, max_duration: float, record_every: int = 0,
                       detect_touchdown: bool = True) -> SingleSupportResult:
        """Simulate from the current state until touchdown, a fall, a blow-up or
        ``max_duration``; ``record_every`` > 0 records every n-th physics step."""
        c, m, dt = self.client, self.model, self.time_step
        ly = m.foot.ankle_height
        shin, knee_joint = _SHIN[self.stance_leg], _KNEE[self.stance_leg]
        braked = m.has_exoskeleton
        r_hist = np.zeros((self.window, 2))
        brake_hist = np.zeros(self.window)
        r_now = np.zeros(2)
        power = []
        min_ry, max_fric, hyper, scuff, dip = np.inf, 0.0, 0.0, 0.0, None
        trace = {k: [] for k in ("t", "x", "xdot", "reaction", "ankle_torque", "brake_torque")}
        x, xd = self.state()
        event, reason, k, t = "timeout", "", 0, 0.0
        while t < max_duration - 1e-12:
            lx = float(cop_abscissa(m, t / step_period))
            gamma5 = lx * r_now[1] + ly * r_now[0]  # eq. (17) with the last measured reaction
            # Gamma_5 counter-clockwise in the sagittal plane is about -y in the URDF frame
            c.applyExternalTorque(self.body, shin, [0.0, -gamma5, 0.0], p.WORLD_FRAME)
            c.stepSimulation()
            k += 1
            t = k * dt
            f = c.getConstraintState(self.constraint)
            r_now = -np.array([f[0], f[2]])
            r_hist[k % self.window] = r_now
            r_mean = r_hist.mean(0) if k >= self.window else r_now
            brake = c.getJointState(self.body, knee_joint)[3] if braked else 0.0
            brake_hist[k % self.window] = brake
            x_prev = x
            x, xd = self.state()
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(xd))) or np.abs(xd).max() > 200:
                event, reason = "blowup", "simulator state not finite or |velocity| > 200"
                x, xd = x_prev, np.zeros(7)
                break
            power.append(abs(gamma5 * xd[0]))
            if k >= self.window:
                min_ry = min(min_ry, r_mean[1])
                if r_mean[1] > 0:
                    max_fric = max(max_fric, abs(r_mean[0]) / r_mean[1])
            theta = joint_variables(x)
            hyper = max(hyper, -theta[3], 0.0 if braked else -theta[0])  # swing knee, free stance knee
            if record_every and k % record_every == 0:
                for key, val in zip(trace, (t, x, xd, r_mean, gamma5, brake_hist.mean())):
                    trace[key].append(val)
            pos = joint_positions(m, x)
            sole = pos["ankle_2"][1] - ly
            swing_ahead = pos["ankle_2"][0] > self.stance_ankle[0]
            if pos["hip"][1] < 0.55 * m.leg_length + ly or abs(x[4]) > np.deg2rad(60):
                event, reason = "fall", "hip too low or trunk past 60 deg"
                break
            if sole < 0 and not swing_ahead:
                scuff = max(scuff, -sole)
            elif detect_touchdown and swing_ahead and t > 0.3 * step_period:
                if sole < 0:
                    scuff = max(scuff, -sole)
                    if dip is None:
                        dip = (t, x.copy(), xd.copy())  # first downward crossing
                if sole < -self.ground_tolerance:
                    t, x, xd = dip  # a real landing: touchdown at the crossing
                    event = "touchdown"
                    break
                if theta[3] <= 0 and abs(sole) < self.ground_tolerance:
                    event = "touchdown"  # swing knee fully extended with the sole at the ground
                    break
        W_ss = float(np.sum(power) * dt) if power else 0.0
        pos = joint_positions(m, x)
        return SingleSupportResult(
            event=event, duration=t, x=x, xdot=xd, W_ss=W_ss,
            step_length=float(pos["ankle_2"][0] - self.stance_ankle[0]),
            scuff_depth=float(scuff), min_vertical_reaction=float(min_ry), max_friction_ratio=float(max_fric),
            knee_hyperextension=float(hyper), reason=reason,
            trace={key: np.array(v) for key, v in trace.items()} if record_every else {},
        )
