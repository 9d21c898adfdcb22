"""train.seed_report on a study folder written by hand: the IQM table, its intervals, figures."""

import json

import numpy as np

from train.manifest import RunManifest, write_manifest
from train.seed_report import main, read_study


def _study(tmp_path, survived):
    """A study folder of len(survived) runs (steps survived per run, the same in each condition),
    a chosen checkpoint for each, and the expert."""
    points = []
    for condition, W in (("exact", 302.0), ("noise 0.03", 310.0)):
        points.append({"unit": {"policy": "expert", "condition": condition}, "result": {"W": W, "survived": 20.0}})
    for i, s in enumerate(survived):
        run = tmp_path / "runs" / f"ImpulsiveWalk-v0_passive_s{i}_x"
        run.mkdir(parents=True)
        write_manifest(run, RunManifest("ppo", "exo_envs/ImpulsiveWalk-v0", {}, "p", i, 4000, None))
        steps = np.arange(1, 5) * 1000.0
        np.savetxt(run / "learning_curve.csv", np.c_[steps, 900 - steps / 10, steps / 200, steps / 4000],
                   delimiter=",", header="timesteps,W,survived,admissible")  # fmt: skip
        checkpoint = str(run / "checkpoints" / "rl_model_3000_steps.zip")
        points.append({"unit": {"preset": "p", "seed": i}, "result": {"run": str(run)}})
        points.append({"unit": {"select": str(run)}, "result": {"checkpoint": checkpoint}})
        for condition, W in (("exact", 302.0), ("noise 0.03", 310.0)):
            for ck, scale in ((None, 1.1), (checkpoint, 1.05)):
                points.append(
                    {"unit": {"run": str(run), "checkpoint": ck, "condition": condition},
                     "result": {"W": W * scale, "survived": float(s)}}
                )  # fmt: skip
    (tmp_path / "points.jsonl").write_text("\n".join(json.dumps(p) for p in points))
    return tmp_path


def test_the_report_gives_the_iqm_of_the_middle_runs_and_an_interval_around_it(tmp_path):
    folder = _study(tmp_path, [0, 10, 12, 14, 20])
    study = read_study(folder)
    assert len(study["runs"]) == 5 and set(study["final"]) == {"exact", "noise 0.03"}
    assert all(study["chosen"].values())
    assert main(["--study", str(folder)]) == 0
    text = (folder / "seeds.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| exact"))
    assert "12.0 [" in row  # the IQM of 0, 10, 12, 14, 20 drops 0 and 20
    assert "+10.0 %" in row and "+5.0 %" in row  # final 10 % and best-validated 5 % over the expert
    lo, hi = (float(v) for v in row.split("12.0 [")[1].split("]")[0].split(","))
    assert 0 <= lo < 12 < hi <= 20
    assert (folder / "seed_curves.png").stat().st_size > 0 and (folder / "seed_profiles.png").stat().st_size > 0


def test_a_folder_without_rollouts_is_a_clear_error(tmp_path, capsys):
    (tmp_path / "points.jsonl").write_text("")
    assert main(["--study", str(tmp_path)]) == 2
    assert "no expert or run rollouts" in capsys.readouterr().err
