"""Seed 002's walk in PyBullet: the planned joint trajectories (:mod:`exo_envs.gait.zmp_plan`)
tracked by the position-controlled motors of :class:`exo_envs.sim.exo3d_world.Exo3DWorld`
at its physics rate towards :meth:`exo_envs.gait.zmp_plan.Plan.targets`; the ZMP is
measured from the contact forces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.gait.prioritised_ik import PrioritisedIK
from exo_envs.gait.zmp_plan import START, Plan
from exo_envs.sim.exo3d_world import RATE, Exo3DWorld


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


@dataclass(frozen=True)
class Perturbation:
    """What disturbs a walk: white Gaussian noise of ``target_noise`` rad on every joint target,
    fresh every IK period (10 ms, as a residual policy explores), and a ``push`` (N s, world x
    and y) on the pelvis, spread over ``push_duration`` s from ``push_at`` s into the walk."""

    target_noise: float = 0.0
    push: tuple[float, float] = (0.0, 0.0)
    push_at: float = 0.0
    push_duration: float = 0.1
    seed: int = 0

    def force(self, elapsed: float) -> np.ndarray | None:
        """The push's force (N) at ``elapsed`` s into the walk, None outside it."""
        if not any(self.push) or not self.push_at <= elapsed < self.push_at + self.push_duration - 1e-12:
            return None
        return np.r_[self.push, 0.0] / self.push_duration


def simulate(
    plan: Plan,
    ik: PrioritisedIK,
    rate: float = RATE,
    start: float = START,
    perturbation: Perturbation | None = None,
    until: float | None = None,
) -> Walk:
    """Track the plan's joints in PyBullet from the plan's state at ``start`` (s: its
    configuration and rates, base included; :data:`exo_envs.gait.zmp_plan.START`), disturbed by
    ``perturbation``, for ``until`` s (default: to the plan's end); stop on a fall (pelvis below
    0.5 m or torso roll beyond 45 deg)."""
    world = Exo3DWorld(ik.params, ik.model, rate)
    perturbation = perturbation or Perturbation()
    rng = np.random.default_rng(perturbation.seed)
    per_tick = int(round(ik.T * rate))
    try:
        k0 = int(round(start / ik.T))
        world.reset(plan.q[k0], plan.v[k0], plan.t[k0])
        out = {key: [] for key in ("t", "com", "zmp", "roll", "yaw", "left", "right", "fz", "err", "margin")}
        fell, energy, noise = False, 0.0, np.zeros(len(ik.lo))
        end = plan.t[-1] - plan.t[k0] if until is None else min(until, plan.t[-1] - plan.t[k0])
        for i in range(int(round(end * rate)) + 1):
            t = plan.t[k0] + i / rate
            if perturbation.target_noise and i % per_tick == 0:
                noise = perturbation.target_noise * rng.standard_normal(len(noise))
            q_ref, v_ref = plan.targets(t)
            energy += world.step(np.clip(q_ref + noise, ik.lo, ik.hi), v_ref, perturbation.force(i / rate))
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
    )
