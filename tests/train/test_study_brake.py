"""train.study_brake: the episode's measures and the report's table, on the expert."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from baselines.brake_expert import BrakeExpert
from exo_envs import BRAKE_WALK
from train.study_brake import episode, report, run_means


def test_the_experts_walk_is_measured_and_reported(tmp_path):
    env = gym.make(BRAKE_WALK, brakes="learned", max_gait_steps=3)
    e = episode(BrakeExpert(env), env, 0)
    assert e["walked_s"] == pytest.approx(1.5) and not e["fell"]
    assert e["steps"] >= 2 and e["step_length"] == pytest.approx(0.5, abs=0.05)
    assert e["J_per_m"] == pytest.approx(e["J_per_step"] / 0.5, rel=0.5) and 0.7 < e["speed"] < 1.0
    # the expert's learned brakes are the paper's rule: the stance knee locked, the swing knee free
    share = e["locks"] / np.maximum(e["counts"], 1)[:, None]
    assert np.all(share[e["counts"] > 0, 0] == 1.0) and np.all(share[e["counts"] > 0, 1] == 0.0)
    runs = [{"seed": s, "episodes": {"nominal": [e], "reset noise 0.01": [e]}} for s in range(3)]
    lines = report({("residual", "learned"): runs}, {}, 302.1, 0.5, tmp_path)
    row = next(line for line in lines if "PPO residual | nominal" in line)
    assert "| 3 |" in row and f"{run_means([e])['J_per_m']:.0f} [" in row  # IQM [interval] of equal seeds
    assert (tmp_path / "brake_study.csv").read_text().count("PPO residual") == 6
