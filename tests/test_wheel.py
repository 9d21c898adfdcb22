"""The wheel works outside the checkout: built, unpacked into a folder of its own, and run
from elsewhere, it makes, resets and steps the three envs, solves, and its CLIs answer."""

import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
UNSHIPPED = (".git", ".venv*", "build", "site", "results", "*.egg-info", "__pycache__", ".*_cache", ".hypothesis")

SESSION = """
import sys, pathlib
import numpy as np, gymnasium as gym
import exo_envs
assert pathlib.Path(exo_envs.__file__).is_relative_to(pathlib.Path(sys.argv[1])), exo_envs.__file__
CASES = ((exo_envs.IMPULSIVE_WALK, {}), (exo_envs.ASSIST_WALK, {}), (exo_envs.EXO_WALK_3D, {"duration": 0.1}))
for env_id, kwargs in CASES:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    assert np.isfinite(env.step(np.zeros(env.action_space.shape))[1]), env_id
    env.close()
print("envs ok")
"""


def _run(args, cwd, target):
    env = {"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin", "HOME": str(cwd)}
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


def test_the_wheel_holds_the_packages_and_runs_outside_the_checkout(tmp_path):
    source = tmp_path / "source"  # a copy: setuptools writes build/ beside the sources
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(*UNSHIPPED))
    built = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(source), "--no-deps", "-q", "-w", str(tmp_path / "dist")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert built.returncode == 0, built.stderr
    (wheel,) = (tmp_path / "dist").glob("exo_gym-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert {n.split("/")[0] for n in names} == {
        "exo_envs",
        "baselines",
        "train",
        wheel.name.split("-py3")[0] + ".dist-info",
    }
    for data in ("exo_envs/py.typed", "train/configs/ppo.yaml"):
        assert data in names
    target, elsewhere = tmp_path / "site", tmp_path / "elsewhere"
    elsewhere.mkdir()
    installed = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert installed.returncode == 0, installed.stderr
    done = _run(["-c", SESSION, str(target)], elsewhere, target)
    assert done.returncode == 0 and "envs ok" in done.stdout, done.stderr[-3000:]
    solve = _run(["-m", "baselines.ballistic", "solve", "--device", "passive", "--json"], elsewhere, target)
    assert solve.returncode == 0, solve.stderr[-2000:]
    assert abs(json.loads(solve.stdout)["W"] - 302.06) < 0.01
    assert _run(["-m", "train.ppo", "--help"], elsewhere, target).returncode == 0
    assert list(elsewhere.iterdir()) == []  # nothing written where it ran
