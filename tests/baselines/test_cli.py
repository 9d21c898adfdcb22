import json
import subprocess
import sys

import pytest

CMD = [sys.executable, "-m", "baselines.ballistic"]


def run(*args):
    return subprocess.run(
        CMD + list(args), capture_output=True, text=True, timeout=900
    )  # a failing BVP search: 150 s alone


def test_solve_json():
    r = run("solve", "--device", "passive", "--step-length", "0.5", "--step-period", "0.5", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    for key in (
        "W_ss",
        "W_ds",
        "W",
        "converged",
        "admissible",
        "gait_checks",
        "double_support_checks",
        "friction_needed",
    ):
        assert key in out
    assert out["converged"] is True
    assert out["W"] == pytest.approx(out["W_ss"] + out["W_ds"])


@pytest.mark.parametrize(
    "args",
    [
        ("--step-length", "0"),
        ("--step-length", "2.5"),
        ("--step-period", "-0.1"),
        ("--device", "robot"),
        ("--inertia-reading", "joint"),
        ("--step-length", "nan"),
    ],
)
def test_bad_input_is_one_line_exit_2(args):
    r = run("solve", *args)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "error" in r.stderr
    assert "Traceback" not in r.stderr


def test_non_convergence_is_reported_not_raised():
    r = run("solve", "--step-period", "2.0", "--json")
    assert r.returncode == 1
    out = json.loads(r.stdout)
    assert out["converged"] is False and out["bvp_residual"] > 1e-9 and out["W"] is None
    assert "Traceback" not in r.stderr
