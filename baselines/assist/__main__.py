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

import numpy as np

from baselines.cli import OneLineParser, number
from exo_envs.gait.assist import BRANCHES, DEFAULT_BRANCH, AssistBVP
from exo_envs.gait.checks import assist_checks
from exo_envs.model.assist import AssistParameters, AssistTree
from exo_envs.model.assist.double_support import DISTRIBUTIONS
from exo_envs.model.joint_ranges import assist_anatomical_angles, range_checks

from .solver import CRITERIA, double_support_problem, optimal_impulses, solve_assist, solve_histogram

PAPER_KNEES_TOTAL = (25.1012, 3.6554)
"""Aoustin 2015, section 5.2: knees only, minimising (19): W^b and W^ad (J)."""
SENSITIVITY = {  # below about 13 deg the inclined legs of x(0) put the seat joint out of the device's reach
    "as read (device knee 15 deg, trunk -3 deg)": {},
    "device knee 20 deg": {"device_knee_flexion": float(np.deg2rad(20.0))},
    "device knee 30 deg": {"device_knee_flexion": float(np.deg2rad(30.0))},
    "foot mass x 0.5": {"foot": "half"},
    "trunk 0 deg at the boundary": {"trunk_angle": 0.0},
    "trunk -6 deg at the boundary": {"trunk_angle": float(np.deg2rad(-6.0))},
}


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


def _params(changes: dict) -> AssistParameters:
    p = AssistParameters()
    if changes.get("foot") == "half":
        changes = {**changes, "foot": p.foot.__class__(mass=p.foot.mass / 2, inertia=p.foot.inertia / 2)}
    return p.replace(**changes)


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
    args.out.mkdir(parents=True, exist_ok=True)
    rows = [
        "| reading | none: W^b (J) | knees (19): W^b (J) | W^ad (J) | hips (19): W (J) | swing knee peak (deg) "
        "| lowest swing heel or toe (mm) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for name, changes in SENSITIVITY.items():
        changes = dict(changes)
        trunk = {"trunk_angle": changes.pop("trunk_angle")} if "trunk_angle" in changes else {}
        params = _params(changes)
        try:
            none = solve_assist("none", "human", params, branch=args.branch, **trunk)
        except ValueError as exc:  # no boundary configuration or no converged step under this reading
            rows.append(f"| {name} | {exc} | | | | | |")
            print(rows[-1], flush=True)
            continue
        knees = solve_assist("knees", "total", params, starts=[none.u], branch=args.branch, **trunk)
        hips = solve_assist("hips", "total", params, starts=[none.u, knees.u], branch=args.branch, **trunk)
        peak = float(np.rad2deg(np.abs(none.motion.joint_angles()[:, 4]).max()))
        edges = assist_checks(AssistTree.from_parameters(params), none.motion)["swing_foot_edges_over_ground"].value
        rows.append(
            f"| {name} | {none.W_b:.3f} | {knees.W_b:.3f} | {knees.W_ad:.3f} | {hips.W:.3f} | {peak:.1f} "
            f"| {1e3 * edges:.1f} |"
        )
        print(rows[-1], flush=True)
    (args.out / "sensitivity.md").write_text(
        f"# Aoustin 2015: what the readings move (L = 0.45 m, T = 0.5 s, {args.branch} branch)\n\n"
        + "\n".join(rows)
        + "\n"
    )
    return 0


ODD_ABOUT_HALF_PERIOD = (0, 2, 3, 6, 8, 9)
"""theta_1, 3, 4, 7, 9, 10: "can be assimilated as odd functions with respect to T/2"
(section 5.1)."""


def _oddness(angle: np.ndarray) -> float:
    """How far theta(t) is from odd about (T/2, its mean): max |a(t) + a(T - t)| over its range."""
    a = angle - angle.mean()
    return float(np.abs(a + a[::-1]).max() / max(np.ptp(angle), 1e-12))


def _branches(args) -> int:
    from .plots import branch_figure

    args.out.mkdir(parents=True, exist_ok=True)
    params = AssistParameters()
    tree = AssistTree.from_parameters(params)
    rows = [
        "| | " + " | ".join(BRANCHES) + " | the paper (section 5) |",
        "| --- | " + " | ".join("---:" for _ in BRANCHES) + " | --- |",
    ]
    motions, cells = {}, {}
    for branch in BRANCHES:
        knees = solve_assist("knees", "total", params, branch=branch)
        m = motions[branch] = knees.motion
        th = np.rad2deg(m.joint_angles())
        inner = slice(1, -1)
        lowest = {}
        for point in ("swing_sole", "swing_heel", "swing_toe"):
            y = tree.point(m.x[inner], point)[:, 1]
            i = int(np.argmin(y))
            lowest[point] = f"{1e3 * y[i]:.2f} mm at t = {m.t[inner][i]:.3f} s"
        cells[branch] = [
            f"{th[:, 4].min():.1f} .. {th[:, 4].max():.1f}",
            f"{np.ptp(th[:, 7]):.1f}, {np.ptp(th[:, 10]):.1f}",
            f"{max(_oddness(th[:, j]) for j in ODD_ABOUT_HALF_PERIOD):.2f}",
            lowest["swing_sole"],
            lowest["swing_heel"],
            lowest["swing_toe"],
            ", ".join(
                f"{c.joint} {c.least:.1f} to {c.largest:.1f}"
                for c in range_checks(assist_anatomical_angles(m.x)).values()
                if not c.ok
            )
            or "none",
            f"{knees.W_b:.3f}, {knees.W_ad:.3f}",
        ]
    paper = [
        '"a slight flexion of the swing leg"',
        '"relatively small"',
        '"odd functions with respect to T/2"',
        '"the swing leg moves over the ground"',
        "not checked",
        "not checked",
        "not checked",
        f"{PAPER_KNEES_TOTAL[0]}, {PAPER_KNEES_TOTAL[1]}",
    ]
    names = [
        "swing knee theta_5 (deg, < 0 flexion)",
        "device knees theta_8, theta_11: range (deg)",
        "theta_1, 3, 4, 7, 9, 10: largest distance from odd about T/2 (0 = odd)",
        "swing leg tip (sole under the ankle): lowest",
        "swing heel: lowest",
        "swing toe: lowest",
        "joints outside their anatomical ranges (deg, flexion > 0; exo_envs.model.joint_ranges)",
        "knees only, min (19): W^b, W^ad (J)",
    ]
    for k, name in enumerate(names):
        rows.append(f"| {name} | " + " | ".join(cells[b][k] for b in BRANCHES) + f" | {paper[k]} |")
    figure = branch_figure(motions, tree, args.out / "branches.png")
    text = (
        f"# Aoustin 2015: the BVP's branches (L = 0.45 m, T = 0.5 s; default {DEFAULT_BRANCH})\n\n"
        + "\n".join(rows)
        + f"\n\n![branches]({figure.name})\n\n"
        + "\n".join(_roots(args, params, tree))
        + "\n"
    )
    (args.out / "branches.md").write_text(text)
    print(text)
    return 0


def _roots(args, params: AssistParameters, tree: AssistTree) -> list[str]:
    """Every root of the BVP a multi-start finds (:meth:`AssistBVP.roots`), each with the
    knees-only optima of (19) and (17), its lowest swing-foot points and the joints outside
    their anatomical ranges; also written as ``roots.csv``."""
    bvp = AssistBVP(params)
    motions = bvp.roots(starts=args.starts)
    header = ["swing knee theta_5 (deg)", "branch", "lowest swing sole / heel / toe (mm)", "paper's checks",
              "joints outside their ranges", "knees (19): W^b, W^ad (J)",
              "knees (17) from the (19) optimum: W^b, W^ad (J)"]  # fmt: skip
    rows, csv = [], [["theta5_min_deg", "theta5_max_deg", "branch", "sole_mm", "heel_mm", "toe_mm",
                      "paper_checks_ok", "joints_outside", "W_b_19", "W_ad_19", "W_b_17", "W_ad_17"]]  # fmt: skip
    for m in motions:
        th5 = np.rad2deg(m.joint_angles()[:, 4])
        low = [1e3 * tree.point(m.x[1:-1], p)[:, 1].min() for p in ("swing_sole", "swing_heel", "swing_toe")]
        checks = assist_checks(tree, m)
        paper = all(checks[k].ok for k in ("vertical_reaction_positive", "swing_sole_over_ground", "zmp_inside_sole"))
        outside = [c for c in range_checks(assist_anatomical_angles(m.x)).values() if not c.ok]
        problem = double_support_problem(m, tree, "knees")
        u19, _, _ = optimal_impulses(problem, "total")
        u17, _, _ = optimal_impulses(problem, "human", starts=[u19])
        W19, W17 = problem.works(u19), problem.works(u17)
        out = ", ".join(f"{c.joint} {c.least:.1f} to {c.largest:.1f}" for c in outside) or "none"
        rows.append(
            f"| {th5.min():.1f} to {th5.max():.1f} | {m.branch} | {low[0]:.2f} / {low[1]:.2f} / {low[2]:.2f} | "
            f"{'hold' if paper else 'fail'} | {out} | {W19[0]:.3f}, {W19[1]:.3f} | {W17[0]:.3f}, {W17[1]:.3f} |"
        )
        csv.append([f"{th5.min():.3f}", f"{th5.max():.3f}", m.branch, *(f"{v:.4f}" for v in low), str(paper),
                    "; ".join(c.joint for c in outside), *(f"{float(w):.4f}" for w in (*W19, *W17))])  # fmt: skip
    (args.out / "roots.csv").write_text("\n".join(",".join(r) for r in csv) + "\n")
    return [
        f"## Every root found ({len(motions)}; {args.starts} random starts besides the branches' guesses)",
        "",
        "| " + " | ".join(header) + " |",
        "| " + " | ".join("---" for _ in header) + " |",
        *rows,
        "",
        "The paper's checks: r_1y > 0, the swing leg tip over the ground, the ZMP inside the sole. "
        "Ranges: `exo_envs.model.joint_ranges` (AAOS 1965), flexion and dorsiflexion positive. "
        "(17) here is a local search from the (19) optimum; the histogram's multi-start finds lower W^b.",
    ]


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "histogram":
            return _histogram(args)
        if args.command == "sensitivity":
            return _sensitivity(args)
        if args.command == "branches":
            return _branches(args)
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
