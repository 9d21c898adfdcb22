"""Soliman et al.'s walk in PyBullet: the planned joint trajectories (:mod:`exo_envs.gait.zmp_plan`)
tracked by the servo of :class:`exo_envs.sim.exo3d_world.Exo3DWorld` at its physics rate, on
the gait clock of one of :data:`exo_envs.task.zmp_walk.CONTROLLERS` (the paper's open-loop
tracking, or the balanced walk); the ZMP is measured from the contact forces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.gait.prioritised_ik import PrioritisedIK
from exo_envs.gait.zmp_plan import START, Plan
from exo_envs.sim.exo3d_world import RATE, Exo3DWorld
from exo_envs.task.zmp_walk import CONTROLLERS, Perturbation, ZMPWalker

__all__ = ["Perturbation", "Walk", "simulate"]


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
    energy: float = 0.0  # J: the actuators' sum |tau qdot| dt over the walk
    dcm: np.ndarray = None  # (n, 2): the COM plus its velocity over omega (the capture point), m
    clock: np.ndarray = None  # (n,): the gait clock's plan time, s (the step timing's; t at rate 1)

    def edge_fraction(self, where: np.ndarray | None = None) -> float:
        """Share of the samples on the ground (of those ``where`` is true at) whose ZMP is within
        1 mm of the support polygon's edge (or outside it): how long a foot rocks on an edge."""
        m = self.zmp_margin if where is None else self.zmp_margin[where]
        m = m[np.isfinite(m)]
        return float(np.mean(m < 1e-3)) if len(m) else float("nan")

    def energy_per_metre(self) -> float:
        """J per metre of forward COM travel; NaN if the COM went less than 1 cm forward (a
        fall on the spot has no cost of transport)."""
        progress = self.com[-1, 0] - self.com[0, 0]
        return self.energy / progress if progress >= 0.01 else float("nan")

    def yaw_drift(self) -> float:
        """deg: the pelvis's heading at the end against the start."""
        return float(self.torso_yaw[-1] - self.torso_yaw[0])

    def min_margin(self) -> float:
        return float(np.nanmin(self.zmp_margin)) if np.isfinite(self.zmp_margin).any() else float("nan")


def simulate(
    plan: Plan,
    ik: PrioritisedIK,
    rate: float = RATE,
    start: float = START,
    perturbation: Perturbation | None = None,
    until: float | None = None,
    controller: str = "open_loop",
) -> Walk:
    """Walk the plan in PyBullet with ``controller`` (a name of
    :data:`exo_envs.task.zmp_walk.CONTROLLERS`) from the plan's state at ``start`` (s: its
    configuration and rates, base included; :data:`exo_envs.gait.zmp_plan.START`), disturbed by
    ``perturbation``, for ``until`` s (default: to the plan's end); stop on a fall (pelvis below
    0.5 m or torso roll beyond 45 deg). The plan must be the controller's
    (:func:`exo_envs.task.zmp_walk.controller_plan`)."""
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}; valid: {', '.join(CONTROLLERS)}")
    spec = CONTROLLERS[controller]
    if bool(spec["zmp_passes"]) != bool(plan.com_offset is not None and np.any(plan.com_offset)):
        raise ValueError(
            f"controller {controller!r} walks a plan with zmp_passes={spec['zmp_passes']}: build it with "
            "exo_envs.task.zmp_walk.controller_plan"
        )
    world = Exo3DWorld(ik.params, ik.model, rate, servo=spec["servo"])
    walker = ZMPWalker(plan, rate, spec["step_timing_gain"], spec["step_timing_dead_band"])
    perturbation = perturbation or Perturbation()
    rng = np.random.default_rng(perturbation.seed)
    per_tick = int(round(ik.T * rate))
    try:
        k0 = int(round(start / ik.T))
        world.reset(plan.q[k0], plan.v[k0], plan.t[k0])
        walker.reset(plan.t[k0])
        keys = ("t", "com", "zmp", "roll", "yaw", "left", "right", "fz", "err", "margin", "dcm", "clock")
        out = {key: [] for key in keys}
        fell, energy, noise, m = False, 0.0, np.zeros(len(ik.lo)), None
        end = plan.t[-1] - plan.t[k0] if until is None else min(until, plan.t[-1] - plan.t[k0])
        for i in range(int(round(end * rate)) + 1):
            t = plan.t[k0] + i / rate
            if i % per_tick == 0:
                if i:  # the first period at rate 1, as the env's
                    walker.update(m)
                if perturbation.target_noise:
                    noise = perturbation.target_noise * rng.standard_normal(len(noise))
            step_energy, q_ref = walker.physics_step(world, ik.lo, ik.hi, noise, perturbation.force(i / rate))
            energy += step_energy
            m = world.measure()
            for key, value in (
                ("t", t),
                ("com", m["com"]),
                ("zmp", m["zmp"]),
                ("roll", m["rpy"][0]),
                ("yaw", m["rpy"][2]),
                ("left", m["soles"]["left"]),
                ("right", m["soles"]["right"]),
                ("fz", m["normal_force"]),
                ("err", np.abs(q_ref - m["q"][7:]).max()),
                ("margin", m["zmp_margin"]),
                ("dcm", m["com"][:2] + m["com_velocity"][:2] / plan.gait.omega),
                ("clock", walker.t),
            ):
                out[key].append(value)
            if m["fell"]:
                fell = True
                break
    finally:
        world.close()
    arrays = {key: np.array(v) for key, v in out.items()}
    return Walk(
        arrays["t"],
        arrays["com"],
        arrays["zmp"],
        arrays["roll"],
        {s: arrays[s] for s in ("left", "right")},
        arrays["fz"],
        fell,
        arrays["err"],
        arrays["margin"],
        arrays["yaw"],
        energy,
        arrays["dcm"],
        arrays["clock"],
    )
