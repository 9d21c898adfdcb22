"""Checkpoint selection on validation conditions, and the shipped run folder it writes."""

import csv

import pytest
import yaml

from train.policies import RunPolicy, checkpoint_statistics, domain_randomisation
from train.ppo import load_config, train
from train.select import VALIDATION, candidates, main, score


@pytest.fixture(scope="module")
def robust_run(tmp_path_factory):
    """A tiny run of the robust preset (domain randomisation on) with two checkpoints."""
    from pathlib import Path

    config = load_config(
        Path("train/configs/ppo.yaml"), "robust", {"n_envs": 4, "n_steps": 32, "batch_size": 64, "n_epochs": 1}
    )
    env_id = config.pop("env_id")
    out = tmp_path_factory.mktemp("robust")
    return train(
        env_id, {"max_steps": 3}, config, 384, seed=0, out=out, eval_freq=32, eval_episodes=1, progress_bar=False
    )


def test_candidates_are_the_checkpoints_and_the_final_model(robust_run):
    found = candidates(robust_run)
    assert [steps for steps, _ in found] == sorted(steps for steps, _ in found)
    assert found[-1][1] is None and sum(c is not None for _, c in found) >= 2
    for _, checkpoint in found[:-1]:
        assert checkpoint_statistics(checkpoint).is_file()


def test_evaluation_strips_the_training_randomisation(robust_run):
    policy = RunPolicy(robust_run)
    assert policy.config["env_kwargs"]["reset_noise_max"] == 0.03  # trained under it
    assert not domain_randomisation(policy.config["env_id"]) & set(policy.task_kwargs)  # a test condition sets its own


def test_selection_ships_the_best_candidate_as_a_loadable_run(robust_run, tmp_path):
    out = tmp_path / "policies" / "tiny"
    assert main(["--run", str(robust_run), "--out", str(out), "--episodes", "1"]) == 0
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "learning_curve.csv", "selection.md"):
        assert (out / name).is_file(), name
    with (out / "selection.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(candidates(robust_run))
    best = min(rows, key=lambda r: (-float(r["mean_survived"]), float(r["mean_cost_J"])))
    chosen = yaml.safe_load((out / "config.yaml").read_text())["selected_checkpoint"]
    assert chosen["env_steps"] == int(best["env_steps"]) and chosen["validation"] == list(VALIDATION)
    from train.evaluate import evaluate

    report = evaluate(tmp_path / "report", out, None, 1, {}, record=False, expert_episodes=0)
    assert "| ppo |" in report.read_text()


def test_selection_on_the_nominal_task(robust_run, tmp_path):
    out = tmp_path / "nominal"
    assert main(["--run", str(robust_run), "--out", str(out), "--episodes", "1", "--on", "nominal"]) == 0
    chosen = yaml.safe_load((out / "config.yaml").read_text())["selected_checkpoint"]
    assert chosen["validation"] == ["nominal"]
    assert "nominal: survived, W (J)" in (out / "selection.md").read_text()


def test_a_candidate_off_the_task_ranks_below_one_on_it():
    """The ranking's cost is W plus the reward's penalty and target terms: 280 J of W with 60 J
    of touchdown-height terms ranks below 300 J on the task."""
    off = score({"noise 0.02": {"survived": 20.0, "W": 280.0, "off_task": 60.0}})
    on = score({"noise 0.02": {"survived": 20.0, "W": 300.0, "off_task": 0.0}})
    assert off == (20.0, 340.0) and on == (20.0, 300.0)
    assert min([off, on], key=lambda s: (-s[0], s[1])) == on


def test_bad_run_folder_is_a_clear_error(tmp_path, capsys):
    assert main(["--run", str(tmp_path), "--out", str(tmp_path / "x")]) == 2
    assert "not a train.ppo run folder" in capsys.readouterr().err


def test_iqm_and_its_stratified_bootstrap_interval():
    import numpy as np

    from baselines.studies.aggregate import iqm_interval

    scores = np.arange(1.0, 9.0).reshape(4, 2)  # 4 runs x 2 conditions: the values 1..8
    iqm, lo, hi = iqm_interval(scores)
    assert iqm == 4.5  # the mean of the middle half, 3..6
    assert lo < iqm < hi and 1 <= lo and hi <= 8
    assert iqm_interval(np.full((5, 3), 0.7)) == (0.7, 0.7, 0.7)  # no spread, no interval
    assert iqm_interval(scores, seed=1) == iqm_interval(scores, seed=1)  # seeded: the same interval


def test_probability_of_improvement_counts_ties_as_halves_and_bootstraps_within_conditions():
    """P(X > Y) = mean over conditions of the pairs' wins, ties one half (Mann-Whitney)."""
    import numpy as np

    from baselines.studies.aggregate import probability_of_improvement

    assert probability_of_improvement([[1.0], [3.0]], [[2.0]])[0] == 0.5
    x = np.array([[3.0, 1.0], [3.0, 2.0]])  # condition 1: always better; condition 2: tie once, lose once
    y = np.array([[2.0, 2.0]])
    p, lo, hi = probability_of_improvement(x, y)
    assert p == (1.0 + (0.0 + 0.5) / 2) / 2 and 0.0 <= lo <= p <= hi <= 1.0
    never = -np.full((3, 2), np.inf)  # runs that walk no step tie with each other
    assert probability_of_improvement(never, never) == (0.5, 0.5, 0.5)
