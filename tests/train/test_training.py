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
