"""The training layer's shared fixture: one smoke run of train.ppo per test session."""

from pathlib import Path

import pytest

from exo_envs import IMPULSIVE_WALK as ID
from train.ppo import load_config, train


@pytest.fixture(scope="session")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs")
    config = load_config(
        Path("train/configs/ppo.yaml"),
        ID,
        {"n_steps": 64, "batch_size": 32, "n_epochs": 2, "vec_env": "dummy", "residual_base": "nominal"},
    )  # the linear base costs 20 s per env: tested apart
    return train(ID, {"max_steps": 5}, config, 256, seed=0, out=out, eval_freq=128, eval_episodes=1, progress_bar=False)
