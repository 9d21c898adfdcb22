"""One control step of BrakeWalk-v0 on PyBullet (``engine="pybullet"``): the same task as the
compiled kernel (:mod:`exo_envs.task.brake_batch`, whose :class:`~exo_envs.task.brake_batch.Out`
rows it fills), the single support simulated by :class:`exo_envs.sim.brake_world.BrakeWorld`.

What differs from the exact engine, by construction:

- the brakes are PyBullet's motors, holding and slipping by its constraint solver;
- the ankle's cut (eq. 17) reads the reaction of the previous physics step;
- a touchdown is found at the end of the physics step in which the swing foot lands (no search
  within it); its impact is the paper's passive one (eqs. 25-26), computed by
  :meth:`exo_envs.sim.torque.TorqueDynamics.velocity_jump` with the locked knees held, and the
  biped is placed on its new stance foot.
"""

from __future__ import annotations

import numpy as np

from exo_envs.gait.compiled import Param
from exo_envs.model.chain import PlanarChain
from exo_envs.model.coordinates import D
from exo_envs.model.geometry import joint_positions
from exo_envs.model.parameters import BipedModel
from exo_envs.sim.brake_world import BrakeWorld
from exo_envs.sim.torque import TorqueDynamics

from .brake_batch import Out, Q

SLIP_SHARE = 0.999
"""A locked brake whose torque is at this share of ``brake_torque`` or above is slipping."""


class BulletBrakeBatch:
    """:class:`~exo_envs.task.brake_batch.BrakeBatch`'s arrays and :meth:`run`, each row a
    PyBullet world of its own."""

    def __init__(self, model: BipedModel, P: np.ndarray, n: int):
        self.P, self.n, self.model = P, n, model
        T0 = P.shape[0] - Q.SIZE
        self.task = P[T0:]
        self.S = np.zeros((n, 11))
        self.ENV = np.zeros((n, 4))  # stance ankle x, time in step, physical stance leg, step energy
        self.MODE = np.zeros((n, 2), np.int64)
        self.SIGMA = np.zeros((n, 2))
        self.CMD = np.zeros((n, 2), np.int64)
        self.OUT = np.zeros((n, Out.SIZE))
        self.W = np.zeros(n)
        self.dynamics = TorqueDynamics(PlanarChain.from_model(model))
        self.worlds = [BrakeWorld(model, P[Param.T], self.task[Q.DT], self.task[Q.BRAKE]) for _ in range(n)]
        self._placed = [None] * n  # the (S, ENV) each world was left at

    def close(self) -> None:
        for w in self.worlds:
            w.close()

    def run(self, rows, gamma: np.ndarray, commands: np.ndarray) -> np.ndarray:
        """One control step of ``rows`` with the human's torques (rows, 5) and the brakes'
        commands (rows, 2); their :class:`~exo_envs.task.brake_batch.Out` rows."""
        index = np.arange(self.n)[rows]
        for r, e in enumerate(index):
            self.CMD[e] = commands[r]
            self._step(e, np.asarray(gamma[r], float))
            self.W[e] = self.OUT[e, Out.STEP_ENERGY] if self.OUT[e, Out.TOUCHDOWNS] > 0 else self.W[e]
        return self.OUT[index]

    def _step(self, e: int, gamma: np.ndarray) -> None:
        """:func:`exo_envs.task.brake_batch.control_step` of row ``e`` on its world."""
        s, env, out, task, m = self.S[e], self.ENV[e], self.OUT[e], self.task, self.model
        world = self.worlds[e]
        placed = self._placed[e]
        if placed is None or not (np.array_equal(placed[0], s) and np.array_equal(placed[1], env)):  # a reset
            world.place(s, env[0], 1 + int(env[2]), self.CMD[e])
        out[:] = 0.0
        pen = out[Out.PENALTIES :]
        dt, ls, lt, ly = task[Q.DT], m.shin.length, m.thigh.length, m.foot.ankle_height
        hip0 = env[0] - ls * np.sin(s[0]) - lt * np.sin(s[1])
        for _ in range(int(task[Q.SUBSTEPS])):
            world.brake(self.CMD[e])
            x, xd, ankle, brakes = world.physics_step(gamma)
            env[1] += dt
            if not (np.all(np.isfinite(x)) and np.all(np.abs(xd[:5]) <= task[Q.RATE_MAX])):
                out[Out.EVENT] = 2
                break
            rates = xd @ D[:, :5]  # theta_1..theta_5 dot, eq. (4)
            power = np.abs(gamma[:4] * rates[:4]).sum() + abs(ankle * rates[4])  # eqs. (31)-(32)
            out[Out.ENERGY] += power * dt
            env[3] += power * dt
            self._checks(world.reaction, gamma[4] - ankle, pen)
            slipping = [self.CMD[e, k] and abs(brakes[k]) >= SLIP_SHARE * task[Q.BRAKE] for k in range(2)]
            self.MODE[e] = [0 if not self.CMD[e, k] else 2 if slipping[k] else 1 for k in range(2)]
            out[Out.BRAKE_TORQUE : Out.BRAKE_TORQUE + 2] = brakes * self.CMD[e]
            pen[4] = max(pen[4], max((abs(rates[[0, 3][k]]) for k in range(2) if slipping[k]), default=0.0))
            pen[3] = max(pen[3], -np.rad2deg(x[1] - x[0]), -np.rad2deg(x[2] - x[3]))  # theta_1, theta_4
            pos = joint_positions(m, x)
            sole = pos["ankle_2"][1] - ly
            ahead = pos["ankle_2"][0] - pos["ankle_1"][0] > 0
            clearance = task[Q.CLEARANCE]
            landing = min(sole + clearance, max(sole - clearance, x[2] - x[3]))  # brake_batch._landing
            s[:5], s[5:10] = x[:5], xd[:5]
            if landing <= 0 and ahead and env[1] > task[Q.AFTER]:
                s[:10] = self._impact(e, x, xd, pos, out, pen)
            elif sole < 0:
                pen[5] = max(pen[5], 1000.0 * (-sole - clearance))
            if pos["hip"][1] < task[Q.HIP_MIN] or abs(x[4]) > task[Q.TRUNK_MAX]:
                out[Out.EVENT] = 1
                break
        out[Out.PROGRESS] = env[0] - ls * np.sin(s[0]) - lt * np.sin(s[1]) - hip0
        self._placed[e] = (s.copy(), env.copy())

    def _checks(self, reaction: np.ndarray, cut: float, pen: np.ndarray) -> None:
        """The stance foot's graded violations (:func:`exo_envs.task.brake_batch._foot_checks`)."""
        rx, ry = reaction
        weight = self.task[Q.WEIGHT]
        pen[0] = max(pen[0], -ry / (0.01 * weight))
        if ry > 0:
            pen[1] = max(pen[1], (abs(rx) - self.task[Q.MU] * ry) / (0.01 * weight))
        pen[2] = max(pen[2], abs(cut) / 10.0)

    def _impact(self, e, x, xd, pos, out, pen):
        """The passive impact (eqs. 25-26, the locked knees held), the legs relabelled, the
        world placed on the new stance foot; s = (q, dq) after it."""
        env, cmd, m = self.ENV[e], self.CMD[e], self.model
        xd_plus, impulses = self.dynamics.velocity_jump(x, xd, 2, (bool(cmd[0]), bool(cmd[1])))
        ls, lt = m.shin.length, m.thigh.length
        trailing = ls * np.sin(x[0]) * xd_plus[0] + lt * np.sin(x[1]) * xd_plus[1] + xd_plus[6]  # J_r1 xdot^+
        pen[6] = max(pen[6], 100.0 * max(0.0, -trailing) + max(0.0, -impulses[1]))
        step_length = float(pos["ankle_2"][0] - pos["ankle_1"][0])
        env[0] += step_length
        env[2] = 1.0 - env[2]
        out[Out.TOUCHDOWNS] += 1
        out[Out.STEP_ENERGY], out[Out.STEP_LENGTH], out[Out.STEP_DURATION] = env[3], step_length, env[1]
        env[1] = env[3] = 0.0
        cmd[:] = cmd[::-1].copy()
        swap = [3, 2, 1, 0, 4]
        q, dq = x[swap], xd_plus[swap]
        s = np.r_[q, dq]
        self.worlds[e].place(s, env[0], 1 + int(env[2]), cmd)
        self.MODE[e] = cmd  # a locked knee is at rest after the impact
        return s
