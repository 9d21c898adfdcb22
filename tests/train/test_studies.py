"""The studies on the study units: train.study (run groups, units a rerun reads back, the
table against the optimum, training as units), the assist study and the noise curve."""

from pathlib import Path


def test_study_tells_the_randomised_agent_from_the_nominal_one_and_compares_them(tmp_path):
    """The shipped robust agent (trained under domain randomisation) and the nominal one are
    two groups, and the study gives the probability that one improves on the other."""
    from train.study import main

    policies = Path(__file__).parents[2] / "policies"
    runs = [str(policies / f"impulsive-walk-passive-{name}") for name in ("nominal", "robust")]
    args = ["--runs", *runs, "--episodes", "1", "--conditions", "exact", "noise 0.03", "--baselines", "zero"]
    assert main([*args, "--out", str(tmp_path)]) == 0
    text = (tmp_path / "study.md").read_text()
    assert "| PPO from scratch | noise 0.03 |" in text and "| PPO from scratch, randomised | noise 0.03 |" in text
    assert "- P(PPO from scratch > PPO from scratch, randomised) in W, less is better: " in text


def test_study_labels_a_fine_tuned_run_by_its_init(tmp_path):
    """A run trained with ``train.ppo --init`` is "PPO fine-tuned", not "PPO from scratch"
    (this one under the robust preset's noise: "randomised")."""
    from train.study import main

    finetuned = Path(__file__).parents[2] / "policies" / "impulsive-walk-passive-finetuned"
    args = ["--runs", str(finetuned), "--episodes", "1", "--conditions", "exact", "--baselines", "zero"]
    assert main([*args, "--out", str(tmp_path)]) == 0
    text = (tmp_path / "study.md").read_text()
    assert "| PPO fine-tuned (--init), randomised | exact |" in text and "| PPO from scratch |" not in text


def test_study_rollouts_are_units_a_rerun_reads_back(tmp_path):
    """Each rollout of train.study is a unit stored in points.jsonl: a rerun into the same
    --out rolls out nothing again and writes the same table."""
    from train.study import main

    finetuned = Path(__file__).parents[2] / "policies" / "impulsive-walk-passive-finetuned"
    args = ["--runs", str(finetuned), "--episodes", "1", "--conditions", "exact", "L +5 %", "--baselines", "zero"]
    tables = []
    for _ in range(2):
        assert main([*args, "--out", str(tmp_path)]) == 0
        tables.append((tmp_path / "study.md").read_text().split("Wall time")[0])
        lines = (tmp_path / "points.jsonl").read_text().splitlines()
        assert len(lines) == 3  # the run under 2 conditions, zero on the exact task
    assert tables[0] == tables[1] and "| admissible | off the task (J) |" in tables[0]
    assert "![conditions passive](conditions_passive.png)" in (tmp_path / "study.md").read_text()
    assert (tmp_path / "conditions_passive.png").stat().st_size > 10_000


def test_a_study_unit_names_its_model_so_a_replaced_model_is_not_reused(run, tmp_path):
    """train.study stores each rollout under its unit's key: the same folder with another
    model.zip (a policy re-shipped under its name) is another unit, the same model the same."""
    import shutil

    from baselines.studies.units import unit_key
    from train.study_units import run_units_of

    folder = tmp_path / run.name
    shutil.copytree(run, folder)
    (before,) = run_units_of([folder], 1, {"exact": {}})
    assert before["model"] is not None and unit_key(before) == unit_key(run_units_of([folder], 1, {"exact": {}})[0])
    (folder / "model.zip").write_bytes((folder / "model.zip").read_bytes() + b"\0")
    assert unit_key(run_units_of([folder], 1, {"exact": {}})[0]) != unit_key(before)


def test_study_table_of_a_run_against_the_optimum(run, tmp_path):
    """train.study: a run, the expert and zero against the solver's optimum, on the exact
    engine and under reset noise (PyBullet conditions and the other baselines are the same
    code path)."""
    from train.study import main

    assert (
        main(
            [
                "--runs-residual",
                str(run),
                "--episodes",
                "1",
                "--conditions",
                "exact",
                "noise 0.01",
                "--baselines",
                "expert",
                "zero",
                "--select",
                "nominal",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    text = (tmp_path / "study.md").read_text()
    for row in (
        "| solver's optimum |",
        "| PPO residual | exact |",
        "| PPO residual, best checkpoint (nominal) | exact |",  # beside the final model
        "| expert | noise 0.01 |",
        "| zero | exact |",
        "- P(PPO residual > PPO residual, best checkpoint (nominal)) in steps survived: ",
        "- PPO residual: W over the expert's in the same condition, IQM ",
    ):
        assert row in text, row
    assert main(["--out", str(tmp_path)]) == 2  # no runs


def test_study_trains_its_runs_as_units_and_a_rerun_trains_none(tmp_path):
    """train.study --train: each (device, seed) training is a unit in points.jsonl; the rerun
    into the same --out finds it there and trains nothing."""
    from train.study import main

    argv = ["--train", "--seeds", "0", "--timesteps", "64", "--hyperparams", "n_envs=2", "n_steps=32",
            "batch_size=32", "n_epochs=1", "--episodes", "1", "--conditions", "exact", "--baselines", "zero",
            "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    runs = sorted((tmp_path / "runs").iterdir())
    assert len(runs) == 1 and (tmp_path / "points.jsonl").is_file()
    assert main(argv) == 0
    assert sorted((tmp_path / "runs").iterdir()) == runs
    assert f"Runs: {runs[0].name}." in (tmp_path / "study.md").read_text()


def test_assist_study_compares_a_run_with_the_expert_and_the_optimum(tmp_path):
    """train.study_assist: a tiny AssistWalk-v0 residual run (2-step episodes) beside the
    replanning expert and the solver's optimum of its assistance and criterion."""
    from train.ppo import main as ppo_main
    from train.study_assist import main as study_main

    args = ["--env", "exo_envs/AssistWalk-v0", "--env-kwargs", "max_steps=2", "criterion=total"]
    args += ["--hyperparams", "n_steps=16", "batch_size=16", "n_epochs=1", "vec_env=dummy", "n_envs=1"]
    assert ppo_main([*args, "--timesteps", "32", "--eval-freq", "32", "--out", str(tmp_path), "--no-progress"]) == 0
    (run,) = tmp_path.glob("AssistWalk-v0_*")
    assert study_main(["--runs", str(run), "--episodes", "1", "--out", str(tmp_path / "study")]) == 0
    table = (tmp_path / "study" / "study_assist.md").read_text()
    assert "### `knees` assisted, criterion (19)" in table
    assert "| solver's optimum | - |" in table and "| expert (replanning) | 1 |" in table
    assert "| PPO residual | 1 |" in table
    stored = (tmp_path / "study" / "points.jsonl").read_text().splitlines()
    assert len(stored) == 2  # the expert's and the run's rollouts, units a rerun reads back
    assert study_main(["--runs", str(run), "--episodes", "1", "--out", str(tmp_path / "study")]) == 0
    assert (tmp_path / "study" / "points.jsonl").read_text().splitlines() == stored


def test_noise_curve_of_a_shipped_agent_beside_the_expert(tmp_path):
    """train.noise_curve: steps survived against the reset noise, the experts' lines (with and
    without foot placement) and a shipped agent's, as a figure and a table."""
    from train.noise_curve import main as noise_main

    agent = Path(__file__).parents[2] / "policies" / "impulsive-walk-passive-imitation"
    args = ["--runs", str(agent), "--levels", "0", "0.03", "--episodes", "1", "--out", str(tmp_path)]
    assert noise_main(args) == 0
    text = (tmp_path / "noise_curve.md").read_text()
    assert "| expert (replanning) | 20.0 (" in text and "| impulsive-walk-passive-imitation | 20.0 (" in text
    assert "| expert with foot placement | 20.0 (" in text
    assert (tmp_path / "noise_curve.png").stat().st_size > 10_000
