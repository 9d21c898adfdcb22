"""The trained agents shipped in policies/: each loads as a run folder and walks the nominal
task on the exact engine, deterministically, as its model card says."""

from pathlib import Path

import pytest

POLICIES = sorted(p for p in (Path(__file__).resolve().parents[2] / "policies").glob("*") if p.is_dir())


@pytest.mark.parametrize("folder", POLICIES, ids=[p.name for p in POLICIES])
def test_a_shipped_agent_walks_the_nominal_task(folder):
    import gymnasium as gym
    import yaml

    from train.manifest import model_digest, read_manifest
    from train.metrics import run_episodes, summary
    from train.policies import RunPolicy

    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "run.json", "learning_curve.csv", "README.md"):
        assert (folder / name).is_file(), name
    assert read_manifest(folder).model_digest == model_digest(folder)  # the manifest names this model
    card = yaml.safe_load((folder / "config.yaml").read_text())["model_card"]
    policy = RunPolicy(folder)
    env = policy.wrap(gym.make(policy.config["env_id"], **policy.task_kwargs))
    s = summary(run_episodes(env, policy, 2, seed=0, label=folder.name, verbose=False))
    env.close()
    assert s["survived"] == 20
    # the card's W to 0.1 %: an evaluation differs across CPUs by about 1e-5 J (docs/training.md)
    assert s["W"] == pytest.approx(card["nominal_W_J"], rel=1e-3)


def test_policies_are_shipped():
    assert POLICIES, "policies/ holds no agent"
