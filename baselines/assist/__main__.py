"""Command line of Aoustin 2015's solver.

    python -m baselines.assist solve --assist knees --criterion total [--json] [--branch straight|flexed]
    python -m baselines.assist histogram --out results/assist [--branch ...]
    python -m baselines.assist sensitivity --out results/assist [--branch ...]
    python -m baselines.assist branches --out results/assist [--starts 60]   # and every root a multi-start finds

Exit codes: 0 success, 1 the boundary value problem did not converge or has no root on the
branch (reported, no traceback), 2 bad input.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from baselines.cli import OneLineParser, number
from exo_envs.gait.assist import BRANCHES, DEFAULT_BRANCH
from exo_envs.gait.checks import assist_checks
from exo_envs.model.assist import AssistParameters, AssistTree
from exo_envs.model.assist.double_support import DISTRIBUTIONS

from .branches import PAPER_KNEES_TOTAL, write_branches
from .solver import CRITERIA, solve_assist, solve_histogram


def _parser():
    p = OneLineParser(prog="python -m baselines.assist", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    s = sub.add_parser("solve", help="the optimal double support of one distribution")
    s.add_argument("--assist", default="none", choices=list(DISTRIBUTIONS), help="device joints with impulses")
    s.add_argument("--criterion", default="human", choices=CRITERIA, help="human: (17) W^b; total: (19) W^b + W^ad")
    s.add_argument("--step-length", type=number("> 0"), default=0.45, help="L (m)")
    s.add_argument("--step-period", type=number("> 0"), default=0.5, help="T (s)")
    s.add_argument("--json", action="store_true", help="print a JSON object")
    commands = [s]
    for name, help_ in (
        ("histogram", "every distribution under (17) and (19): table, Figs. 5-12"),
        ("sensitivity", "what the readings of the text move"),
        ("branches", "the BVP's branches against the text's description of the step"),
    ):
        h = sub.add_parser(name, help=help_)
        h.add_argument("--out", type=Path, required=True)
        if name == "branches":
            h.add_argument(
                "--starts", type=number(">= 0", whole=True), default=60, help="random starts of the root search"
            )
        if name != "branches":
            commands.append(h)
    for c in commands:
        c.add_argument("--branch", default=DEFAULT_BRANCH, choices=list(BRANCHES), help="the BVP branch (swing knee)")
    return p


def _table(results: dict) -> str:
    rows = [
        "| distribution | min (17): W^b (J) | W^ad (J) | min (19): W^b (J) | W^ad (J) | W (J) | free parameters |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for d in DISTRIBUTIONS:
        h, t = results[d, "human"], results[d, "total"]
        rows.append(
            f"| {d} | {h.W_b:.4f} | {h.W_ad:.4f} | {t.W_b:.4f} | {t.W_ad:.4f} | {t.W:.4f} | {t.free_dimension} |"
        )
    return "\n".join(rows)


def _claims(results: dict) -> list[tuple[str, bool, str]]:
    """The paper's claims of section 5 (Figs. 11-12), each with whether it holds here."""
    none_b = results["none", "human"].W_b
    assisted = [d for d in DISTRIBUTIONS if d != "none"]
    below = {d: results[d, "human"].W_b < none_b - 1e-9 for d in assisted}
    total = {d: results[d, "total"].W for d in assisted}
    per_joint = {d: (results["none", "total"].W - total[d]) / len(DISTRIBUTIONS[d]) for d in assisted}
    best = max(per_joint, key=per_joint.get)
    return [
        (
            "minimising (17), every distribution except ankles-only keeps W^b below the unassisted biped's",
            all(below[d] for d in assisted if d != "ankles") and not below["ankles"],
            ", ".join(f"{d} {results[d, 'human'].W_b:.2f}" for d in assisted) + f" J vs {none_b:.2f} J",
        ),
        (
            "hips-only is the best compromise (the largest (19) saving per actuated device joint, to 1 mJ)",
            per_joint["hips"] >= per_joint[best] - 1e-3,
            ", ".join(f"{d} {v:.3f}" for d, v in per_joint.items()) + " J per joint",
        ),
        (
            "the fully actuated device helps the biped most (least W^b under (17))",
            results["full", "human"].W_b <= min(results[d, "human"].W_b for d in assisted) + 1e-9,
            f"full {results['full', 'human'].W_b:.3f} J",
        ),
        (
            "minimising (19) gives a smaller W^ad than minimising (17), for every distribution",
            all(results[d, "total"].W_ad <= results[d, "human"].W_ad + 1e-9 for d in assisted),
            ", ".join(f"{d} {results[d, 'total'].W_ad:.2f}/{results[d, 'human'].W_ad:.2f}" for d in assisted),
        ),
    ]


def _histogram(args) -> int:
    from .plots import histogram_figure, joint_angle_figure, stick_figure, zmp_and_wrench_figure

    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    results = solve_histogram(
        progress=lambda line: print(f"[{time.perf_counter() - start:6.1f} s] {line}", flush=True), branch=args.branch
    )
    motion = results["none", "human"].motion
    params = AssistParameters()
    tree = AssistTree.from_parameters(params)
    checks = assist_checks(tree, motion)
    figures = [
        histogram_figure(results, args.out / "histogram.png"),
        joint_angle_figure(motion, args.out / "joint_angles.png"),
        zmp_and_wrench_figure(motion, params, args.out / "zmp_loop_wrenches.png"),
        stick_figure(motion, tree, args.out / "step.png"),
    ]
    knees = results["knees", "total"]
    lines = [
        f"# Aoustin 2015: optimal impulse distributions (L = 0.45 m, T = 0.5 s, {args.branch} branch)",
        "",
        _table(results),
        "",
        f"Paper, knees only minimising (19): W^b = {PAPER_KNEES_TOTAL[0]} J, W^ad = {PAPER_KNEES_TOTAL[1]} J; "
        f"ours {knees.W_b:.4f} J and {knees.W_ad:.4f} J.",
        "",
        "## The paper's claims",
        "",
    ]
    lines += [f"- {'holds' if ok else 'FAILS'}: {claim} ({detail})" for claim, ok, detail in _claims(results)]
    lines += ["", "## The ballistic step's checks", ""]
    lines += [f"- {'ok' if c.ok else 'FAILS'}: {c.description}: {c.value:.4g} {c.unit}" for c in checks.values()]
    lines += ["", f"Wall time {time.perf_counter() - start:.0f} s.", ""] + [f"![{f.stem}]({f.name})" for f in figures]
    (args.out / "histogram.md").write_text("\n".join(lines) + "\n")
    (args.out / "histogram.json").write_text(
        json.dumps({f"{d}/{c}": s.summary() for (d, c), s in results.items()}, indent=1)
    )
    print(_table(results))
    print(f"wrote {args.out / 'histogram.md'} and {len(figures)} figures")
    return 0


def _sensitivity(args) -> int:
    from .readings import study

    rows = study(args.branch, args.out, progress=lambda line: print(line, flush=True))
    print(f"wrote {args.out / 'sensitivity.md'}, readings.csv and readings_tornado.png ({len(rows)} rows)")
    return 0


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "histogram":
            return _histogram(args)
        if args.command == "sensitivity":
            return _sensitivity(args)
        if args.command == "branches":
            return write_branches(args.out, args.starts)
        sol = solve_assist(
            args.assist, args.criterion, step_length=args.step_length, step_period=args.step_period, branch=args.branch
        )
    except ValueError as exc:
        print(f"python -m baselines.assist: {exc}", file=sys.stderr)
        return 1 if "did not converge" in str(exc) or "no root" in str(exc) else 2
    if args.json:
        print(json.dumps(sol.summary(), indent=1))
    else:
        print(
            f"{args.assist} minimising {'(17) W^b' if args.criterion == 'human' else '(19) W^b + W^ad'}: "
            f"W^b = {sol.W_b:.4f} J, W^ad = {sol.W_ad:.4f} J, admissible {sol.admissible}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
