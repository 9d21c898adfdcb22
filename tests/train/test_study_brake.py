"""train.study_brake: the episode's measures and the report's table, on the expert."""

from __future__ import annotations

from pathlib import Path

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


def test_the_study_evaluates_runs_and_experts_as_units_a_rerun_reads_back(tmp_path, capsys):
    """main on a tiny residual run: its table row beside the experts', each evaluation a stored
    unit (the rerun evaluates nothing), and a run of another env refused in one line."""
    from train.ppo import load_config, train
    from train.study_brake import main

    config = load_config(
        Path("train/configs/ppo.yaml"), "brake-residual", {"n_envs": 2, "n_steps": 64, "batch_size": 64}
    )
    run = train(BRAKE_WALK, {"max_gait_steps": 2}, config, 128, seed=0, out=tmp_path / "runs", eval_freq=128,
                eval_episodes=1, progress_bar=False, preset="brake-residual")  # fmt: skip
    out = tmp_path / "study"
    assert main(["--runs", str(run), "--episodes", "1", "--out", str(out), "--conditions", "nominal"]) == 0
    printed = capsys.readouterr().out
    assert printed.count("evaluated") == 3  # the run and the experts with and without brakes
    assert "PPO residual | nominal" in (out / "brake_study.md").read_text()
    assert main(["--runs", str(run), "--episodes", "1", "--out", str(out), "--conditions", "nominal"]) == 0
    assert "evaluated" not in capsys.readouterr().out  # every unit read back
    other = Path(__file__).parents[2] / "policies" / "impulsive-walk-passive-nominal"
    assert main(["--runs", str(other), "--out", str(tmp_path / "x")]) == 2
    assert "not exo_envs/BrakeWalk-v0" in capsys.readouterr().err
