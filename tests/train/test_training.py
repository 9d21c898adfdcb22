"""Training smoke run, reload reproducibility and the evaluation report."""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from exo_envs import IMPULSIVE_WALK as ID
from train.common import parse_kv
from train.metrics import run_episodes
from train.policies import RunPolicy
from train.ppo import load_config, train
from train.report import write_report


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs")
    config = load_config(
        __import__("pathlib").Path("train/configs/ppo.yaml"),
        ID,
        {"n_steps": 64, "batch_size": 32, "n_epochs": 2, "vec_env": "dummy", "residual_base": "nominal"},
    )  # the linear base costs 20 s per env: tested apart
    return train(ID, {"max_steps": 5}, config, 256, seed=0, out=out, eval_freq=128, eval_episodes=1, progress_bar=False)


def test_smoke_training_writes_a_run(run):
    from train.manifest import model_digest, read_manifest

    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "run.json", "evaluations.npz", "learning_curve.csv"):
        assert (run / name).exists(), name
    manifest = read_manifest(run)
    assert (manifest.kind, manifest.env_id, manifest.parent) == ("ppo", ID, None)
    assert manifest.model_digest == model_digest(run) and manifest.steps > 0
    curve = np.atleast_2d(np.loadtxt(run / "learning_curve.csv", delimiter=",", skiprows=1))
    assert curve.shape[1] == 4 and np.all(np.isfinite(curve[:, 2:]))  # W is NaN if no step was walked


def test_reloaded_run_reproduces_its_evaluation(run):
    import gymnasium as gym

    results = []
    for _ in range(2):
        policy = RunPolicy(run)
        env = policy.wrap(gym.make(ID, **policy.config["env_kwargs"]))
        results.append(run_episodes(env, policy, 2, seed=5, label="ppo"))
        env.close()
    a = [s["W"] for s in results[0]["steps"]]
    b = [s["W"] for s in results[1]["steps"]]
    assert a == b and len(a) > 0


def test_report_and_plots(run, tmp_path):
    import gymnasium as gym

    from train.policies import make_policy

    policy = RunPolicy(run)
    env = policy.wrap(gym.make(ID, max_steps=2))
    results = {"ppo": run_episodes(env, policy, 1, 0, "ppo")}
    env.close()
    env = gym.make(ID, max_steps=2)
    results["zero"] = run_episodes(env, make_policy("zero", env), 1, 0, "zero")
    env.close()
    report = write_report(tmp_path, "device `passive`", results, run)
    text = report.read_text()
    assert "| ppo |" in text and "mean W per walked step" in text
    table = [line for line in text.splitlines() if line.startswith("|")]
    assert len({line.count("|") for line in table}) == 1, "the header, rule and rows differ in columns"
    for name in ("learning_curve.png", "energy_per_step.png", "joint_angles.png", "impulses.png"):
        img = np.asarray(Image.open(tmp_path / name).convert("L"), dtype=float)
        assert img.std() > 5, name  # not a blank canvas
    assert (tmp_path / "report.html").exists()


def test_init_starts_from_a_run_and_refuses_another_network(run):
    """train.ppo --init: the new model's policy is the run's, weight for weight, with the run's
    return statistics; a network of another shape is refused by name."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from train.common import make_vec
    from train.ppo import start_from

    trained = PPO.load(run / "model.zip", device="cpu")
    venv = VecNormalize(make_vec(ID, {"max_steps": 5}, 1, 0))
    fresh = PPO("MlpPolicy", venv, device="cpu", seed=1)
    start_from(fresh, venv, run)
    for key, value in trained.policy.state_dict().items():
        np.testing.assert_array_equal(fresh.policy.state_dict()[key].numpy(), value.numpy())
    assert venv.ret_rms.count == VecNormalize.load(str(run / "vecnormalize.pkl"), venv.venv).ret_rms.count
    other = PPO("MlpPolicy", venv, device="cpu", policy_kwargs={"net_arch": [8]})
    with pytest.raises(ValueError, match="does not match"):
        start_from(other, venv, run)
    venv.close()


def test_critic_warmup_trains_the_value_function_alone_then_both(run, tmp_path):
    """critic_warmup: a fine-tuning that ends within its warm-up leaves the actor (network,
    action head, log std) weight for weight as --init gave it and moves the critic; one that
    goes past it moves both. init_log_std replaces the run's exploration."""
    from stable_baselines3 import PPO

    start = PPO.load(run / "model.zip", device="cpu").policy.state_dict()
    small = {"n_steps": 64, "batch_size": 32, "n_epochs": 2, "vec_env": "dummy", "residual_base": "nominal"}
    for warmup, actor_moves in ((512, False), (128, True)):
        config = load_config(Path("train/configs/ppo.yaml"), ID, {**small, "critic_warmup": warmup})
        tuned = train(ID, {"max_steps": 5}, config, 256, 0, tmp_path / str(warmup), 128, 1, False, init=run)
        after = PPO.load(tuned / "model.zip", device="cpu").policy.state_dict()
        moved = {k for k in start if not np.array_equal(start[k].numpy(), after[k].numpy())}
        actor = {k for k in start if k.startswith(("mlp_extractor.policy_net", "action_net", "log_std"))}
        assert any(k.startswith(("mlp_extractor.value_net", "value_net")) for k in moved)
        assert bool(moved & actor) == actor_moves
    config = load_config(Path("train/configs/ppo.yaml"), ID, {**small, "critic_warmup": 512, "init_log_std": -5.0})
    tuned = train(ID, {"max_steps": 5}, config, 256, 0, tmp_path / "log_std", 128, 1, False, init=run)
    log_std = PPO.load(tuned / "model.zip", device="cpu").policy.log_std.detach().numpy()
    np.testing.assert_array_equal(log_std, -5.0)  # init_log_std, kept through the warm-up


@pytest.mark.filterwarnings("error:You have specified a mini-batch size:UserWarning")
def test_imitation_writes_a_run_that_the_evaluation_loads(tmp_path):
    """train.imitate (DAgger on the expert): two short iterations; the run folder loads as a
    policy, and its network fits the expert's action on a state it was trained on (the first
    episode's start, under the run's own randomisation)."""
    import gymnasium as gym

    from train.imitate import main as imitate_main

    args = ["--env-kwargs", "max_steps=2", "--iterations", "2", "--episodes", "1", "--teacher", "adaptive_expert"]
    assert imitate_main([*args, "--out", str(tmp_path)]) == 0
    (run,) = tmp_path.iterdir()
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "learning_curve.csv"):
        assert (run / name).is_file(), name
    from train.manifest import read_manifest

    assert read_manifest(run).kind == "dagger" and read_manifest(run).imitated
    policy = RunPolicy(run)
    assert policy.config["imitation"]["algorithm"] == "DAgger"
    assert policy.config["imitation"]["teacher"] == "adaptive_expert"
    env = gym.make(ID, **policy.config["env_kwargs"])
    obs, _ = env.reset(seed=0)
    from baselines.expert import FOOT_PLACEMENT, BallisticExpert

    expert = BallisticExpert(env, step_lengths=FOOT_PLACEMENT)
    assert np.abs(policy.predict(obs)[0] - expert.predict(obs)[0]).max() < 0.05
    assert imitate_main(["--preset", "exo_envs/ExoWalk3D-v0", "--out", str(tmp_path)]) == 2


def test_pybullet_s_offset_per_step_is_first_order_in_its_time_step():
    """train.offsets.engine_offsets: PyBullet's end of each single support off the exact
    engine's from the same start, along the expert's walk. At 0.5 ms the trunk ends about
    7 mrad behind, every step alike; at 0.25 ms about half as far."""
    from train.offsets import engine_offsets

    dq, dv = engine_offsets({"device": "passive"}, {"engine": "pybullet", "time_step": 5e-4}, steps=2)
    assert -8e-3 < dq[:, 4].mean() < -6e-3 and np.ptp(dq[:, 4]) < 1e-3
    assert -0.06 < dv[:, 4].mean() < -0.04
    half, _ = engine_offsets({"device": "passive"}, {"engine": "pybullet", "time_step": 2.5e-4}, steps=1)
    assert 0.35 < half[0, 4] / dq[0, 4] < 0.65


def test_ppo_trains_under_an_identified_engine_drift(tmp_path):
    """train.ppo --offset-engine: PyBullet's mean offset per step (the trunk about 7 mrad
    behind) becomes the run's step_offset, recorded in its config, and is dropped for the
    evaluation's task (domain_randomisation)."""
    from train.ppo import main

    args = ["--preset", "robust", "--env-kwargs", "max_steps=2", "--hyperparams", "n_envs=2", "n_steps=32"]
    args += ["batch_size=64", "n_epochs=1", "--timesteps", "64", "--eval-freq", "64", "--no-progress"]
    args += ["--out", str(tmp_path), "--offset-engine", "engine=pybullet", "time_step=5e-4", "--offset-spread", "0.25"]
    assert main(args) == 0
    (run,) = tmp_path.iterdir()
    policy = RunPolicy(run)
    kwargs = policy.config["env_kwargs"]
    assert len(kwargs["step_offset"]) == 10 and -8e-3 < kwargs["step_offset"][4] < -6e-3
    assert kwargs["step_offset_spread"] == 0.25
    assert "step_offset" not in policy.task_kwargs and "step_offset_spread" not in policy.task_kwargs
    assert main(["--env", "exo_envs/ExoWalk3D-v0", "--offset-engine", "engine=pybullet", "--out", str(tmp_path)]) == 2


def test_bad_hyperparameter_and_kv():
    from pathlib import Path

    with pytest.raises(ValueError, match="unknown hyper-parameter"):
        load_config(Path("train/configs/ppo.yaml"), ID, {"learning_rat": 1.0})
    with pytest.raises(ValueError, match="key=value"):
        parse_kv(["device"])
    assert parse_kv(["device=passive", "max_steps=3"]) == {"device": "passive", "max_steps": 3}
    assert parse_kv(["time_step=1e-4", "inertia_reading=text"]) == {"time_step": 1e-4, "inertia_reading": "text"}


def test_bad_env_kwarg_fails_before_training(tmp_path):
    from train.ppo import main

    assert main(["--env-kwargs", "time_step=fast", "--timesteps", "64", "--out", str(tmp_path), "--no-progress"]) == 2
    assert list(tmp_path.iterdir()) == []  # no run folder left behind


@pytest.mark.filterwarnings("error:The environment is already wrapped:UserWarning")
def test_smoke_training_from_scratch_on_the_native_vector_env(tmp_path):
    """The 'scratch' preset: velocity actions, native vector env (SB3 adapter), no base; SB3's
    double-Monitor warning stays silent."""
    from pathlib import Path

    config = load_config(
        Path("train/configs/ppo.yaml"), "scratch", {"n_envs": 4, "n_steps": 32, "batch_size": 64, "n_epochs": 1}
    )
    env_id = config.pop("env_id")
    run = train(
        env_id, {"max_steps": 4}, config, 256, seed=0, out=tmp_path, eval_freq=128, eval_episodes=1, progress_bar=False
    )
    for name in ("model.zip", "vecnormalize.pkl", "evaluations.npz", "learning_curve.csv"):
        assert (run / name).exists(), name
    import gymnasium as gym

    policy = RunPolicy(run)
    env = gym.make(env_id, **policy.config["env_kwargs"])
    assert env.unwrapped.config.action_mode == "velocity"
    assert len(run_episodes(env, policy, 1, seed=0, label="ppo")["steps"]) >= 1
    # the expert, compared in the report, acts on impulses in the same physics
    from train.evaluate import evaluate

    report = evaluate(tmp_path / "report", run, None, 1, {"max_steps": 2}, record=False, expert_episodes=1)
    assert "| expert |" in report.read_text()


def test_video_of_a_walk(tmp_path):
    """Frames along each single support (both engines record the trace), written as a GIF."""
    import gymnasium as gym
    from PIL import Image

    from train.media import frames_of_walk, write_video
    from train.policies import make_policy

    for engine in ("exact", "pybullet"):
        env = gym.make(ID, engine=engine, max_steps=1)
        frames = frames_of_walk(env, make_policy("zero", env), steps=1, fps=10)
        assert len(frames) >= 3 and frames[0].ndim == 3 and np.std(frames[-1]) > 0
        env.close()
    path = write_video(frames, tmp_path / "walk.gif", 10)
    assert Image.open(path).n_frames == len(frames)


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

    from baselines.units import unit_key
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


def test_evaluate_writes_a_video_per_policy_into_the_report(tmp_path):
    """``train.evaluate --video N``: one GIF per policy, real time at render_fps, shown by the report."""
    from PIL import Image

    from train.evaluate import main as evaluate_main

    assert (
        evaluate_main(
            [
                "--policy",
                "zero",
                "--episodes",
                "1",
                "--expert-episodes",
                "0",
                "--out",
                str(tmp_path),
                "--video",
                "2",
                "--env-kwargs",
                "max_steps=2",
            ]
        )
        == 0
    )
    gif = Image.open(tmp_path / "video_zero.gif")
    durations = []
    for k in range(gif.n_frames):
        gif.seek(k)
        durations.append(gif.info["duration"])
    assert gif.n_frames >= 3 and abs(sum(durations) - 1000 * gif.n_frames / 30) <= 10  # real time
    assert "video_zero.gif" in (tmp_path / "report.md").read_text()
    assert 'src="video_zero.gif"' in (tmp_path / "report.html").read_text()


def test_train_ppo_and_evaluate_work_unchanged_on_exo_walk_3d(tmp_path):
    """train.ppo and train.evaluate on Soliman et al.'s env, with its ppo.yaml entry and its expert."""
    from exo_envs import EXO_WALK_3D
    from train.evaluate import main as evaluate_main
    from train.ppo import main as ppo_main

    assert (
        ppo_main(
            [
                "--env",
                EXO_WALK_3D,
                "--env-kwargs",
                "duration=0.5",
                "--timesteps",
                "256",
                "--hyperparams",
                "n_steps=128",
                "batch_size=64",
                "--eval-freq",
                "256",
                "--out",
                str(tmp_path),
                "--no-progress",
            ]
        )
        == 0
    )
    (run,) = tmp_path.glob("ExoWalk3D-v0_*")
    assert (
        evaluate_main(
            ["--run", str(run), "--episodes", "1", "--expert-episodes", "1", "--out", str(tmp_path / "report")]
        )
        == 0
    )
    text = (tmp_path / "report" / "report.md").read_text()
    assert "# ExoWalk3D-v0 evaluation" in text and "| expert | " in text
    from train.study3d import main as study3d_main

    conditions = ["--conditions", "nominal", "pushes 2-10 N s"]
    assert study3d_main(["--runs", str(run), "--episodes", "1", *conditions, "--out", str(tmp_path / "study3d")]) == 0
    table = (tmp_path / "study3d" / "study3d.md").read_text()
    assert "| expert (balanced) | nominal | 1 | 1000 | 0% | 0.0 |" in table
    assert "| PPO residual | pushes 2-10 N s | 1 |" in table
    stored = (tmp_path / "study3d" / "points.jsonl").read_text()
    assert len(stored.splitlines()) == 4  # (expert, run) x 2 conditions, units a rerun reads back
    assert study3d_main(["--runs", str(run), "--episodes", "1", *conditions, "--out", str(tmp_path / "study3d")]) == 0
    assert (tmp_path / "study3d" / "points.jsonl").read_text() == stored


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
