"""baselines.assist.readings: the readings study's continuation finds the roots the BVP's own
guesses find, each row's root is checked over the whole step, and the tornado chart is drawn."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.assist.readings import READINGS, continued_step, evaluate, tornado_figure
from exo_envs.gait.assist import periodic_assist_step

BY_NAME = {r.name: r for r in READINGS}


def test_the_continuation_finds_the_root_the_guesses_find():
    """At the value read it stays on the periodic step; at a device knee of 30 deg, where the
    BVP's own guesses converge too, it lands on the same root."""
    knee = BY_NAME["device knee flexion on a straight leg"]
    _, _, motion = continued_step(knee, knee.read, "straight")
    np.testing.assert_allclose(motion.initial_velocity, periodic_assist_step().initial_velocity, atol=1e-8)
    params, trunk, motion = continued_step(knee, 30.0, "straight")
    direct = periodic_assist_step(params, trunk_angle=trunk, branch="straight")
    np.testing.assert_allclose(motion.initial_velocity, direct.initial_velocity, atol=1e-8)


def test_a_row_gives_the_works_and_says_whether_its_root_is_physically_possible():
    row = evaluate(BY_NAME["seat mass"], 3.0, "straight")
    assert row["error"] == "" and row["possible"] is False and row["violation"] > 20  # the swing ankle's range
    assert 19.0 < row["W_b_none"] < 20.0 and row["W_b"] > 0 and row["W_ad"] > 0
    assert row["W_b"] + row["W_ad"] < row["W_b_none"]  # assisting the knees saves the human more than it costs


def test_the_tornado_chart_is_drawn_with_lost_roots_marked(tmp_path):
    base = {"reading": "as read", "value": np.nan, "W_b": 11.8, "W_ad": 5.8, "possible": False, "error": ""}
    rows = [base]
    for k, r in enumerate(READINGS):
        rows.append({**base, "reading": r.name, "value": r.low, "W_b": 11.0 - k / 10, "W_ad": 6.0})
        rows.append({**base, "reading": r.name, "value": r.high, "error": "the straight root is lost" if k else ""})
    path = tornado_figure(rows, tmp_path / "tornado.png")
    assert path.stat().st_size > 10_000
    with pytest.raises(KeyError):
        tornado_figure(rows[:-1], tmp_path / "missing.png")  # every reading needs both ends
