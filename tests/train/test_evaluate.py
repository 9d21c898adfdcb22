"""train.video and train.evaluate: a video of a walk, a report with a video per policy, and
both on ExoWalk3D-v0."""

import numpy as np
from PIL import Image

from exo_envs import IMPULSIVE_WALK as ID


def test_video_of_a_walk(tmp_path):
    """Frames along each single support (both engines record the trace), written as a GIF."""
    import gymnasium as gym

    from train.media import frames_of_walk, write_video
    from train.policies import make_policy

    for engine in ("exact", "pybullet"):
        env = gym.make(ID, engine=engine, max_steps=1)
        frames = frames_of_walk(env, make_policy("zero", env), steps=1, fps=10)
        assert len(frames) >= 3 and frames[0].ndim == 3 and np.std(frames[-1]) > 0
        env.close()
    path = write_video(frames, tmp_path / "walk.gif", 10)
    assert Image.open(path).n_frames == len(frames)


def test_evaluate_writes_a_video_per_policy_into_the_report(tmp_path):
    """``train.evaluate --video N``: one GIF per policy, real time at render_fps, shown by the report."""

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
    assert "| expert (balanced) | nominal | 1 | 1000 | 0 | 0.0 |" in table
    assert "| PPO residual | pushes 2-10 N s | 1 |" in table
    stored = (tmp_path / "study3d" / "points.jsonl").read_text()
    assert len(stored.splitlines()) == 4  # (expert, run) x 2 conditions, units a rerun reads back
    assert study3d_main(["--runs", str(run), "--episodes", "1", *conditions, "--out", str(tmp_path / "study3d")]) == 0
    assert (tmp_path / "study3d" / "points.jsonl").read_text() == stored
