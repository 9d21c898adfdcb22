"""Which passive exoskeleton is worth wearing (Aoustin & Formalskii 2017): the economy 1 - W_exo / W_alone over
the payload mass, the exoskeleton's segment masses (a scale of Table 1's 14 kg), the step
length and the period, for each ankle reading; contour maps and the Pareto set of device
mass against economy, with the paper's point marked.

    python -m baselines.design --out results/design [--quick] [--readings cop sole free]
        [--backend serial|ray] [--address auto]

Every point is solved from scratch (no continuation), so a point's result depends on its
parameters only: serial and Ray give the same table, and a rerun into the same ``--out``
computes only the points missing from ``points.jsonl`` (:mod:`baselines.studies.units`).
"""

from __future__ import annotations

import itertools
import math
import sys
import time
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baselines.cli import OneLineParser, exit_on_error
from baselines.studies.tables import save_figure, write_csv
from baselines.studies.units import add_unit_arguments, run_units, timed
from exo_envs.model.parameters import build_model

from .ballistic.solver import ANKLE_IMPULSES, solve_gait

GRID = {
    "payload_mass": (0.0, 20.0, 40.0, 60.0),
    "exoskeleton_mass_scale": (0.5, 1.0, 1.5),
    "step_length": (0.4, 0.45, 0.5, 0.55),
    "step_period": (0.4, 0.45, 0.5, 0.55),
}
"""The design grid: payload (kg), exoskeleton mass scale, L (m), T (s)."""
QUICK_GRID = {
    "payload_mass": (20.0, 40.0),
    "exoskeleton_mass_scale": (0.5, 1.0),
    "step_length": (0.45, 0.5),
    "step_period": (0.45, 0.5),
}
PAPER_POINT = {"payload_mass": 40.0, "exoskeleton_mass_scale": 1.0, "step_length": 0.5, "step_period": 0.5}
"""Aoustin & Formalskii 2017's design: 40 kg payload, Table 1's exoskeleton, L = 0.5 m, T = 0.5 s."""
LABELS = {
    "payload_mass": "payload (kg)",
    "exoskeleton_mass_scale": "exoskeleton mass scale",
    "step_length": "step length L (m)",
    "step_period": "period T (s)",
}
EXOSKELETON_MASS = 2 * (1.0 + 2.0) + 8.0
"""Table 1's exoskeleton (kg): two shins, two thighs, the trunk part."""


def design_units(grid: dict, readings: tuple[str, ...]) -> list[dict]:
    """One unit per gait to solve: the biped alone at each (payload, L, T, reading) and in the
    exoskeleton at each (payload, scale, L, T, reading)."""
    units = []
    for reading, m, L, T in itertools.product(readings, grid["payload_mass"], grid["step_length"], grid["step_period"]):
        base = {"ankle_impulses": reading, "payload_mass": m, "step_length": L, "step_period": T}
        units.append({"device": "none", **base})
        units += [{"device": "passive", **base, "exoskeleton_mass_scale": k} for k in grid["exoskeleton_mass_scale"]]
    return units


def solve_point(unit: dict) -> dict:
    """The periodic gait of one unit: W, W_ss, W_ds (J; None where no admissible gait was
    found), whether the BVP converged, and why not."""
    model = build_model(
        unit["device"],
        payload_mass=unit["payload_mass"],
        exoskeleton_mass_scale=unit.get("exoskeleton_mass_scale", 1.0),
    )
    try:
        sol = solve_gait(unit["step_length"], unit["step_period"], model=model, ankle_impulses=unit["ankle_impulses"])
    except ValueError as exc:  # no boundary configuration at this (L, T) for this body
        return {"W": None, "W_ss": None, "W_ds": None, "converged": False, "reason": str(exc)}
    ok = bool(sol.motion.converged and np.isfinite(sol.W))
    return {
        "W": float(sol.W) if ok else None,
        "W_ss": float(sol.W_ss) if ok else None,
        "W_ds": float(sol.W_ds) if ok else None,
        "converged": bool(sol.motion.converged),
        "reason": "" if ok else sol.motion.message or "no finite W",
    }


def economy_rows(units: list[dict], results: list[dict]) -> list[dict]:
    """One row per exoskeleton point: its W, the biped alone's at the same payload, gait and
    reading, and the economy 1 - W_exo / W_alone (None if either has no gait)."""
    key = ("ankle_impulses", "payload_mass", "step_length", "step_period")
    alone = {tuple(u[k] for k in key): r["W"] for u, r in zip(units, results) if u["device"] == "none"}
    rows = []
    for u, r in zip(units, results):
        if u["device"] != "passive":
            continue
        W_alone = alone[tuple(u[k] for k in key)]
        ok = r["W"] is not None and W_alone is not None
        rows.append(
            {
                **{k: u[k] for k in key},
                "exoskeleton_mass_scale": u["exoskeleton_mass_scale"],
                "exoskeleton_mass_kg": EXOSKELETON_MASS * u["exoskeleton_mass_scale"],
                "W_alone_J": W_alone,
                "W_exo_J": r["W"],
                "economy": 1.0 - r["W"] / W_alone if ok else None,
            }
        )
    return rows


def pareto_set(rows: list[dict]) -> list[dict]:
    """The rows no other row beats on both device mass (lighter) and economy (higher)."""
    valid = [r for r in rows if r["economy"] is not None]
    return [
        r
        for r in valid
        if not any(
            o["exoskeleton_mass_kg"] <= r["exoskeleton_mass_kg"]
            and o["economy"] >= r["economy"]
            and (o["exoskeleton_mass_kg"] < r["exoskeleton_mass_kg"] or o["economy"] > r["economy"])
            for o in valid
        )
    ]


def _is(row: dict, point: dict) -> bool:
    return all(math.isclose(row[k], v) for k, v in point.items())


def _nearest(values, target):
    return min(values, key=lambda v: abs(v - target))


def design_figure(rows: list[dict], grid: dict, reading: str, path: Path) -> Path:
    """Economy (%) over (L, T) at the paper's payload and exoskeleton, over (payload, scale) at
    the paper's gait, and every point's economy against device mass with the Pareto set."""
    rows = [r for r in rows if r["ankle_impulses"] == reading]
    fig = Figure(figsize=(14, 4.2))
    axes = fig.subplots(1, 3)
    near = {k: _nearest(grid[k], v) for k, v in PAPER_POINT.items()}
    for ax, (xk, yk), fixed in (
        (axes[0], ("step_length", "step_period"), ("payload_mass", "exoskeleton_mass_scale")),
        (axes[1], ("payload_mass", "exoskeleton_mass_scale"), ("step_length", "step_period")),
    ):
        xs, ys = grid[xk], grid[yk]
        Z = np.full((len(ys), len(xs)), np.nan)
        for r in rows:
            if all(math.isclose(r[k], near[k]) for k in fixed) and r["economy"] is not None:
                Z[ys.index(r[yk]), xs.index(r[xk])] = 100 * r["economy"]
        if np.isfinite(Z).sum() >= 4:
            cs = ax.contourf(xs, ys, Z, levels=12, cmap="viridis")
            fig.colorbar(cs, ax=ax, label="economy (%)")
        ax.plot(PAPER_POINT[xk], PAPER_POINT[yk], "r*", ms=14, clip_on=False, zorder=5, label="the paper's point")
        fixed_text = ", ".join(f"{LABELS[k].split(' (')[0]} {near[k]:g}" for k in fixed)
        ax.set(xlabel=LABELS[xk], ylabel=LABELS[yk])
        ax.set_title(f"at {fixed_text}", fontsize=10)
        ax.legend(fontsize=8, loc="lower right")
    ax = axes[2]
    valid = [r for r in rows if r["economy"] is not None]
    ax.scatter([r["exoskeleton_mass_kg"] for r in valid], [100 * r["economy"] for r in valid], s=12, c="0.6")
    front = sorted(pareto_set(valid), key=lambda r: r["exoskeleton_mass_kg"])
    ax.plot(
        [r["exoskeleton_mass_kg"] for r in front], [100 * r["economy"] for r in front], "o-", c="C1", label="Pareto set"
    )
    paper = [r for r in valid if _is(r, PAPER_POINT)]
    if paper:
        ax.plot(paper[0]["exoskeleton_mass_kg"], 100 * paper[0]["economy"], "r*", ms=14, label="the paper's point")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set(xlabel="exoskeleton mass (kg)", ylabel="economy (%)", title="every design point")
    ax.legend(fontsize=8)
    fig.suptitle(f"Passive exoskeleton economy 1 - W_exo / W_alone, ankle reading '{reading}'")
    return save_figure(fig, path, dpi=100)


def write_outputs(rows: list[dict], grid: dict, readings: tuple[str, ...], out: Path, wall: float) -> Path:
    """``design.csv``, ``design.md`` (the paper's point and the Pareto set per reading) and one
    figure per reading."""
    fields = list(rows[0])
    write_csv(rows, out / "design.csv", fields)
    lines = [
        "# Passive exoskeleton design map (Aoustin & Formalskii 2017)",
        "",
        f"{len(rows)} exoskeleton points per reading over payload {grid['payload_mass']} kg, "
        f"mass scale {grid['exoskeleton_mass_scale']} (x {EXOSKELETON_MASS:g} kg), L {grid['step_length']} m, "
        f"T {grid['step_period']} s; wall time {wall:.0f} s.",
        "",
    ]
    for reading in readings:
        mine = [r for r in rows if r["ankle_impulses"] == reading]
        valid = [r for r in mine if r["economy"] is not None]
        paper = [r for r in valid if _is(r, PAPER_POINT)]
        lines += [f"## Ankle reading `{reading}`", ""]
        if paper:
            lines.append(
                f"The paper's point: W_alone {paper[0]['W_alone_J']:.1f} J, W_exo {paper[0]['W_exo_J']:.1f} J, "
                f"economy {100 * paper[0]['economy']:.1f} %."
            )
        lines += [f"{len(valid)} of {len(mine)} points have a gait alone and in the exoskeleton.", ""]
        lines += [
            "Pareto set (lighter device, higher economy):",
            "",
            "| exoskeleton (kg) | payload (kg) | L (m) | T (s) | W_alone (J) | W_exo (J) | economy (%) |",
            "| ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
        ]
        for r in sorted(pareto_set(valid), key=lambda r: r["exoskeleton_mass_kg"]):
            lines.append(
                f"| {r['exoskeleton_mass_kg']:.1f} | {r['payload_mass']:g} | {r['step_length']:g} | "
                f"{r['step_period']:g} | {r['W_alone_J']:.1f} | {r['W_exo_J']:.1f} | {100 * r['economy']:.1f} |"
            )
        figure = design_figure(rows, grid, reading, out / f"design_{reading}.png")
        lines += ["", f"![design map, {reading}]({figure.name})", ""]
    (out / "design.md").write_text("\n".join(lines))
    return out / "design.md"


@exit_on_error("python -m baselines.design")
def main(argv=None) -> int:
    ap = OneLineParser(prog="python -m baselines.design", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--quick", action="store_true", help="a 2 x 2 x 2 x 2 grid (tests, a first look)")
    ap.add_argument("--readings", nargs="+", default=["cop"], choices=list(ANKLE_IMPULSES), help="ankle readings")
    add_unit_arguments(ap, "the design points")
    args = ap.parse_args(argv)
    grid, readings = (QUICK_GRID if args.quick else GRID), tuple(args.readings)
    units = design_units(grid, readings)
    start = time.perf_counter()

    def progress(done, total, unit, result):
        W = "no gait" if result["W"] is None else f"W {result['W']:7.1f} J"
        print(
            f"[{done}/{total}] {time.perf_counter() - start:6.0f} s  {unit['device']:7s} "
            f"m={unit['payload_mass']:g} k={unit.get('exoskeleton_mass_scale', '-')} "
            f"L={unit['step_length']:g} T={unit['step_period']:g} {unit['ankle_impulses']}: {W}",
            file=sys.stderr,
            flush=True,
        )

    results = run_units(timed(solve_point), units, args.out, args.backend, args.address, progress)
    report = write_outputs(economy_rows(units, results), grid, readings, args.out, time.perf_counter() - start)
    print(report)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
