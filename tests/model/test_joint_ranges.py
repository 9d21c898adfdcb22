"""Anatomical joint ranges (exo_envs.model.joint_ranges): the flexion angles' signs against the
geometry they name, the periodic gaits of Aoustin & Formalskii 2017 inside the ranges, and Aoustin 2015's branches
checked over the whole step."""

import numpy as np
import pytest

from exo_envs.gait import periodic_gait
from exo_envs.gait.assist import periodic_assist_step
from exo_envs.gait.checks import assist_checks
from exo_envs.model.assist import AssistParameters, AssistTree
from exo_envs.model.geometry import joint_positions
from exo_envs.model.joint_ranges import (
    ANATOMICAL_RANGES,
    assist_anatomical_angles,
    biped_anatomical_angles,
    range_checks,
)
from exo_envs.model.parameters import build_model

RNG = np.random.default_rng(5)


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def test_passive_paper_s_flexion_signs_are_the_geometry_s():
    """A knee flexes when it lies ahead of its hip-ankle line (walking to +x), a hip when the
    thigh swings ahead of the trunk's downward line, on random configurations."""
    model = build_model("passive")
    x = np.zeros((200, 7))
    x[:, :5] = RNG.uniform(-0.8, 0.8, (200, 5))
    p, a = joint_positions(model, x), biped_anatomical_angles(x)
    for side, ankle, knee in (("stance", "ankle_1", "knee_1"), ("swing", "ankle_2", "knee_2")):
        ahead = _cross(p["hip"] - p[ankle], p[knee] - p[ankle]) < 0
        np.testing.assert_array_equal(a[f"{side} knee"] > 0, ahead)
        forward = _cross(p["hip"] - p["head"], p[knee] - p["hip"]) > 0
        np.testing.assert_array_equal(a[f"{side} hip"] > 0, forward)


def test_assist_paper_s_flexion_signs_are_the_geometry_s():
    """Aoustin 2015's knees and hips as Aoustin & Formalskii 2017's; an ankle dorsiflexes when the shin and the
    foot's heel-to-toe line make less than a right angle."""
    tree = AssistTree.from_parameters(AssistParameters())
    x = np.zeros((200, 15))
    x[:, :13] = RNG.uniform(-0.8, 0.8, (200, 13))
    a = assist_anatomical_angles(x)
    pt = {n: tree.point(x, n) for n in tree.landmarks}
    for side in ("stance", "swing"):
        hip, knee, ankle = pt["hip"], pt[f"{side}_knee"], pt[f"{side}_ankle"]
        np.testing.assert_array_equal(a[f"{side} knee"] > 0, _cross(hip - ankle, knee - ankle) < 0)
        np.testing.assert_array_equal(a[f"{side} hip"] > 0, _cross(hip - pt["head"], knee - hip) > 0)
        foot, shin = pt[f"{side}_toe"] - pt[f"{side}_heel"], knee - ankle
        np.testing.assert_array_equal(a[f"{side} ankle"] > 0, np.sum(foot * shin, -1) > 0)


@pytest.mark.parametrize("device", ["passive", "none"])
def test_passive_paper_s_periodic_gait_is_inside_the_anatomical_ranges(device):
    motion = periodic_gait(build_model(device), 0.5, 0.5)
    checks = range_checks(biped_anatomical_angles(motion.x))
    assert all(c.ok for c in checks.values()), [c for c in checks.values() if not c.ok]
    assert motion.checks["joints_within_anatomical_ranges"].ok
    assert checks["swing knee"].largest > 60  # the swing knee flexes, forwards
    assert checks["stance knee"].least >= ANATOMICAL_RANGES["knee"][0]


def test_assist_paper_s_straight_branch_knees_stay_in_range_but_its_swing_ankle_does_not():
    """The knees flex only forwards; the swing ankle dorsiflexes 24.8 deg, beyond AAOS's 20:
    reported, not hidden."""
    motion = periodic_assist_step(branch="straight")
    checks = range_checks(assist_anatomical_angles(motion.x))
    assert all(checks[k].ok for k in ("stance knee", "swing knee", "stance hip", "swing hip"))
    assert checks["swing ankle"].largest == pytest.approx(24.8, abs=0.1) and not checks["swing ankle"].ok
    report = assist_checks(AssistTree.from_parameters(AssistParameters()), motion)["joints_within_anatomical_ranges"]
    assert not report.ok and "swing ankle" in report.description


def test_the_multi_start_finds_three_roots_and_only_two_bend_the_knee_forwards():
    """At L = 0.45 m, T = 0.5 s the BVP has (at least) three roots: the straight and flexed
    branches and one whose swing knee bends backwards by about 60 deg (the independent
    implementation's root nearest the paper's W^b); the range check rejects that one by its
    knee."""
    from exo_envs.gait.assist import AssistBVP

    roots = AssistBVP().roots(starts=0)
    assert [m.branch for m in roots] == ["hyperextended", "straight", "flexed"]
    backwards = range_checks(assist_anatomical_angles(roots[0].x))["swing knee"]
    assert backwards.least == pytest.approx(-59.5, abs=0.2) and not backwards.ok
    for m in roots[1:]:
        knees = range_checks(assist_anatomical_angles(m.x))
        assert knees["swing knee"].ok and knees["stance knee"].ok


def test_physically_possible_weighs_the_joints_outside_their_ranges_and_the_sole_under_the_ground():
    """Neither paper's nominal gait is physically possible over the whole step: Aoustin &
    Formalskii 2017's swing sole passes 1.34 mm under the ground in the last 17 ms before
    touchdown (the tolerance is 0.5 mm), every joint in range; Aoustin 2015's roots break the
    ankle ranges, and the straight branch's heel passes 21 mm under the ground."""
    from exo_envs.gait.checks import SOLE_TOLERANCE, Check, physically_possible

    passive = periodic_gait(build_model("passive"), 0.5, 0.5).checks["physically_possible"]
    assert not passive.ok and passive.value == pytest.approx(1.338 - 0.5, abs=2e-3)
    assert "1.34 mm under" in passive.description and "range" not in passive.description.split("violated")[1]
    straight = assist_checks(AssistTree.from_parameters(AssistParameters()), periodic_assist_step(branch="straight"))
    assert not straight["physically_possible"].ok
    assert (
        "swing ankle" in straight["physically_possible"].description
        and "21.22 mm" in straight["physically_possible"].description
    )
    inside = range_checks({"stance knee": np.zeros(3)})
    for lowest, ok in ((-0.9 * SOLE_TOLERANCE, True), (-1.1 * SOLE_TOLERANCE, False)):
        sole = {"swing_sole_above_ground": Check("swing_sole_above_ground", lowest >= 0, lowest, "m", "")}
        assert physically_possible(sole, inside).ok is ok
    bent_back = range_checks({"swing knee": np.deg2rad([0.0, -8.0])})  # 3 deg past the knee's 5
    check = physically_possible({"swing_sole_above_ground": Check("s", True, 0.01, "m", "")}, bent_back)
    assert not check.ok and check.value == pytest.approx(3.0)
