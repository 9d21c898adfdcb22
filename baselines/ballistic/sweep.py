"""The energy study of section 5.2: W_ss, W_ds and W against T and L, alone and with the
passive exoskeleton, continued from point to point with warm starts."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baselines.studies.tables import write_csv
from baselines.studies.units import run_units
from exo_envs.model.parameters import build_model

from .solver import GaitSolution, solve_gait

SWEEP_DEVICES = ("none", "passive")
"""The devices of section 5.2: the biped alone and with the passive exoskeleton."""
PERIODS = tuple(np.round(np.arange(0.40, 0.5201, 0.02), 2))  # at L = 0.5 m
LENGTHS = tuple(np.round(np.arange(0.40, 0.5201, 0.02), 2))  # at T = 0.45 s
FIXED_LENGTH, FIXED_PERIOD = 0.5, 0.45
ECONOMY_POINT = (0.5, 0.5)


@dataclass
class SweepPoint:
    series: str  # "T" (L fixed) or "L" (T fixed)
    solution: GaitSolution


def sweep_points() -> list[tuple[str, float, float]]:
    """(series, L, T) of both series of section 5.2, in continuation order."""
    return [("T", FIXED_LENGTH, T) for T in PERIODS] + [("L", L, FIXED_PERIOD) for L in LENGTHS]


def run_sweep(
    inertia_reading: str = "text",
    payload_mass: float = 40.0,
    progress=None,
    out: Path | None = None,
    backend: str = "serial",
    address: str | None = None,
) -> list[SweepPoint]:
    """Solve every point for both devices. Each (device, series) is one continuation chain,
    each point warm-started from the one before it, and one unit of
    :func:`baselines.studies.units.run_units`: with ``out`` stored under ``out/chains/points/`` as it
    finishes, and a rerun solves only the missing chains (serial or on Ray: the four take 15 s
    serially; on Ray, share a :func:`baselines.studies.units.session` with the ankle re-reads, or its
    start-up costs more than the chains). ``progress(i, n, text)`` is called after each chain."""
    chains = [
        {"device": device, "series": series, "inertia_reading": inertia_reading, "payload_mass": float(payload_mass)}
        for device in SWEEP_DEVICES
        for series in ("T", "L")
    ]

    def report(done, total, unit, result):
        if progress:
            last = result[-1]
            progress(done, total, f"{unit['device']:8s} {unit['series']} series, last W={last.W:8.2f} J")

    with tempfile.TemporaryDirectory(prefix="sweep-") as scratch:
        where = Path(out) / "chains" if out is not None else Path(scratch)
        solved = run_units(_solve_chain, chains, where, backend, address, report, store="pickle")
    return [SweepPoint(c["series"], sol) for c, sols in zip(chains, solved) for sol in sols]


def _solve_chain(unit: dict) -> list:
    """The GaitSolutions of one (device, series) chain, in continuation order."""
    model = build_model(unit["device"], payload_mass=unit["payload_mass"], inertia_reading=unit["inertia_reading"])
    solutions, warm = [], None
    for series, L, T in sweep_points():
        if series != unit["series"]:
            continue
        sol = solve_gait(L, T, model=model, warm_start=warm)
        if sol.converged:
            warm = sol.motion
        solutions.append(sol)
    return solutions


def economy(points: list[SweepPoint], L: float = ECONOMY_POINT[0], T: float = ECONOMY_POINT[1]) -> float:
    """1 - W_passive / W_none at (L, T)."""
    W = {
        p.solution.model.device: p.solution.W
        for p in points
        if np.isclose(p.solution.step_length, L) and np.isclose(p.solution.step_period, T)
    }
    return 1.0 - W["passive"] / W["none"]


COLUMNS = ("series", "device", "L_m", "T_s", "W_ss_J", "W_ds_J", "W_J", "converged", "admissible", "failed_checks")


def table_rows(points: list[SweepPoint]) -> list[dict]:
    rows = []
    for p in points:
        s = p.solution
        failed = [k for k, c in s.motion.checks.items() if not c.ok]
        if s.impulses is not None:
            failed += [k for k, c in s.double_support_checks().items() if not c["ok"]]
        rows.append(
            dict(
                series=p.series,
                device=s.model.device,
                L_m=s.step_length,
                T_s=s.step_period,
                W_ss_J=s.W_ss,
                W_ds_J=s.W_ds,
                W_J=s.W,
                converged=s.converged,
                admissible=s.admissible,
                failed_checks=";".join(failed),
            )
        )
    return rows


def write_tables(points: list[SweepPoint], out: Path) -> tuple[Path, Path]:
    rows = table_rows(points)
    csv_path, md_path = out / "sweep.csv", out / "sweep.md"
    write_csv(rows, csv_path, COLUMNS)
    lines = [
        "| series | device | L (m) | T (s) | W_ss (J) | W_ds (J) | W (J) | converged | admissible | failed checks |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['series']} | {r['device']} | {r['L_m']:.2f} | {r['T_s']:.2f} | {r['W_ss_J']:.2f} | "
            f"{r['W_ds_J']:.2f} | {r['W_J']:.2f} | {r['converged']} | {r['admissible']} | {r['failed_checks']} |"
        )
    md_path.write_text("\n".join(lines) + "\n")
    return csv_path, md_path


def qualitative_findings(points: list[SweepPoint]) -> list[tuple[str, bool, str]]:
    """The paper's three qualitative claims of section 5.2, checked point by point."""
    by = {}
    for p in points:
        s = p.solution
        by[(p.series, s.step_length, s.step_period, s.model.device)] = s
    keys = sorted({k[:3] for k in by})
    claims = {
        "W_ds >> W_ss (W_ds > 5 W_ss)": lambda a, e: a.W_ds > 5 * a.W_ss and e.W_ds > 5 * e.W_ss,
        "W_ss with exoskeleton > alone": lambda a, e: e.W_ss > a.W_ss,
        "W with exoskeleton < alone": lambda a, e: e.W < a.W,
    }
    out = []
    for name, test in claims.items():
        failing = [
            f"{s}: L={L:.2f} T={T:.2f}"
            for (s, L, T) in keys
            if not test(by[(s, L, T, "none")], by[(s, L, T, "passive")])
        ]
        out.append((name, not failing, ", ".join(failing) if failing else "holds at every point"))
    return out
