"""The a-posteriori checks of a solved gait, each a :class:`Check`: Aoustin & Formalskii 2017's
(sections 3.3 and 5.1, :func:`gait_checks`), Aoustin 2015's (sections 3.1 and 5.1,
:func:`assist_checks`), and for both, not the papers': every joint within its anatomical range
over the step (:mod:`exo_envs.model.joint_ranges`), and whether the gait is physically possible
(:func:`physically_possible`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.model.coordinates import joint_variables
from exo_envs.model.geometry import joint_positions
from exo_envs.model.joint_ranges import assist_anatomical_angles, biped_anatomical_angles, range_checks
from exo_envs.model.parameters import BipedModel


@dataclass(frozen=True)
class Check:
    """One a-posteriori check of the gait: its name, whether it holds, the measured value."""

    name: str
    ok: bool
    value: float
    unit: str
    description: str

    def as_dict(self) -> dict:
        return {"ok": bool(self.ok), "value": float(self.value), "unit": self.unit, "description": self.description}


def outside_ranges(checks: dict) -> list[str]:
    r"""The joints of the :class:`~exo_envs.model.joint_ranges.RangeCheck`\ s outside their ranges, as text."""
    return [
        f"{c.joint} {c.least:.1f} to {c.largest:.1f} (range {c.low:g} to {c.high:g})"
        for c in checks.values()
        if not c.ok
    ]


def joint_range_check(checks: dict) -> Check:
    r"""One :class:`Check` of the joints' :class:`~exo_envs.model.joint_ranges.RangeCheck`\ s:
    every joint within its anatomical range over the step (the worst margin, deg)."""
    worst = min(checks.values(), key=lambda c: c.margin)
    outside = outside_ranges(checks)
    return Check(
        "joints_within_anatomical_ranges",
        not outside,
        worst.margin,
        "deg",
        "every joint within its anatomical range over the step (worst margin shown"
        + (f"; outside: {', '.join(outside)}" if outside else "")
        + ")",
    )


SOLE_TOLERANCE = 5e-4
"""m: how far a point of the swing sole may pass under the ground for 0 < t < T in a physically
possible gait (the ballistic gaits skim the ground)."""
SOLE_CHECKS = ("swing_sole_above_ground", "swing_sole_over_ground", "swing_foot_edges_over_ground")
"""The checks whose value is a swing sole point's least height over the step (m)."""


def physically_possible(checks: dict[str, Check], ranges: dict) -> Check:
    """The gait stays physically possible over the whole step, not only at its ends: every joint
    within its anatomical range (``ranges``, :func:`~exo_envs.model.joint_ranges.range_checks`),
    and no point of the swing sole (``checks``' :data:`SOLE_CHECKS`) more than
    :data:`SOLE_TOLERANCE` under the ground for 0 < t < T. Its value is the violation's size, the
    degrees outside a range plus the millimetres under the ground (0: possible)."""
    why = outside_ranges(ranges)
    size = max(0.0, -min(c.margin for c in ranges.values()))
    lowest = min(checks[k].value for k in SOLE_CHECKS if k in checks)
    if lowest < -SOLE_TOLERANCE:
        size += 1e3 * (-lowest - SOLE_TOLERANCE)
        why.append(f"the swing sole {1e3 * -lowest:.2f} mm under the ground")
    return Check(
        "physically_possible",
        not why,
        size,
        "deg + mm",
        "every joint within its range and the swing sole at most 0.5 mm under the ground over the step"
        + (f"; violated: {', '.join(why)}" if why else ""),
    )


def _named(checks: list[Check], ranges: dict) -> dict[str, Check]:
    """The checks by name, :func:`physically_possible` last."""
    named = {c.name: c for c in checks}
    return named | {"physically_possible": physically_possible(named, ranges)}


def gait_checks(model: BipedModel, motion) -> dict[str, Check]:
    """The a-posteriori checks of section 3.3 / 5.1 on a solved motion (a
    :class:`exo_envs.gait.BallisticMotion`: its x, xdot and reaction over the step), and (not the paper's)
    every joint within its anatomical range (:mod:`exo_envs.model.joint_ranges`)."""
    theta = joint_variables(motion.x)
    interior = slice(1, -1)
    swing_ankle = joint_positions(model, motion.x)["ankle_2"]
    sole = swing_ankle[interior, 1] - model.foot.ankle_height
    trunk = np.rad2deg(motion.x[:, 4] - motion.x[0, 4])
    trunk_rate = motion.xdot[:, 4]
    reversals = int(np.sum(np.diff(np.sign(trunk_rate[np.abs(trunk_rate) > 1e-9])) != 0))
    stance_knee = np.rad2deg(theta[:, 0])
    swing_knee = np.rad2deg(theta[:, 3])
    # an off-nominal start (the expert's replanning) may begin a knee slightly hyperextended
    swing_floor = min(0.0, swing_knee[0], swing_knee[-1]) - 1e-6
    stance_floor = min(0.0, stance_knee[0]) - 1e-6
    ranges = range_checks(biped_anatomical_angles(motion.x))
    checks = [
        Check(
            "reaction_upward",
            motion.reaction[:, 1].min() > 0,
            motion.reaction[:, 1].min(),
            "N",
            "vertical ground reaction r1y > 0 over the step (min shown)",
        ),
        Check(
            "swing_sole_above_ground",
            sole.min() >= -1e-9,
            sole.min(),
            "m",
            "swing sole (ankle height - l_y) >= 0 for 0 < t < T (min shown)",
        ),
        Check(
            "swing_knee_bends_forward",
            swing_knee.min() >= swing_floor and swing_knee.max() > 5,
            swing_knee.max(),
            "deg",
            "swing knee flexion theta4 >= 0 and peaks above 5 deg (peak shown)",
        ),
        Check(
            "stance_leg_nearly_straight",
            stance_knee.min() >= stance_floor and stance_knee.max() < 15,
            stance_knee.max(),
            "deg",
            "stance knee flexion theta1 in [0, 15] deg, no hyperextension (max shown)",
        ),
        Check(
            "trunk_one_small_oscillation",
            np.abs(trunk).max() < 10 and reversals <= 2,
            np.abs(trunk).max(),
            "deg",
            "trunk within 10 deg of its start with at most two reversals (amplitude shown)",
        ),
        joint_range_check(ranges),
    ]
    return _named(checks, ranges)


def assist_checks(tree, motion) -> dict[str, Check]:
    """Aoustin 2015's gait (an :class:`exo_envs.model.assist.AssistTree` and an
    :class:`exo_envs.gait.assist.AssistMotion`): the a-posteriori checks of section 3.1 and
    the claims of section 5.1: positive vertical reaction; the swing sole (heel, under the
    ankle, toe) over the ground for 0 < t < T; the ZMP inside the stance sole (Fig. 9); the
    stance knee theta_2 within 0.5 deg; the loops closed along the step; and, not the
    paper's, every human and device joint within its anatomical range over the step
    (:mod:`exo_envs.model.joint_ranges`) and the gait physically possible (:func:`physically_possible`)."""
    inner = slice(1, -1)
    sole = tree.point(motion.x[inner], "swing_sole")[:, 1]
    edges = np.stack([tree.point(motion.x[inner], f"swing_{k}")[:, 1] for k in ("heel", "toe")])
    foot = tree.params.foot
    knee = np.rad2deg(np.abs(motion.joint_angles()[:, 1]).max())
    zmp_margin = min(motion.zmp.min() + foot.heel, foot.toe - motion.zmp.max())
    loops = float(np.abs(tree.loop_residuals(motion.x)).max())
    ranges = range_checks(assist_anatomical_angles(motion.x))
    checks = [
        Check(
            "vertical_reaction_positive",
            bool(motion.reaction[:, 1].min() > 0),
            float(motion.reaction[:, 1].min()),
            "N",
            "min r_1y over the step",
        ),
        Check(
            "swing_sole_over_ground",
            bool(sole.min() >= -1e-6),
            float(sole.min()),
            "m",
            "lowest swing sole point under the ankle (the paper's leg tip) for 0 < t < T",
        ),
        Check(
            "swing_foot_edges_over_ground",
            bool(edges.min() >= -1e-6),
            float(edges.min()),
            "m",
            "lowest heel or toe of the swing foot for 0 < t < T (not the paper's check)",
        ),
        Check(
            "zmp_inside_sole",
            bool(zmp_margin > 0),
            float(zmp_margin),
            "m",
            "ZMP's least distance inside the stance sole (Fig. 9)",
        ),
        Check(
            "stance_knee_within_half_degree",
            bool(knee < 0.5),
            float(knee),
            "deg",
            "largest |theta_2| of the stance knee (section 5.1)",
        ),
        Check("loops_closed", bool(loops < 1e-9), loops, "m or rad", "largest loop residual (20)-(21) along the step"),
        joint_range_check(ranges),
    ]
    return _named(checks, ranges)
