"""Where Aoustin & Formalskii 2017's joules come from: the same ballistic steps with the ankle impulses of
the double support read three ways (``exo_envs.model.impulses.ANKLE_IMPULSES``): the
paper's centre-of-pressure rule (22)/(29), the centre of pressure anywhere under the sole,
and free. The BVP is solved once per point; only the impulse optimum changes."""

from __future__ import annotations

import functools
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baselines.studies.tables import save_figure, write_csv
from baselines.studies.units import run_units
from exo_envs.model.impulses import ANKLE_IMPULSES

from .solver import with_double_support
from .sweep import ECONOMY_POINT, FIXED_LENGTH, FIXED_PERIOD, SweepPoint

KE_STAGES = ("before", "after_sub1", "after_impact", "after_sub3")
REACTIONS = ("I_r1^-", "I_r2", "I_r2^+")


def reread(
    points: list[SweepPoint],
    readings=ANKLE_IMPULSES,
    progress=None,
    out: Path | None = None,
    backend: str = "serial",
    address: str | None = None,
) -> dict[str, list[SweepPoint]]:
    """The sweep's points (solved under "cop") with their double supports re-optimised
    under each reading, each seeded with the stricter readings' optima (so that a relaxed
    reading's optimum is never above a stricter one's). Each point is a unit of
    :func:`baselines.studies.units.run_units` (serial or Ray); with ``out`` its re-optimisations are
    stored in ``out/points/`` as they finish, and a rerun redoes only the missing points."""
    relaxed = [r for r in readings if r != "cop"]
    units = [
        {"index": i, "device": p.solution.model.device, "series": p.series, "L": p.solution.step_length}
        | {"T": p.solution.step_period, "W_cop": round(p.solution.W, 9), "readings": relaxed}
        for i, p in enumerate(points)
    ]

    def report(done, total, unit, result):
        if progress:
            s = result[-1] if result else points[unit["index"]].solution
            progress(done, total, f"{unit['device']:8s} L={unit['L']:.2f} m T={unit['T']:.2f} s W={s.W:8.2f} J")

    with tempfile.TemporaryDirectory(prefix="ankle-") as scratch:
        found = run_units(
            functools.partial(_reread_point, solutions=[p.solution for p in points]),
            units,
            Path(out) if out is not None else Path(scratch),
            backend,
            address,
            report,
            store="pickle",
        )
    byreading = {"cop": points} if "cop" in readings else {}
    for k, reading in enumerate(relaxed):
        byreading[reading] = [SweepPoint(p.series, sols[k]) for p, sols in zip(points, found)]
    return {r: byreading[r] for r in readings}


def _reread_point(unit: dict, solutions: list) -> list:
    """One point's solutions under each of ``unit["readings"]`` in turn, each started from
    the optima of "cop" and of the readings before it."""
    base = solutions[unit["index"]]
    done = [base]
    for reading in unit["readings"]:
        stricter = [s.impulses.u for s in done if s.impulses is not None]
        done.append(with_double_support(base, starts=stricter, ankle_impulses=reading))
    return done[1:]


def _at(points, L, T, device):
    for p in points:
        s = p.solution
        if s.model.device == device and np.isclose(s.step_length, L) and np.isclose(s.step_period, T):
            return s
    raise KeyError((L, T, device))


def headline_rows(by_reading: dict[str, list[SweepPoint]], L: float = ECONOMY_POINT[0], T: float = ECONOMY_POINT[1]):
    """One row per (reading, device) at (L, T): energies, economy, kinetic energy through
    the double support, friction each impulsive reaction needs, the ankle impulses."""
    rows = []
    for reading, points in by_reading.items():
        alone, exo = _at(points, L, T, "none"), _at(points, L, T, "passive")
        for s in (alone, exo):
            ds = s.impulses
            rows.append(
                dict(
                    ankle_impulses=reading,
                    device=s.model.device,
                    W_ss_J=s.W_ss,
                    W_ds_J=s.W_ds,
                    W_J=s.W,
                    economy_pct=100 * (1 - exo.W / alone.W),
                    **{f"KE_{k}_J": ds.kinetic_energy[k] for k in KE_STAGES},
                    **{f"friction_{k}": v for k, v in ds.friction_needed().items()},
                    I5_minus_Nms=ds.impulses_minus[4],
                    I6_plus_Nms=ds.impulses_plus[5],
                )
            )
    return rows


def sweep_rows(by_reading: dict[str, list[SweepPoint]]):
    return [
        dict(
            ankle_impulses=reading,
            series=p.series,
            device=p.solution.model.device,
            L_m=p.solution.step_length,
            T_s=p.solution.step_period,
            W_ss_J=p.solution.W_ss,
            W_ds_J=p.solution.W_ds,
            W_J=p.solution.W,
        )
        for reading, points in by_reading.items()
        for p in points
    ]


def _fmt(v):
    """Two decimals; a value that rounds to zero prints 0.00 whatever its sign (round-off)."""
    if isinstance(v, float) and np.isfinite(v):
        text = f"{v:.2f}"
        return "0.00" if text == "-0.00" else text
    return "inf" if isinstance(v, float) else str(v)


def write(by_reading: dict[str, list[SweepPoint]], out: Path) -> list[Path]:
    """``ankle_impulses.md`` (the headline table and both sweeps), ``ankle_impulses.csv``
    (every point) and ``ankle_impulses.png``."""
    head, rows = headline_rows(by_reading), sweep_rows(by_reading)
    csv_path = write_csv(rows, out / "ankle_impulses.csv")
    L, T = ECONOMY_POINT
    lines = [
        f"# Ankle impulses of the double support: three readings (L = {L} m, T = {T} s)",
        "",
        "Kinetic energy (J) before and after each sub-phase; friction: |I_x| / I_y each impulsive "
        "reaction needs (inf: zero vertical impulse, nonzero horizontal).",
        "",
        "| ankle impulses | device | W_ss (J) | W_ds (J) | W (J) | economy (%) | KE before | after sub-phase 1 "
        "| after impact | after sub-phase 3 | friction I_r1^- | I_r2 | I_r2^+ | I5^- (N m s) | I6^+ (N m s) |",
        "|" + "---|" * 15,
    ]
    for r in head:
        cells = [
            r["ankle_impulses"],
            r["device"],
            r["W_ss_J"],
            r["W_ds_J"],
            r["W_J"],
            r["economy_pct"],
            *(r[f"KE_{k}_J"] for k in KE_STAGES),
            *(r[f"friction_{k}"] for k in REACTIONS),
            r["I5_minus_Nms"],
            r["I6_plus_Nms"],
        ]
        lines.append("| " + " | ".join(_fmt(c) for c in cells) + " |")
    for series, label in (("T", f"against T, L = {FIXED_LENGTH} m"), ("L", f"against L, T = {FIXED_PERIOD} s")):
        lines += [
            "",
            f"## W (J) {label}",
            "",
            "| "
            + ("T (s)" if series == "T" else "L (m)")
            + " | "
            + " | ".join(f"{a} {d}" for a in by_reading for d in ("alone", "exo"))
            + " | "
            + " | ".join(f"economy {a} (%)" for a in by_reading)
            + " |",
            "|" + "---|" * (1 + 3 * len(by_reading)),
        ]
        cop = [
            p.solution
            for p in by_reading[next(iter(by_reading))]
            if p.series == series and p.solution.model.device == "none"
        ]
        for s0 in cop:
            Ls, Ts = s0.step_length, s0.step_period
            Ws = {
                (a, d): _at([p for p in pts if p.series == series], Ls, Ts, d).W
                for a, pts in by_reading.items()
                for d in ("none", "passive")
            }
            x = Ts if series == "T" else Ls
            lines.append(
                f"| {x:.2f} | "
                + " | ".join(_fmt(Ws[a, d]) for a in by_reading for d in ("none", "passive"))
                + " | "
                + " | ".join(_fmt(100 * (1 - Ws[a, "passive"] / Ws[a, "none"])) for a in by_reading)
                + " |"
            )
    md_path = out / "ankle_impulses.md"
    md_path.write_text("\n".join(lines) + "\n")
    return [csv_path, md_path, figure(by_reading, out / "ankle_impulses.png")]


_COLORS = {"cop": "tab:red", "sole": "tab:green", "free": "tab:purple"}


def figure(by_reading: dict[str, list[SweepPoint]], path: Path) -> Path:
    """W against T and L, each reading a colour, alone dashed, with the exoskeleton solid."""
    fig = Figure(figsize=(11, 4.6))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, (series, attr, label) in zip(
        axes,
        (("T", "step_period", f"T (s), L = {FIXED_LENGTH} m"), ("L", "step_length", f"L (m), T = {FIXED_PERIOD} s")),
    ):
        for reading, points in by_reading.items():
            for device, ls, name in (("none", "--", "alone"), ("passive", "-", "with exoskeleton")):
                sols = [p.solution for p in points if p.series == series and p.solution.model.device == device]
                ax.plot(
                    [getattr(s, attr) for s in sols],
                    [s.W for s in sols],
                    ls,
                    marker="o",
                    ms=3,
                    color=_COLORS.get(reading, "k"),
                    label=f"{reading}, {name}",
                )
        ax.set_xlabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("W per step (J)")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=3, fontsize=8)
    fig.suptitle(
        "Where the joules come from: ankle impulses by the COP rule (22)/(29), COP anywhere under the sole, or free",
        fontsize=10,
    )
    return save_figure(fig, path, dpi=120, rect=(0, 0.1, 1, 1))
