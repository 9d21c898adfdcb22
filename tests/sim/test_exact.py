"""The exact engine: its touchdown against the BVP, its events, batching."""

import numpy as np
import pytest

from exo_envs.model.parameters import build_model
from exo_envs.sim import ExactEngine, single_supports
from tests.conftest import nominal_gait


def test_single_support_ends_at_the_bvp_end_state(gait):
    """From x(0), xdot^a the engine's touchdown is at T, at x(T) and xdot^b (1e-9), and its
    W_ss is the solver's (eq. 31; 1e-4: integrated as a state here, trapezoid there)."""
    engine = ExactEngine(gait.model, gait.step_period, 2 * gait.step_period)
    run = engine.single_support(gait.motion.x[0], gait.motion.initial_velocity)
    assert run.event == "touchdown"
    assert run.duration == pytest.approx(gait.step_period, abs=1e-9)
    assert np.abs(run.x - gait.motion.x[-1]).max() < 1e-9
    assert np.abs(run.xdot - gait.motion.final_velocity).max() < 1e-7
    assert run.W_ss == pytest.approx(gait.W_ss, rel=1e-4)
    assert run.step_length == pytest.approx(gait.step_length, abs=1e-9)
    assert run.min_vertical_reaction == pytest.approx(gait.motion.checks["reaction_upward"].value, rel=1e-3)
    # the sole's dip before touchdown, at 2.5 ms resolution against the solver's 0.25 ms
    assert run.scuff_depth == pytest.approx(-gait.motion.checks["swing_sole_above_ground"].value, abs=1e-4)
    t = run.trace["t"]
    assert np.all(np.diff(t) > 0) and t[-1] == run.duration


def test_batch_equals_single_runs(gait):
    engine = ExactEngine(gait.model, gait.step_period, 2 * gait.step_period)
    rng = np.random.default_rng(1)
    X = np.tile(gait.motion.x[0], (5, 1))
    XD = np.tile(gait.motion.initial_velocity, (5, 1))
    XD[:, :5] *= 1 + 0.01 * rng.standard_normal((5, 5))
    batch = engine.single_support_batch(X, XD)
    for e in range(5):
        one = engine.single_support(X[e], XD[e])
        assert one.event == batch[e].event and one.duration == batch[e].duration
        np.testing.assert_array_equal(one.x, batch[e].x)
        assert one.W_ss == batch[e].W_ss


def test_a_batch_of_different_models_equals_each_models_own_run(gait):
    """single_supports runs each row on its own engine's parameters (model randomisation):
    payloads of 34 and 46 kg in one batch give each engine's own single support, bit for
    bit, and differ from each other; engines on other grids are refused."""
    engines = [
        ExactEngine(build_model("passive", payload_mass=m), gait.step_period, 2 * gait.step_period) for m in (34, 46)
    ]
    X = np.tile(gait.motion.x[0], (4, 1))
    XD = np.tile(gait.motion.initial_velocity, (4, 1))
    rows = [engines[0], engines[1], engines[1], engines[0]]
    batch = single_supports(rows, X, XD)
    for e, run in zip(rows, batch):
        one = e.single_support(X[0], XD[0])
        np.testing.assert_array_equal(one.x, run.x)
        np.testing.assert_array_equal(one.xdot, run.xdot)
        assert one.W_ss == run.W_ss and one.duration == run.duration
    assert batch[0].W_ss != batch[1].W_ss
    other = ExactEngine(engines[0].model, 0.6, 1.2)
    with pytest.raises(ValueError, match="one integration grid"):
        single_supports([engines[0], other], X[:2], XD[:2])


def test_a_fall_is_an_event():
    """A strong backward push of the trunk: the engine reports a fall, finite states."""
    g = nominal_gait("passive")
    engine = ExactEngine(g.model, 0.5, 1.0)
    xd = g.motion.initial_velocity.copy()
    xd[4] -= 20.0
    run = engine.single_support(g.motion.x[0], xd)
    assert run.event in ("fall", "blowup") and run.reason
    assert np.all(np.isfinite(run.x)) and np.all(np.isfinite(run.xdot))
