"""How much disturbance seed 002's walk survives in PyBullet: white noise on the joint
targets, and the largest pelvis push at several phases of the gait.

    python -m baselines.zmp robustness --out DIR [--episodes 5] [--json] [--quick]

Measured for each controller (today the open-loop tracker of the ZMP + IK plan):

- ``white_noise_survived`` of ``episodes``: 10 s walks with ``NOISE`` rad of white noise on every
  joint target, fresh every 10 ms;
- ``push_lateral_Ns``, ``push_forward_Ns``: the largest push (``PUSH_DURATION`` s on the pelvis)
  survived at every phase of :data:`PHASES`, the least over the phases (lateral: the least of
  both sides); a walk survives a push if it does not fall within ``AFTER_PUSH`` s;
- ``edge_fraction`` and ``J_per_m`` of the unperturbed 10 s walk.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.gait.prioritised_ik import PrioritisedIK
from exo_envs.gait.zmp_plan import START, TABLE_I_HIP_WIDTH, cached_plan

from .walk import Perturbation, simulate

NOISE = 0.005
"""rad: the white noise on the joint targets."""
DURATION = 10.0
"""s of each noisy and unperturbed walk."""
PUSH_DURATION = 0.1
"""s over which a push acts."""
AFTER_PUSH = 4.0
"""s walked after a push's start (a lateral fall takes 2-3 s to show)."""
PHASES = {"early single support": 0.1, "mid single support": 0.5, "late single support": 0.9, "double support": None}
"""Where in the second step a push lands: a fraction of single support, or mid double support."""
DIRECTIONS = {"forward": (1.0, 0.0), "left": (0.0, 1.0), "right": (0.0, -1.0)}
FIRST_PUSH, LARGEST_PUSH, BISECTIONS = 2.0, 64.0, 3
"""N s: the push bracket is doubled from FIRST_PUSH until a fall (or LARGEST_PUSH), then bisected."""


@dataclass
class Robustness:
    white_noise_survived: int
    episodes: int
    push_lateral_Ns: float
    push_forward_Ns: float
    pushes: dict  # {direction: {phase: N s survived}}
    edge_fraction: float
    J_per_m: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def push_time(gait, phase: float | None) -> float:
    """s into the walk (which starts at START) of a push at ``phase`` of the second step."""
    k_start = gait.period  # single support 1 begins
    t = k_start + (gait.t_s + gait.t_d / 2 if phase is None else phase * gait.t_s)
    return t - START


def largest_push(plan, ik, direction, at: float) -> float:
    """The largest push (N s) along ``direction`` at ``at`` s survived, to the bracket's resolution."""

    def survives(impulse: float) -> bool:
        push = tuple(impulse * np.asarray(direction))
        perturbation = Perturbation(push=push, push_at=at, push_duration=PUSH_DURATION)
        return not simulate(plan, ik, perturbation=perturbation, until=at + AFTER_PUSH).fell

    lo, hi = 0.0, FIRST_PUSH
    while hi <= LARGEST_PUSH and survives(hi):
        lo, hi = hi, 2 * hi
    if hi > LARGEST_PUSH:
        return lo
    for _ in range(BISECTIONS):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if survives(mid) else (lo, mid)
    return lo


def measure(episodes: int = 5, phases: dict = PHASES, directions: dict = DIRECTIONS, progress=None) -> Robustness:
    """The open-loop tracker's :class:`Robustness` (Table I's gait, 0.042 m/s)."""
    plan = cached_plan(float(TABLE_I_HIP_WIDTH), 0.042, float(START + DURATION))
    ik = PrioritisedIK(plan.params)
    say = progress or (lambda text: None)
    nominal = simulate(plan, ik)
    survived = 0
    for seed in range(episodes):
        walk = simulate(plan, ik, perturbation=Perturbation(target_noise=NOISE, seed=seed))
        survived += not walk.fell
        say(f"white noise {1e3 * NOISE:g} mrad, episode {seed + 1}/{episodes}: {walk.t[-1] - START:.2f} s")
    pushes = {}
    for name, direction in directions.items():
        pushes[name] = {}
        for phase_name, phase in phases.items():
            pushes[name][phase_name] = largest_push(plan, ik, direction, push_time(plan.gait, phase))
            say(f"push {name} at {phase_name}: {pushes[name][phase_name]:.2f} N s survived")
    lateral = [v for side in ("left", "right") if side in pushes for v in pushes[side].values()]
    return Robustness(
        survived,
        episodes,
        float(min(lateral)) if lateral else float("nan"),
        float(min(pushes["forward"].values())) if "forward" in pushes else float("nan"),
        pushes,
        nominal.edge_fraction(),
        nominal.energy_per_metre(),
    )
