"""One control step of BrakeWalk-v0 on PyBullet (``engine="pybullet"``): the same task as the
compiled kernel (:mod:`exo_envs.task.brake_batch`, whose :class:`~exo_envs.task.brake_batch.Out`
rows it fills), the single support simulated by :class:`exo_envs.sim.brake_world.BrakeWorld`.

What differs from the exact engine, by construction:

- the brakes are PyBullet's motors, holding and slipping by its constraint solver;
- the ankle's cut (eq. 17) reads the reaction of the previous physics step;
- a touchdown is found at the end of the physics step in which the swing foot lands (no search
  within it); its impact is the paper's passive one (eqs. 25-26,
  :meth:`~exo_envs.task.brake_reference.PlainBrakeBatch.impact`), and the biped is placed on
  its new stance foot.
"""

from __future__ import annotations

import numpy as np

from exo_envs.gait.compiled import Param
from exo_envs.model.coordinates import D
from exo_envs.model.parameters import BipedModel
from exo_envs.sim.brake_world import BrakeWorld

from .brake_batch import Out, Q
from .brake_reference import PlainBrakeBatch

SLIP_SHARE = 0.999
"""A locked brake whose torque is at this share of ``brake_torque`` or above is slipping."""


class BulletBrakeBatch(PlainBrakeBatch):
    """The batch's rows, each a PyBullet world of its own."""

    def __init__(self, model: BipedModel, P: np.ndarray, n: int):
        super().__init__(model, P, n)
        self.worlds = [BrakeWorld(model, P[Param.T], self.task[Q.DT], self.task[Q.BRAKE]) for _ in range(n)]
        self._placed = [None] * n  # the (S, ENV) each world was left at

    def close(self) -> None:
        for w in self.worlds:
            w.close()

    def _step(self, e: int, gamma: np.ndarray) -> None:
        """:func:`exo_envs.task.brake_batch.control_step` of row ``e`` on its world."""
        s, env, out, task, m = self.S[e], self.ENV[e], self.OUT[e], self.task, self.model
        world = self.worlds[e]
        placed = self._placed[e]
        if placed is None or not (np.array_equal(placed[0], s) and np.array_equal(placed[1], env)):  # a reset
            world.place(s, env[0], 1 + int(env[2]), self.CMD[e])
        pen = out[Out.PENALTIES :]
        dt, ls, lt = task[Q.DT], m.shin.length, m.thigh.length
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
            self.foot_checks(world.reaction, gamma[4] - ankle, pen)
            slipping = [self.CMD[e, k] and abs(brakes[k]) >= SLIP_SHARE * task[Q.BRAKE] for k in range(2)]
            self.MODE[e] = [0 if not self.CMD[e, k] else 2 if slipping[k] else 1 for k in range(2)]
            out[Out.BRAKE_TORQUE : Out.BRAKE_TORQUE + 2] = brakes * self.CMD[e]
            pen[4] = max(pen[4], max((abs(rates[[0, 3][k]]) for k in range(2) if slipping[k]), default=0.0))
            pen[3] = max(pen[3], -np.rad2deg(x[1] - x[0]), -np.rad2deg(x[2] - x[3]))  # theta_1, theta_4
            s[:5], s[5:10] = x[:5], xd[:5]
            hip_y, ahead, sole = self.geometry(s)
            if self.landing(s) <= 0 and ahead > 0 and env[1] > task[Q.AFTER]:
                s[:10] = self.impact(e, s[:10])
                env[1] = 0.0
                world.place(s, env[0], 1 + int(env[2]), self.CMD[e])
            elif sole < 0:
                pen[5] = max(pen[5], 1000.0 * (-sole - task[Q.CLEARANCE]))
            if hip_y < task[Q.HIP_MIN] or abs(s[4]) > task[Q.TRUNK_MAX]:
                out[Out.EVENT] = 1
                break
        out[Out.PROGRESS] = env[0] - ls * np.sin(s[0]) - lt * np.sin(s[1]) - hip0
        self._placed[e] = (s.copy(), env.copy())
