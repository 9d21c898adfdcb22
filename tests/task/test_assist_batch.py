"""The compiled gait step of AssistWalk-v0 (exo_envs.task.assist_batch) against the reference
path (AssistStep, its numpy double support, and the engine's single support), and the
compiled double support and single-support checks against their plain twins."""

import gymnasium as gym
import numpy as np
import pytest

from baselines.assist.solver import solve_assist
from exo_envs import ASSIST_WALK as ID
from exo_envs.model.assist.compiled import double_support_into, sign_margins_into, works_into
from exo_envs.model.assist.double_support import IM, IP, N_UNKNOWNS

CASES = {
    "knees-human": dict(assisted_joints="knees", criterion="human"),
    "full-total": dict(assisted_joints="full", criterion="total", reset_noise_scale=0.02),
    "none-flexed": dict(assisted_joints="none", branch="flexed"),
}


def solver_action(env):
    step = env.gait_step
    sol = solve_assist(step.assisted_joints, step.criterion, step.params, step.step_length, step.step_period,
                       branch=step.branch)  # fmt: skip
    return step.action_from_impulses(sol.u[IM], sol.u[IP])


@pytest.mark.parametrize("kwargs", CASES.values(), ids=CASES.keys())
def test_compiled_step_equals_the_reference_path(kwargs):
    """Two steps from the same state (or to the episode's end): state, energies, reward, event,
    checks, penalties and impulses agree to round-off (the solver's action, a little noise)."""
    compiled, reference = gym.make(ID, **kwargs).unwrapped, gym.make(ID, **kwargs).unwrapped
    compiled.reset(seed=3)
    reference.reset(seed=3)
    base, rng = solver_action(compiled), np.random.default_rng(0)
    for _ in range(2):
        a = np.clip(base + rng.normal(0, 2e-4, base.shape), -1, 1)
        _, r, term, _, info = compiled.step(a)
        r_ref, term_ref, ref = reference._reference_step(a)
        reference.k += 1
        assert (info["event"], term, info["admissible"]) == (ref["event"], term_ref, ref["admissible"])
        for key in ("W_b", "W_ad", "W", "step_length"):
            assert info[key] == pytest.approx(ref[key], rel=1e-8, abs=1e-9), key
        assert r == pytest.approx(r_ref, rel=1e-8, abs=1e-6)
        for group in ("checks", "penalties"):
            assert info[group].keys() == ref[group].keys()
            for key, value in ref[group].items():
                assert info[group][key] == pytest.approx(value, rel=1e-7, abs=1e-7), (group, key)
        for key in ("impulses_minus", "impulses_plus"):
            np.testing.assert_array_equal(info[key], ref[key])
        np.testing.assert_allclose(compiled.x, reference.x, rtol=0, atol=1e-9)
        np.testing.assert_allclose(compiled.xdot, reference.xdot, rtol=1e-9, atol=1e-8)
        if term:
            break


def test_compiled_double_support_equals_the_numpy_one():
    """Eqs. (9)-(14), the works (17)-(18) and the sign constraints, at a noisy pre-impact
    state with random impulses on every joint."""
    env = gym.make(ID, reset_noise_scale=0.05).unwrapped
    env.reset(seed=1)
    step, (x, xdot) = env.gait_step, env.pre_impact_state
    I_minus, I_plus = np.random.default_rng(2).normal(0, 10, (2, 12))
    problem, u_ref = step.double_support(x, xdot, I_minus, I_plus)
    arrays = env.engine.compiled.arrays
    u, xa = np.zeros(N_UNKNOWNS), np.zeros(15)
    assert double_support_into(x, xdot, I_minus, I_plus, *arrays.kernel_args, u, xa)
    np.testing.assert_allclose(u, u_ref, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(xa, problem.xdot_after, rtol=1e-10, atol=1e-10)
    works, margins = np.zeros(2), np.zeros(5)
    works_into(u, xdot, xa, works)
    np.testing.assert_allclose(works, problem.works(u_ref), rtol=1e-10)
    sign_margins_into(x, u, arrays.Us, arrays.Vs, arrays.Uw, arrays.Vw, margins)
    np.testing.assert_allclose(margins, problem.constraints(u_ref), rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize("noise", [0.0, 2.0])
def test_single_support_checks_equal_the_plain_ones(noise):
    """The kernel's multipliers at every node against the numpy KKT solve of the same states,
    its sole, ZMP and step length against the tree's; a start with violent rates falls or
    blows up, and what it recorded still agrees."""
    env = gym.make(ID).unwrapped
    step, engine = env.gait_step, env.engine
    x, xdot = step.motion.x[0], step.motion.initial_velocity
    xdot = step.onto_constraints(x, xdot * (1 + noise * np.random.default_rng(0).standard_normal(15)))
    ss = engine.single_support(x, xdot)
    assert (ss.event == "touchdown") == (noise == 0.0)
    X, Xd, lam = ss.trace["x"], ss.trace["xdot"], ss.trace["reaction"]
    ok = np.isfinite(lam).all(1)
    _, lam_ref = engine.dynamics.solve(X[ok], Xd[ok])
    np.testing.assert_allclose(lam[ok], lam_ref, rtol=1e-9, atol=1e-9)
    assert ss.min_vertical_reaction == pytest.approx(lam_ref[:, 1].min(), rel=1e-9) or not ok.all()
    sole = step.tree.point(X[1:-1], "swing_sole")[:, 1]
    assert ss.scuff_depth == pytest.approx(max(0.0, -sole.min()), abs=1e-12)
    end = ss.x
    length = step.tree.point(end, "swing_sole")[0] - step.tree.point(end, "stance_sole")[0]
    assert ss.step_length == pytest.approx(length, abs=1e-12)
    if noise == 0.0:  # the periodic step: the BVP's own grid, back at x(T)
        np.testing.assert_allclose(X, step.motion.x, atol=1e-9)
