"""No PyBullet banner ("pybullet build time" on stderr at import, "argv[0]=" on stdout at each
connection) in any env's or CLI's output."""

from __future__ import annotations

import subprocess
import sys

BANNERS = ("pybullet build time", "argv[0]")

ENVS = """
import gymnasium as gym, exo_envs
for env_id, kwargs in ((exo_envs.IMPULSIVE_WALK, dict(engine="pybullet")),
                       (exo_envs.ASSIST_WALK, dict(engine="pybullet")), (exo_envs.EXO_WALK_3D, dict(duration=0.1))):
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.close()
print("made")
"""


def _output(args: list[str]) -> str:
    done = subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout + done.stderr


def test_envs_print_no_banner():
    out = _output(["-c", ENVS])
    assert "made" in out and not any(b in out for b in BANNERS), out


def test_the_3d_walk_cli_prints_no_banner(tmp_path):
    out = _output(["-m", "baselines.zmp", "walk", "--out", str(tmp_path), "--duration", "0.2"])
    assert "Soliman et al." in out and not any(b in out for b in BANNERS), out
