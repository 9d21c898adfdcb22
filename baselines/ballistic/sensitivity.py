"""Which reading of Aoustin & Formalskii 2017 moves the headline economy (28 % at L = 0.5 m, T = 0.5 s)?

Each variant changes one reading of the text and solves both devices at the headline
point: inertia moments (Table 1: about the joint or central, link by link), payload
placement, the sign of the trunk inclination, and whether (44) also binds the
exoskeleton's knees. Each variant's economy is also given under the three readings of the
ankle impulses (``exo_envs.model.impulses.ANKLE_IMPULSES``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from exo_envs.model.gait import TRUNK_ANGLE
from exo_envs.model.impulses import ANKLE_IMPULSES
from exo_envs.model.parameters import build_model, human_parameters

from .solver import solve_gait, with_double_support

L, T = 0.5, 0.5


def _human(trunk_about: str, thigh_about: str):
    h = human_parameters("centroidal")
    return dataclasses.replace(
        h,
        trunk=dataclasses.replace(h.trunk, inertia_about=trunk_about),
        thigh=dataclasses.replace(h.thigh, inertia_about=thigh_about),
    )


VARIANTS = {
    "default (reading text, payload 40 kg at +0.1 m)": {},
    "reading centroidal (all moments central)": dict(human=_human("com", "com")),
    "trunk about hip, thigh central": dict(human=_human("joint", "com")),
    "thigh about hip, trunk central": dict(human=_human("com", "joint")),
    "payload at the hip (offset 0)": dict(payload_offset=0.0),
    "payload 0.1 m below the hip": dict(payload_offset=-0.1),
    "payload at the trunk's centre of mass (0.386 m)": dict(payload_offset=0.386),
    "payload 20 kg": dict(payload_mass=20.0),
    "no payload": dict(payload_mass=0.0),
    "trunk inclined backward (q5 = +3 deg)": dict(trunk_angle=-TRUNK_ANGLE),
    "(44) also binds the exoskeleton's knees": dict(knee_constraints=True),
}


def run_variant(spec: dict) -> dict:
    model_kwargs = {k: spec[k] for k in ("human", "payload_offset", "payload_mass") if k in spec}
    solve_kwargs = {k: spec[k] for k in ("trunk_angle", "knee_constraints") if k in spec}
    out = {}
    for device in ("none", "passive"):
        model = build_model(device, **model_kwargs)
        out[device] = solve_gait(L, T, model=model, **solve_kwargs)
    alone, exo = out["none"], out["passive"]
    economies, a, e = {}, alone, exo
    for reading in ANKLE_IMPULSES:  # each relaxed reading seeded by the stricter one's optimum
        if reading != "cop":
            a, e = (
                with_double_support(g, ankle_impulses=reading, knee_constraints=solve_kwargs.get("knee_constraints"))
                for g in (a, e)
            )
        economies[reading] = 1 - e.W / a.W if a.converged and e.converged else np.nan
    return {
        "economy_by_ankle_impulses": economies,
        "W_none": alone.W,
        "W_passive": exo.W,
        "W_ds_none": alone.W_ds,
        "W_ds_passive": exo.W_ds,
        "economy": 1 - exo.W / alone.W if alone.converged and exo.converged else np.nan,
        "converged": alone.converged and exo.converged,
    }


def run_study(progress=None) -> dict[str, dict]:
    results = {}
    for i, (name, spec) in enumerate(VARIANTS.items()):
        results[name] = run_variant(spec)
        if progress:
            progress(i + 1, len(VARIANTS), f"{name}: economy {100 * results[name]['economy']:.1f} %")
    return results


def markdown(results: dict[str, dict]) -> str:
    lines = [
        f"Energy economy 1 - W_passive / W_none at L = {L} m, T = {T} s (paper: about 28 %)",
        "",
        "| variant | W alone (J) | W exo (J) | W_ds alone (J) | W_ds exo (J) | economy (%) | "
        + " | ".join(f"economy, ankle {a} (%)" for a in ANKLE_IMPULSES[1:])
        + " |",
        "|" + "---|" * (6 + len(ANKLE_IMPULSES) - 1),
    ]
    for name, r in results.items():
        lines.append(
            f"| {name} | {r['W_none']:.1f} | {r['W_passive']:.1f} | {r['W_ds_none']:.1f} | "
            f"{r['W_ds_passive']:.1f} | {100 * r['economy']:.1f} | "
            + " | ".join(f"{100 * r['economy_by_ankle_impulses'][a]:.1f}" for a in ANKLE_IMPULSES[1:])
            + " |"
        )
    return "\n".join(lines) + "\n"
