"""The envs under RL Zoo (rl_zoo3): its train and enjoy scripts run on our hyper-parameter file,
whose entries stay equal to train.ppo's presets (`scratch`, and BrakeWalk-v0's own)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from exo_envs import BRAKE_WALK
from train.common import ENV_ID

CONFIGS = Path(__file__).parents[2] / "train" / "configs"


def _python_dict(text: str) -> dict:
    """RL Zoo's "dict(a=1, b=[2])" strings, read without eval."""
    call = ast.parse(text, mode="eval").body
    return {kw.arg: ast.literal_eval(kw.value) for kw in call.keywords}


@pytest.mark.parametrize("env_id, preset", [(ENV_ID, "scratch"), (BRAKE_WALK, BRAKE_WALK)])
def test_zoo_file_equals_the_preset(env_id, preset):
    zoo = yaml.safe_load((CONFIGS / "rl_zoo.yml").read_text())[env_id]
    preset = yaml.safe_load((CONFIGS / "ppo.yaml").read_text())[preset]
    assert _python_dict(zoo.pop("policy_kwargs")) == preset["policy_kwargs"]
    norm = dict(preset["normalize"])
    assert norm.pop("gamma") == zoo["gamma"]  # RL Zoo copies gamma into the normalisation
    assert _python_dict(zoo.pop("normalize")) == norm
    zoo.pop("n_timesteps")
    for key, value in zoo.items():
        assert preset[key] == value, key


def test_rl_zoo_trains_and_enjoys(tmp_path):
    """One PPO iteration (32 envs x 64 steps) by rl_zoo3.train, then its replay by rl_zoo3.enjoy."""
    common = [
        "--algo",
        "ppo",
        "--env",
        ENV_ID,
        "--gym-packages",
        "exo_envs",
        "-f",
        str(tmp_path / "logs"),
        "--device",
        "cpu",
    ]
    train = subprocess.run(
        [
            sys.executable,
            "-m",
            "rl_zoo3.train",
            *common,
            "-conf",
            str(CONFIGS / "rl_zoo.yml"),
            "-n",
            "2048",
            "--seed",
            "0",
            "--eval-freq",
            "-1",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert train.returncode == 0, train.stderr[-2000:]
    run = tmp_path / "logs" / "ppo" / f"{ENV_ID.replace('/', '-')}_1"
    assert (run / f"{ENV_ID.replace('/', '-')}.zip").exists()
    enjoy = subprocess.run(
        [sys.executable, "-m", "rl_zoo3.enjoy", *common, "--exp-id", "1", "--no-render", "--deterministic", "-n", "40"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert enjoy.returncode == 0, enjoy.stderr[-2000:]
    assert "Mean episode length" in enjoy.stdout
