"""How much disturbance Soliman et al.'s walk survives in PyBullet, for each controller of
:data:`exo_envs.task.zmp_walk.CONTROLLERS`: white noise on the joint targets, and the largest
pelvis push at several phases of the gait.

    python -m baselines.zmp robustness --out DIR [--episodes 5] [--json] [--quick] [--workers 2]

Measured for each controller:

- ``white_noise_survived`` of ``episodes``: 10 s walks with ``NOISE`` rad of white noise on every
  joint target, fresh every 10 ms;
- ``push_lateral_Ns``, ``push_forward_Ns``: the largest push (``PUSH_DURATION`` s on the pelvis)
  survived at every phase of :data:`PHASES`, the least over the phases (lateral: the least of
  both sides); a walk survives a push if it does not fall within ``AFTER_PUSH`` s;
- ``edge_fraction`` and ``J_per_m`` of the unperturbed 10 s walk.

Each walk is one unit fixed by its own parameters, so ``workers`` processes give the same
numbers as one.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from exo_envs.gait.prioritised_ik import PrioritisedIK
from exo_envs.gait.zmp_plan import START, TABLE_I_HIP_WIDTH
from exo_envs.task.zmp_walk import CLOCK_MARGIN, CONTROLLERS, PUSH_DURATION, Perturbation, controller_plan

from .walk import simulate

NOISE = 0.005
"""rad: the white noise on the joint targets."""
DURATION = 10.0
"""s of each noisy and unperturbed walk."""
AFTER_PUSH = 4.0
"""s walked after a push's start (a lateral fall takes 2-3 s to show)."""
PHASES = {"early single support": 0.1, "mid single support": 0.5, "late single support": 0.9, "double support": None}
"""Where in the second step a push lands: a fraction of single support, or mid double support."""
DIRECTIONS = {"forward": (1.0, 0.0), "left": (0.0, 1.0), "right": (0.0, -1.0)}
FIRST_PUSH, LARGEST_PUSH, BISECTIONS = 2.0, 64.0, 3
"""N s: the push bracket is doubled from FIRST_PUSH until a fall (or LARGEST_PUSH), then bisected."""
LABELS = {
    "open_loop": "open-loop ZMP + IK tracker (position motors)",
    "computed_torque": "computed torque (plan's inverse dynamics + joint PD)",
    "corrected_plan": "computed torque on the plan corrected for the multibody ZMP",
    "balanced": "balanced (corrected plan + computed torque + DCM step timing)",
}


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


def table_i_plan(controller: str):
    """``controller``'s plan of Table I's gait (0.042 m/s), long enough for the clock's margin."""
    return controller_plan(controller, TABLE_I_HIP_WIDTH, 0.042, START + DURATION + CLOCK_MARGIN)


def table_i_walk(controller: str, perturbation: Perturbation | None = None, until: float = DURATION):
    """One walk of :func:`table_i_plan` from START with ``controller``."""
    plan = table_i_plan(controller)
    return simulate(plan, PrioritisedIK(plan.params), perturbation=perturbation, until=until, controller=controller)


def push_time(gait, phase: float | None) -> float:
    """s into the walk (which starts at START) of a push at ``phase`` of the second step."""
    k_start = gait.period  # single support 1 begins
    t = k_start + (gait.t_s + gait.t_d / 2 if phase is None else phase * gait.t_s)
    return t - START


def largest_push(controller: str, direction, at: float) -> float:
    """The largest push (N s) along ``direction`` at ``at`` s survived, to the bracket's resolution."""

    def survives(impulse: float) -> bool:
        push = tuple(impulse * np.asarray(direction))
        perturbation = Perturbation(push=push, push_at=at, push_duration=PUSH_DURATION)
        return not table_i_walk(controller, perturbation, until=at + AFTER_PUSH).fell

    lo, hi = 0.0, FIRST_PUSH
    while hi <= LARGEST_PUSH and survives(hi):
        lo, hi = hi, 2 * hi
    if hi > LARGEST_PUSH:
        return lo
    for _ in range(BISECTIONS):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if survives(mid) else (lo, mid)
    return lo


def run_unit(unit: tuple) -> tuple:
    """One unit: ("nominal", controller), ("noise", controller, seed) or ("push", controller,
    direction, phase name); returns (unit, result)."""
    kind, controller, *rest = unit
    if kind == "nominal":
        walk = table_i_walk(controller)
        return unit, (walk.fell, walk.edge_fraction(), walk.energy_per_metre())
    if kind == "noise":
        walk = table_i_walk(controller, Perturbation(target_noise=NOISE, seed=rest[0]))
        return unit, (walk.fell, float(walk.t[-1] - START))
    direction, phase = rest
    at = push_time(table_i_plan(controller).gait, PHASES[phase])
    return unit, largest_push(controller, DIRECTIONS[direction], at)


def measure(
    controllers=tuple(CONTROLLERS),
    episodes: int = 5,
    phases: dict = PHASES,
    directions: dict = DIRECTIONS,
    progress=None,
    workers: int = 1,
) -> dict[str, Robustness]:
    """{controller: :class:`Robustness`} on Table I's gait (0.042 m/s)."""
    say = progress or (lambda text: None)
    units = [(kind, c, *rest) for c in controllers for kind, *rest in _units(episodes, phases, directions)]
    results = {}
    with ProcessPoolExecutor(max(1, workers)) as pool:
        for unit, result in pool.map(run_unit, units):
            results[unit] = result
            say(f"{' '.join(map(str, unit))}: {result}")
    out = {}
    for c in controllers:
        _, edge, per_m = results[("nominal", c)]
        pushes = {d: {p: results[("push", c, d, p)] for p in phases} for d in directions}
        lateral = [v for side in ("left", "right") if side in pushes for v in pushes[side].values()]
        out[c] = Robustness(
            sum(not results[("noise", c, s)][0] for s in range(episodes)),
            episodes,
            float(min(lateral)) if lateral else float("nan"),
            float(min(pushes["forward"].values())) if "forward" in pushes else float("nan"),
            pushes,
            edge,
            per_m,
        )
    return out


def _units(episodes, phases, directions):
    yield ("nominal",)
    for seed in range(episodes):
        yield ("noise", seed)
    for d in directions:
        for p in phases:
            yield ("push", d, p)
