"""Small tuning studies of the ``robust-scratch`` PPO recipe: each variant changes one setting
of the preset, trains seeds 0 and 1 for 500k steps and is tested on four conditions.

    python -m benchmarks.tune_robust_scratch --out results/tune           # trains and tests (~20 min)
    python -m benchmarks.tune_robust_scratch --out results/tune --report  # the table of a finished run

Printed (and written to ``tune.md``): per variant, the mean over the two seeds of the steps
survived and W per walked step over the expert's (%) nominal, the steps survived under reset
noise 0.03, W over the
expert's with the payload +15 % and the link masses +5 %, and the target terms off the task
(J per walked step, nominal). 500k steps is early in this recipe's learning (its curves
flatten near 2M), so the table ranks how fast each variant learns, not where it ends.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from train.seed_report import read_study

CONDITIONS = ("exact", "noise 0.03", "payload +15 %", "link masses +5 %")
VARIANTS = {
    "base": ["n_envs=32"],
    "net 64x64": ["policy_kwargs={net_arch: [64, 64], log_std_init: -3.0}"],
    "net 256x256": ["policy_kwargs={net_arch: [256, 256], log_std_init: -3.0}"],
    "gamma 0.99": ["gamma=0.99", "normalize={norm_obs: false, norm_reward: true, clip_reward: 10.0, gamma: 0.99}"],
    "n_steps 128": ["n_steps=128", "batch_size=1024"],
    "obs normalised": ["normalize={norm_obs: true, norm_reward: true, clip_reward: 10.0, gamma: 0.95}"],
}
"""Variant -> its ``--hyperparams`` overrides of the preset."""
FOLDERS = {"base": "base", "net 64x64": "net64", "net 256x256": "net256", "gamma 0.99": "gamma99",
           "n_steps 128": "nsteps128", "obs normalised": "normobs"}  # fmt: skip


def train_all(out: Path) -> None:
    from train.study import main as study

    for name, overrides in VARIANTS.items():
        args = ["--train", "--preset", "robust-scratch", "--seeds", "0", "1", "--timesteps", "500000"]
        args += ["--conditions", *CONDITIONS, "--episodes", "5", "--baselines", "expert"]
        study([*args, "--out", str(out / FOLDERS[name]), "--hyperparams", *overrides])


def report(out: Path) -> list[str]:
    lines = [
        "| variant | nominal: steps survived | nominal: W over the expert | noise 0.03: steps survived "
        "| payload +15 %: W over the expert | link masses +5 %: W over the expert | nominal: off the task (J) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for name in VARIANTS:
        folder = out / FOLDERS[name]
        if not (folder / "points.jsonl").is_file():
            continue
        study = read_study(folder)
        final, expert = study["final"], study["expert"]

        def over(condition):
            runs = final[condition].values()
            return f"{np.mean([100 * (r['W'] / expert[condition]['W'] - 1) for r in runs]):+.0f} %"

        survived = {c: np.mean([r["survived"] for r in final[c].values()]) for c in ("exact", "noise 0.03")}
        off = np.mean([r["off_task"] for r in final["exact"].values()])
        lines.append(
            f"| {name} | {survived['exact']:.1f} | {over('exact')} | {survived['noise 0.03']:.1f} "
            f"| {over('payload +15 %')} | {over('link masses +5 %')} | {off:.0f} |"
        )
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--report", action="store_true", help="only the table of a finished run")
    args = ap.parse_args()
    if not args.report:
        train_all(args.out)
    lines = report(args.out)
    (args.out / "tune.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
