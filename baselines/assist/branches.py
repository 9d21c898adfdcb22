"""Aoustin 2015's BVP branches and roots, against the paper's description of the step
(``python -m baselines.assist branches``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from exo_envs.gait.assist import BRANCHES, DEFAULT_BRANCH, AssistBVP
from exo_envs.gait.checks import assist_checks
from exo_envs.model.assist import AssistParameters, AssistTree
from exo_envs.model.joint_ranges import assist_anatomical_angles, range_checks

from .solver import double_support_problem, optimal_impulses, solve_assist

PAPER_KNEES_TOTAL = (25.1012, 3.6554)
"""Aoustin 2015, section 5.2: knees only, minimising (19): W^b and W^ad (J)."""
ODD_ABOUT_HALF_PERIOD = (0, 2, 3, 6, 8, 9)
"""theta_1, 3, 4, 7, 9, 10: "can be assimilated as odd functions with respect to T/2"
(section 5.1)."""


def oddness(angle: np.ndarray) -> float:
    """How far theta(t) is from odd about (T/2, its mean): max |a(t) + a(T - t)| over its range."""
    a = angle - angle.mean()
    return float(np.abs(a + a[::-1]).max() / max(np.ptp(angle), 1e-12))


def write_branches(out: Path, starts: int = 60) -> int:
    """``python -m baselines.assist branches``: the BVP's two branches against the paper's
    description of the step, and every root a multi-start finds (:func:`roots_table`), in
    ``out/branches.md``, ``branches.png`` and ``roots.csv``."""
    from .plots import branch_figure

    out.mkdir(parents=True, exist_ok=True)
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
            f"{max(oddness(th[:, j]) for j in ODD_ABOUT_HALF_PERIOD):.2f}",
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
    figure = branch_figure(motions, tree, out / "branches.png")
    text = (
        f"# Aoustin 2015: the BVP's branches (L = 0.45 m, T = 0.5 s; default {DEFAULT_BRANCH})\n\n"
        + "\n".join(rows)
        + f"\n\n![branches]({figure.name})\n\n"
        + "\n".join(roots_table(out, starts, params, tree))
        + "\n"
    )
    (out / "branches.md").write_text(text)
    print(text)
    return 0


def roots_table(out: Path, starts: int, params: AssistParameters, tree: AssistTree) -> list[str]:
    """Every root of the BVP a multi-start finds (:meth:`AssistBVP.roots`), each with the
    knees-only optima of (19) and (17), its lowest swing-foot points and the joints outside
    their anatomical ranges; also written as ``roots.csv``."""
    bvp = AssistBVP(params)
    motions = bvp.roots(starts=starts)
    header = ["swing knee theta_5 (deg)", "branch", "lowest swing sole / heel / toe (mm)", "paper's checks",
              "joints outside their ranges", "physically possible (violation, deg + mm)", "knees (19): W^b, W^ad (J)",
              "knees (17) from the (19) optimum: W^b, W^ad (J)"]  # fmt: skip
    rows, csv = [], [["theta5_min_deg", "theta5_max_deg", "branch", "sole_mm", "heel_mm", "toe_mm",
                      "paper_checks_ok", "joints_outside", "physically_possible", "violation",
                      "W_b_19", "W_ad_19", "W_b_17", "W_ad_17"]]  # fmt: skip
    possible = []
    for m in motions:
        th5 = np.rad2deg(m.joint_angles()[:, 4])
        low = [1e3 * tree.point(m.x[1:-1], p)[:, 1].min() for p in ("swing_sole", "swing_heel", "swing_toe")]
        checks = assist_checks(tree, m)
        paper = all(checks[k].ok for k in ("vertical_reaction_positive", "swing_sole_over_ground", "zmp_inside_sole"))
        possible.append(checks["physically_possible"])
        outside = [c for c in range_checks(assist_anatomical_angles(m.x)).values() if not c.ok]
        problem = double_support_problem(m, tree, "knees")
        u19, _, _ = optimal_impulses(problem, "total")
        u17, _, _ = optimal_impulses(problem, "human", starts=[u19])
        W19, W17 = problem.works(u19), problem.works(u17)
        beyond = ", ".join(f"{c.joint} {c.least:.1f} to {c.largest:.1f}" for c in outside) or "none"
        rows.append(
            f"| {th5.min():.1f} to {th5.max():.1f} | {m.branch} | {low[0]:.2f} / {low[1]:.2f} / {low[2]:.2f} | "
            f"{'hold' if paper else 'fail'} | {beyond} | {'yes' if possible[-1].ok else 'no'} "
            f"({possible[-1].value:.1f}) | {W19[0]:.3f}, {W19[1]:.3f} | {W17[0]:.3f}, {W17[1]:.3f} |"
        )
        csv.append([f"{th5.min():.3f}", f"{th5.max():.3f}", m.branch, *(f"{v:.4f}" for v in low), str(paper),
                    "; ".join(c.joint for c in outside), str(possible[-1].ok), f"{possible[-1].value:.3f}",
                    *(f"{float(w):.4f}" for w in (*W19, *W17))])  # fmt: skip
    (out / "roots.csv").write_text("\n".join(",".join(r) for r in csv) + "\n")
    return [
        *verdict(motions, possible),
        "",
        f"## Every root found ({len(motions)}; {starts} random starts besides the branches' guesses)",
        "",
        "| " + " | ".join(header) + " |",
        "| " + " | ".join("---" for _ in header) + " |",
        *rows,
        "",
        "The paper's checks: r_1y > 0, the swing leg tip over the ground, the ZMP inside the sole. "
        "Ranges: `exo_envs.model.joint_ranges` (AAOS 1965), flexion and dorsiflexion positive. "
        "(17) here is a local search from the (19) optimum; the histogram's multi-start finds lower W^b. "
        "Physically possible (`exo_envs.gait.checks.physically_possible`): every joint in its range and the swing "
        "sole at most 0.5 mm under the ground over the step.",
    ]


def verdict(motions, possible) -> list[str]:
    """Which roots are physically possible; if none, the nearest and what it violates."""
    ok = [m.branch for m, c in zip(motions, possible) if c.ok]
    if ok:
        return [f"Physically possible roots: {', '.join(ok)}."]
    i = int(np.argmin([c.value for c in possible]))
    return [f"**No root is physically possible.** The nearest, {motions[i].branch} "
            f"(violation {possible[i].value:.1f} deg + mm): {possible[i].description}."]  # fmt: skip
