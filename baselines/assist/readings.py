"""What the readings of Aoustin 2015 move: each choice the paper leaves open swept to both ends of a
plausible range, one at a time, and its effect on the knees-only optimum of (19), W^b and W^ad,
as a table and a tornado chart (``python -m baselines.assist sensitivity``).

Each reading's range is ours (the paper prints neither the value nor a range):

- the device knee's flexion on a straight human leg (the device legs' length reading, DESIGN.md);
- the trunk's angle at the boundary configuration;
- the foot's mass, its central moment and its centre of mass (Table 1's shoe and foot as one body);
- how the device leg's 5 kg split between its upper and lower links;
- the seat's mass.

Every root is checked over the whole step (:func:`exo_envs.gait.checks.physically_possible`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baselines.studies.tables import save_figure, write_csv
from exo_envs.gait.assist import AssistBVP, AssistMotion, periodic_assist_step
from exo_envs.gait.checks import assist_checks
from exo_envs.model.assist import AssistParameters, AssistTree
from exo_envs.model.gait import TRUNK_ANGLE

from .branches import PAPER_KNEES_TOTAL
from .solver import solve_assist


@dataclass(frozen=True)
class Reading:
    """One unprinted choice: its name and unit, the value read, the two ends of its range, and
    how a value enters the model (parameters, trunk angle at the boundary in rad)."""

    name: str
    unit: str
    read: float
    low: float
    high: float
    apply: Callable[[AssistParameters, float], tuple[AssistParameters, float]]


def _foot(field: str, of_value: Callable[[float], float]):
    """A reading of one field of the foot (Table 1's ``Foot``)."""

    def apply(p, v):
        return p.replace(foot=dataclasses.replace(p.foot, **{field: of_value(v)})), TRUNK_ANGLE

    return apply


def _split(p, upper):
    """The device leg's mass, its upper link ``upper`` kg, the rest in the lower."""
    legs = p.upper_leg.mass + p.lower_leg.mass
    upper_leg, lower_leg = (
        dataclasses.replace(p.upper_leg, mass=upper),
        dataclasses.replace(p.lower_leg, mass=legs - upper),
    )
    return p.replace(upper_leg=upper_leg, lower_leg=lower_leg), TRUNK_ANGLE


def _seat(p, mass):
    return p.replace(seat=dataclasses.replace(p.seat, mass=mass)), TRUNK_ANGLE


_P = AssistParameters()
READINGS = (
    Reading("device knee flexion on a straight leg", "deg", 15.0, 14.0, 30.0,
            lambda p, v: (p.replace(device_knee_flexion=float(np.deg2rad(v))), TRUNK_ANGLE)),
    Reading("trunk angle at the boundary", "deg", -3.0, -4.0, -2.0, lambda p, v: (p, float(np.deg2rad(v)))),
    Reading("foot mass", "x Table 1", 1.0, 0.5, 1.5, _foot("mass", lambda v: v * _P.foot.mass)),
    Reading("foot central moment", "x Table 1", 1.0, 0.5, 2.0, _foot("inertia", lambda v: v * _P.foot.inertia)),
    Reading("foot centre of mass ahead of the ankle", "mm", 13.5, 0.0, 27.0, _foot("com_forward", lambda v: v / 1e3)),
    Reading("foot centre of mass over the sole", "mm", 32.1, 16.0, 48.0, _foot("com_height", lambda v: v / 1e3)),
    Reading("device upper leg's share of the leg's 5 kg", "kg", 3.0, 2.0, 4.0, _split),
    Reading("seat mass", "kg", 2.0, 1.0, 3.0, _seat),
)  # fmt: skip
"""The readings swept, Table 1's or DESIGN.md's value in the middle."""


CONTINUATION_STEPS = 8
"""Steps of the continuation from the value read to a range's end."""


def continued_step(reading: Reading, value: float, branch: str) -> tuple[AssistParameters, float, AssistMotion]:
    """The ballistic step under ``reading`` at ``value``, by continuation of the ``branch``
    root from the value read (Newton warm-started at each of :data:`CONTINUATION_STEPS`
    steps): the parameters, the trunk angle and the step. Raises ``ValueError`` where the
    branch is lost (no converged root on it) or the boundary configuration does not exist."""
    params, trunk = reading.apply(AssistParameters(), reading.read)
    motion = periodic_assist_step(params, trunk_angle=trunk, branch=branch)
    for v in np.linspace(reading.read, value, CONTINUATION_STEPS + 1)[1:]:
        params, trunk = reading.apply(AssistParameters(), float(v))
        motion = AssistBVP(params, trunk_angle=trunk).solve(warm_start=motion, branch=branch)
        if not motion.converged:
            why = (
                f"residual {motion.residual:.1e}"
                if motion.residual > 1e-8
                else ("its leg tip under the ground" if motion.branch == branch else f"it turns {motion.branch}")
            )
            raise ValueError(f"the {branch} root is lost at {v:.3g} {reading.unit} ({why})")
    return params, trunk, motion


def evaluate(reading: Reading, value: float, branch: str) -> dict:
    """The knees-only optimum of (19) and the unassisted W^b under ``reading`` at ``value``, and
    whether its root is physically possible (a row; ``error`` says why there is none)."""
    row = {"reading": reading.name, "unit": reading.unit, "value": value}
    try:
        params, trunk, motion = continued_step(reading, value, branch)
    except ValueError as exc:  # no boundary configuration, or the branch lost
        return row | {"error": str(exc)}
    none = solve_assist("none", "human", params, branch=branch, trunk_angle=trunk, motion=motion)
    knees = solve_assist("knees", "total", params, starts=[none.u], branch=branch, trunk_angle=trunk, motion=motion)
    possible = assist_checks(AssistTree.from_parameters(params), knees.motion)["physically_possible"]
    return row | {"W_b_none": none.W_b, "W_b": knees.W_b, "W_ad": knees.W_ad, "possible": possible.ok,
                  "violation": possible.value, "error": ""}  # fmt: skip


def study(branch: str, out: Path, progress=print) -> list[dict]:
    """Every reading at both ends of its range, and the readings as read (the first row): the
    rows, written to ``readings.csv``, ``sensitivity.md``
    and the tornado chart ``readings_tornado.png`` in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    rows = [{**evaluate(READINGS[0], READINGS[0].read, branch), "reading": "as read", "unit": "", "value": np.nan}]
    progress(_line(rows[0]))
    for reading in READINGS:
        for value in (reading.low, reading.high):
            rows.append(evaluate(reading, value, branch))
            progress(_line(rows[-1]))
    write_csv(rows, out / "readings.csv")
    figure = tornado_figure(rows, out / "readings_tornado.png")
    near = [r for r in rows if not r["error"] and _within(r, 0.10)]
    possible = [r for r in rows if not r["error"] and r["possible"]]
    text = [
        f"# Aoustin 2015: what the readings move (L = 0.45 m, T = 0.5 s, {branch} branch)",
        "",
        "Knees only, minimising (19); one reading changed at a time. The paper: "
        f"W^b = {PAPER_KNEES_TOTAL[0]} J, W^ad = {PAPER_KNEES_TOTAL[1]} J.",
        "",
        "| reading | value | unassisted W^b (J) | knees (19): W^b (J) | W^ad (J) | W (J) "
        "| physically possible (violation) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | --- |",
        *(_line(r) for r in rows),
        "",
        f"Physically possible roots: {len(possible)} of {sum(not r['error'] for r in rows)}. Within 10 % of the "
        f"paper's W^b and W^ad together: {len(near)}" + (f" ({', '.join(_label(r) for r in near)})." if near else "."),
        "",
        f"![tornado]({figure.name})",
    ]
    (out / "sensitivity.md").write_text("\n".join(text) + "\n")
    return rows


def _within(row: dict, share: float) -> bool:
    return all(abs(row[k] / paper - 1) <= share for k, paper in zip(("W_b", "W_ad"), PAPER_KNEES_TOTAL))


def _label(row: dict) -> str:
    return row["reading"] if row["reading"] == "as read" else f"{row['reading']} {row['value']:g} {row['unit']}"


def _line(row: dict) -> str:
    value = "-" if row["reading"] == "as read" else f"{row['value']:g} {row['unit']}"
    if row["error"]:
        return f"| {row['reading']} | {value} | {row['error']} | | | | |"
    possible = f"{'yes' if row['possible'] else 'no'} ({row['violation']:.1f} deg + mm)"
    works = f"{row['W_b_none']:.3f} | {row['W_b']:.3f} | {row['W_ad']:.3f} | {row['W_b'] + row['W_ad']:.3f}"
    return f"| {row['reading']} | {value} | {works} | {possible} |"


def tornado_figure(rows: list[dict], path: Path) -> Path:
    """W^b and W^ad of the knees-only (19) optimum at each reading's ends, as bars from the value
    read (the low end below, the high end above), the readings that move them most on top; the
    paper's values as lines."""
    fig = Figure(figsize=(11, 0.55 * len(READINGS) + 1.8))
    by = {(r["reading"], r["value"]): r for r in rows}
    base = rows[0]

    def moved(reading, key):
        ends = [by[(reading.name, v)] for v in (reading.low, reading.high)]
        return [abs(e[key] - base[key]) for e in ends if not e["error"]] or [0.0]

    order = sorted(READINGS, key=lambda r: max(moved(r, "W_b")) / base["W_b"] + max(moved(r, "W_ad")) / base["W_ad"])
    axes = [fig.add_subplot(1, 2, 1)]
    axes.append(fig.add_subplot(1, 2, 2, sharey=axes[0]))
    for ax, key, paper in zip(axes, ("W_b", "W_ad"), PAPER_KNEES_TOTAL):
        for i, reading in enumerate(order):
            for value, offset, color in ((reading.low, -0.2, "tab:blue"), (reading.high, 0.2, "tab:orange")):
                end = by[(reading.name, value)]
                if end["error"]:
                    ax.text(base[key], i + offset, f" {value:g}: root lost", va="center", fontsize=7, color="tab:red")
                    continue
                hatch = "" if end["possible"] else "//"
                ax.barh(i + offset, end[key] - base[key], left=base[key], height=0.38, color=color, hatch=hatch)
                ax.text(end[key], i + offset, f" {value:g} ", va="center", fontsize=7,
                        ha="left" if end[key] >= base[key] else "right")  # fmt: skip
        ax.axvline(base[key], color="k", lw=1, label=f"as read, {base[key]:.2f} J")
        ax.axvline(paper, color="tab:red", ls="--", lw=1.2, label=f"the paper, {paper} J")
        ax.set_xlabel(f"knees only, (19): {'W^b' if key == 'W_b' else 'W^ad'} (J)")
        ax.legend(fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, frameon=False)
        ax.grid(axis="x", alpha=0.3)
    axes[0].set_yticks(range(len(order)), [f"{r.name} ({r.unit}; read {r.read:g})" for r in order], fontsize=7)
    axes[1].tick_params(labelleft=False)
    fig.suptitle("Aoustin 2015, one reading at a time: blue its low end, orange its high end; "
                 "hatched: not physically possible (every root here)", fontsize=9)  # fmt: skip
    fig.subplots_adjust(left=0.3, right=0.98, wspace=0.06, top=0.86, bottom=0.11)
    return save_figure(fig, path)
