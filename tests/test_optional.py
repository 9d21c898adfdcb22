"""A core install: without PyBullet, torch, SB3 and the log libraries, the exact-engine envs
make, reset and step and the solver solves; each missing extra is named when it is needed."""

import subprocess
import sys
import textwrap

BLOCKED = (
    "pybullet",
    "pybullet_data",
    "pybullet_utils",
    "torch",
    "stable_baselines3",
    "tensorboard",
    "mcap",
    "foxglove",
)

CORE_SESSION = textwrap.dedent(
    f"""
    import sys

    class Absent:  # as if these were not installed
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in {BLOCKED!r}:
                raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
            return None

    sys.meta_path.insert(0, Absent())
    import gymnasium as gym
    import numpy as np
    import exo_envs
    from baselines.ballistic import solve_gait

    for env_id in (exo_envs.IMPULSIVE_WALK, exo_envs.ASSIST_WALK):
        env = gym.make(env_id)
        env.reset(seed=0)
        obs, reward, *_ = env.step(np.zeros(env.action_space.shape))
        assert np.isfinite(reward), env_id
    gait = solve_gait(0.5, 0.5, device="passive")
    assert gait.converged and abs(gait.W - 302.06) < 0.01, gait.W

    def refusal(make):
        try:
            make()
        except ImportError as exc:
            return str(exc)
        raise AssertionError("no ImportError")

    assert "exo-gym[pybullet]" in refusal(lambda: gym.make(exo_envs.IMPULSIVE_WALK, engine="pybullet"))
    assert "exo-gym[pybullet]" in refusal(lambda: gym.make(exo_envs.EXO_WALK_3D))
    assert "exo-gym[train]" in refusal(lambda: __import__("train.ppo"))
    from exo_envs.wrappers import McapRecorder
    assert "exo-gym[logs]" in refusal(lambda: McapRecorder(gym.make(exo_envs.IMPULSIVE_WALK), "x.mcap"))
    for name in {BLOCKED!r}:
        assert name not in sys.modules, name
    print("core ok")
    """
)


def test_a_core_install_runs_the_exact_envs_and_the_solver_and_names_missing_extras(tmp_path):
    done = subprocess.run(
        [sys.executable, "-c", CORE_SESSION],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
        env={"PYTHONPATH": str(__import__("pathlib").Path(__file__).resolve().parents[1]), "PATH": "/usr/bin:/bin"},
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert "core ok" in done.stdout


def test_python_m_exo_envs_lists_the_envs_and_the_extras():
    done = subprocess.run([sys.executable, "-m", "exo_envs"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    from exo_envs import ENV_IDS

    for env_id in ENV_IDS:
        assert env_id in done.stdout
    assert "pybullet installed" in done.stdout and "train installed" in done.stdout
