"""Aoustin 2015's double support and its optimal distributions: the affine set of (9)-(14),
momentum and Carnot's energy loss across the impact, the paper's numbers and claims."""

import numpy as np
import pytest

from baselines.assist.__main__ import main
from baselines.assist.solver import solve_assist
from exo_envs.gait.assist import BRANCHES
from exo_envs.model.assist import D
from exo_envs.model.assist.double_support import DISTRIBUTIONS, FC, FM, IM, IP, R2, RM, XM, XP


@pytest.fixture(scope="module")
def knees():
    return {c: solve_assist("knees", c) for c in ("human", "total")}


@pytest.mark.parametrize("distribution", ["none", "hips", "full"])
def test_affine_set_dimension_is_2_na_minus_6(distribution):
    sol = solve_assist(distribution, "total", scan_points=64)
    n_a = 6 + len(DISTRIBUTIONS[distribution])
    assert sol.free_dimension == 2 * n_a - 6
    assert sol.equation_residual < 1e-10
    assert sol.admissible


def test_impact_balances_momentum_and_dissipates_carnot_s_loss(knees):
    sol = knees["total"]
    pb, u = sol.problem, sol.u
    A = pb.A
    dv = u[XP] - u[XM]
    # (11): the generalised momentum jump is the loop and ground impulses only
    assert np.allclose(A @ dv, pb.Jl.T @ u[FC] + pb.Jr2.T @ u[R2], atol=1e-9)
    ke = pb.kinetic_energies(u)
    assert ke["-"] - ke["+"] == pytest.approx(0.5 * dv @ A @ dv, rel=1e-9)
    assert ke["-"] > ke["+"]
    # (9): sub-phase 1 from xdot^b, the stance foot and the loops at rest after it
    assert np.allclose(A @ (u[XM] - pb.xdot_before), D @ u[IM] + pb.Jl.T @ u[FM] + pb.Jr1.T @ u[RM], atol=1e-9)
    assert np.allclose(pb.Jr1 @ u[XM], 0, atol=1e-10) and np.allclose(pb.Jl @ u[XM], 0, atol=1e-10)
    # only the human joints and the knees carry impulses
    passive = [j for j in range(12) if j not in (0, 1, 2, 3, 4, 5, 7, 10)]
    assert np.allclose(u[IM][passive], 0, atol=1e-12) and np.allclose(u[IP][passive], 0, atol=1e-12)


@pytest.mark.parametrize("weight", [1.0, 1e-3])
def test_compiled_weighted_work_equals_the_plain_one_and_its_gradient_the_finite_differences(knees, weight):
    """AssistDoubleSupport.weighted_work (the optimiser's, compiled) against the plain
    W^b + weight W^ad of works(u) at random points of the solution set; its gradient along the
    set (N^T grad, what the optimiser uses) against central differences of the plain one (off
    the set the passive joints' zero impulses are kinks)."""
    pb = knees["total"].problem
    u0, N, _ = pb.affine_solutions()
    rng = np.random.default_rng(1)

    def plain(u):
        W_b, W_ad = pb.works(u)
        return W_b + weight * W_ad

    for scale in (0.0, 0.5, 3.0):
        u = u0 + N @ (scale * rng.standard_normal(N.shape[1]))
        W, gradient = pb.weighted_work(u, weight)
        assert W == pytest.approx(plain(u), rel=1e-13, abs=1e-12)
        h = 1e-6
        fd = [(plain(u + h * n) - plain(u - h * n)) / (2 * h) for n in N.T]
        np.testing.assert_allclose(N.T @ gradient, fd, atol=1e-6 * max(1.0, np.abs(fd).max()))


def test_knees_only_against_the_paper(knees):
    """Paper (section 5.2), knees only minimising (19): W^b = 25.1012 J, W^ad = 3.6554 J
    (W = 28.76 J). Ours on the straight branch under the readings of DESIGN.md: W about
    17.7 J, below the unassisted 19.39 J; its split along the flat valley of (19) is
    docs/results.md's (W^ad within 3.6-5.7 J by the optimiser's start)."""
    t = knees["total"]
    assert 8.0 < t.W_b < 16.0 and 3.0 < t.W_ad < 7.0
    assert 17.4 < t.W < 18.0


def test_the_flexed_branch_reproduces_its_reference_optimum():
    """The flexed branch (swing knee 73 deg), knees only minimising (19): W = 24.81 J,
    W^b 17.262 J (docs/results.md; another local minimum 1 mJ higher has W^b 16.998 J). W is
    pinned; W^b only to the valley, where another CPU's BLAS kernels move it (17.257 J on an
    AVX2 CPU; docs/training.md, what is reproducible)."""
    t = solve_assist("knees", "total", branch="flexed")
    assert t.W == pytest.approx(24.813, abs=1e-3)
    assert 16.99 < t.W_b < 17.27


def test_criterion_19_spends_less_device_energy_than_17(knees):
    """Section 5.2: minimising (19) W^ad comes out smaller than minimising (17); (17)
    in turn gives the human less to do."""
    assert knees["total"].W_ad <= knees["human"].W_ad + 1e-9
    assert knees["human"].W_b <= knees["total"].W_b + 1e-9


def test_an_assisted_optimum_is_never_worse_than_the_unassisted_one(knees):
    none = solve_assist("none", "total", scan_points=256)
    assert knees["total"].W <= none.W + 1e-9
    assert knees["human"].W_b < none.W_b


def test_cli_solve_json_and_bad_input(capsys):
    assert main(["solve", "--assist", "hips", "--criterion", "total", "--json"]) == 0
    assert '"W_b_J"' in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        main(["solve", "--assist", "elbows"])
    assert exc.value.code == 2
    assert main(["solve", "--step-length", "5"]) == 2


def test_cli_branches_writes_the_branches_and_every_root(tmp_path):
    """``branches`` (no random starts: the two branches' own guesses) writes its table, the
    stick figures and one CSV row per root with both criteria's works."""
    assert main(["branches", "--out", str(tmp_path), "--starts", "0"]) == 0
    text = (tmp_path / "branches.md").read_text()
    assert "## Every root found" in text and (tmp_path / "branches.png").stat().st_size > 0
    assert "No root is physically possible" in text  # each breaks the ankle ranges (tests/model/test_joint_ranges.py)
    header, *roots = (tmp_path / "roots.csv").read_text().splitlines()
    assert header.startswith("theta5_min_deg") and roots
    for row in roots:
        cells = row.split(",")
        assert cells[2] in (*BRANCHES, "hyperextended") and all(np.isfinite(float(w)) for w in cells[-4:])


def test_the_optimum_is_the_same_on_any_number_of_blas_threads():
    """The optimiser runs BLAS on one thread (baselines.ballistic.double_support.BLAS).
    Without that, SLSQP from the same start ends elsewhere on 2 threads (knees, (19): 17.755 J
    against 17.633 J on 1), and Ray's single-threaded workers would disagree with a serial run."""
    from threadpoolctl import threadpool_limits

    found = []
    for threads in (1, 2):
        with threadpool_limits(threads, user_api="blas"):
            found.append(solve_assist("knees", "total"))
    assert (found[0].W_b, found[0].W_ad) == (found[1].W_b, found[1].W_ad)
