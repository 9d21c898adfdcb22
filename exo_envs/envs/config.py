"""Frozen, validated configurations behind the envs' kwargs: one home for each argument's
type, default, unit, meaning and valid range, from which the env docstrings' Arguments tables
are made.

    @dataclass(frozen=True)
    class MyConfig(EnvConfig):
        step_period: float = arg(0.5, "s", "T", within="(0, 2]", why="the BVP converges there")
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import operator
import re
from typing import Any, Callable

_COMPARISONS = {">": operator.gt, ">=": operator.ge, "<": operator.lt, "<=": operator.le}


def interval(spec: str) -> Callable[[float], bool]:
    """The test of a number against ``spec``: an interval such as ``"(0, 1]"`` or ``"[1, inf)"``,
    or a bound such as ``"> 0"`` or ``">= 0"``."""
    m = re.fullmatch(r"([\[(])\s*(\S+)\s*,\s*(\S+)\s*([\])])", spec.strip())
    if m:
        lo, hi = float(m[2]), float(m[3])
        low = operator.le if m[1] == "[" else operator.lt
        high = operator.le if m[4] == "]" else operator.lt
        return lambda v: low(lo, v) and high(v, hi)
    m = re.fullmatch(r"(>=|>|<=|<)\s*(\S+)", spec.strip())
    if not m:
        raise ValueError(f"not an interval: {spec!r}")
    op, bound = _COMPARISONS[m[1]], float(m[2])
    return lambda v: op(v, bound)


PYBULLET_TIME_STEP = dict(
    check=lambda v, c: 1e-5 <= v <= c.step_period / 50,
    valid="in [1e-5, step_period / 50] s",
    why="at least 50 physics steps per gait step; below 1e-5 s a step's history outgrows memory and time",
)
"""The range of a PyBullet time step."""
NOISE_MAX = dict(
    check=lambda v, c: c.reset_noise_scale <= v <= 1, valid="None or in [reset_noise_scale, 1]", optional=True
)
"""The range of the reset noise's upper bound under domain randomisation."""
STEP_PERIOD = dict(within="[0.3, 1]", why="the periodic BVP converges there at L = 0.5 m, human-like for 0.4-0.7 s")
"""The range of the step period T, s."""
STEP_LENGTH = dict(within="[0.3, 0.7]", why="the periodic BVP converges there, human-like, at T = 0.5 s")
"""The range of Aoustin & Formalskii 2017's step length L, m."""
PAYLOAD_MASS = dict(within="[0, 200]", why="the periodic BVP converges to 200 kg at L = T = 0.5 (1e7 kg: no gait)")
"""The range of Aoustin & Formalskii 2017's payload, kg."""
MAX_STEPS = dict(within="[1, 1e6]", whole=True, why="the progress k / max_steps is observed in float32")
"""The range of an episode's length in steps."""
WEIGHT = dict(within="[0, 1e9]", why="above, a step's energy (1e2 J) drowns in the reward's round-off")
"""The range of a reward weight in J."""
TERM_WEIGHTS = dict(within="[0, 1e3]", mapping=True, optional=True, valid="None, or names to numbers in [0, 1e3]")
"""Per-term multipliers of a penalty weight, by the term's name (the env checks the names)."""
IMPULSE_SCALE = dict(within="(0, 1e4]", why="one unit beyond 1e4 N m s throws every joint past the blow-up rate")
"""The range of the impulse per action unit, N m s."""


def spread(parameter: str, low: float, high: float) -> dict:
    """The range of model randomisation's relative spread s of the field ``parameter`` p:
    s in [0, 0.5] and p (1 +- s) within p's own range [low, high]."""

    def check(v, c):
        p = getattr(c, parameter)
        return 0 <= v <= 0.5 and low <= p * (1 - v) and p * (1 + v) <= high

    return dict(
        check=check,
        valid=f"in [0, 0.5], {parameter} x (1 +- it) in [{low}, {high}]",
    )


RANDOMISATION_KINDS = {
    "reset": "drawn at each reset",
    "step": "drawn during the episode",
    "model": "each episode's model drawn",
}
"""The kinds of domain randomisation a kwarg controls (:meth:`EnvConfig.randomisations`)."""

OPTIONAL_POSITIVE = dict(within="> 0", valid="None or > 0", optional=True)
"""A number that may be left unset (None)."""


def arg(
    default: Any,
    unit: str,
    meaning: str,
    *,
    choices: tuple | None = None,
    within: str | None = None,
    whole: bool = False,
    check: Callable[[Any, Any], bool] | None = None,
    valid: str = "",
    optional: bool = False,
    length: int | None = None,
    mapping: bool = False,
    why: str = "",
    randomises: str | None = None,
):
    """One argument: ``choices`` for a name among fixed options; for a number, ``within`` its
    interval (:func:`interval`), ``whole`` if it must be an integer, and ``check(value,
    config)`` for a range that depends on other fields (``valid`` says it in the error).
    ``length``: a vector of that many such numbers (each checked); ``mapping``: names to such
    numbers (a dict, kept as a sorted tuple of pairs: the config stays hashable). ``optional`` numbers may
    also be None; ``why`` gives the range's reason in the error. ``randomises``: the kind of
    domain randomisation the argument sets (:data:`RANDOMISATION_KINDS`), declared here once,
    so that evaluation strips it and ``tests/envs/test_randomisation.py`` finds the undeclared."""
    if randomises is not None and randomises not in RANDOMISATION_KINDS:
        raise ValueError(f"unknown randomisation kind {randomises!r}; valid: {', '.join(RANDOMISATION_KINDS)}")
    tests = []
    if within is not None:
        inside = interval(within)
        tests.append(lambda v, c: inside(v))
        valid = valid or (f"in {within}" if within[0] in "[(" else within) + (f" {unit}" if unit else "")
    if whole:
        tests.append(lambda v, c: float(v).is_integer())
        valid = "a whole number " + valid if valid else "a whole number"
    if check is not None:
        tests.append(check)
    full = (lambda v, c: all(t(v, c) for t in tests)) if tests else None
    return dataclasses.field(
        default=default,
        metadata={
            "unit": unit,
            "meaning": meaning,
            "choices": choices,
            "check": full,
            "valid": valid,
            "optional": optional,
            "length": length,
            "mapping": mapping,
            "why": why,
            "randomises": randomises,
        },
    )


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """Base of the env configurations. ``from_kwargs`` refuses unknown names (TypeError) and
    every value out of its range (ValueError naming the range); a number must be finite and real
    (a string such as '1e-4' is refused here rather than failing obscurely later)."""

    ENV_NAME = "env"

    @classmethod
    def for_env(cls, env, render_mode: str | None, **kwargs):
        """The config of ``kwargs``, after checking ``render_mode`` against the env's
        ``metadata["render_modes"]`` (the envs' constructors start here)."""
        modes = env.metadata["render_modes"]
        if render_mode not in (None, *modes):
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: None, " + ", ".join(map(repr, modes)))
        return cls.from_kwargs(**kwargs)

    @classmethod
    def from_kwargs(cls, **kwargs):
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(kwargs) - set(names))
        if unknown:
            raise TypeError(f"unknown kwarg(s) {unknown} for {cls.ENV_NAME}; valid: {', '.join(names)}")
        return cls(**kwargs)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value, meta = getattr(self, f.name), f.metadata
            if meta["choices"] is not None:
                self._check_choice(f, value, meta["choices"])
            elif meta["check"] is not None:
                if value is None and meta["optional"]:
                    continue
                if meta["mapping"]:
                    self._check_mapping(f, value)
                    continue
                if meta["length"] is None:
                    self._check_number(f, value, value)
                    continue
                if not isinstance(value, (list, tuple)) or len(value) != meta["length"]:
                    raise ValueError(f"{f.name} must be a list of {meta['length']} numbers, got {value!r}")
                for v in value:
                    self._check_number(f, v, value)
                object.__setattr__(self, f.name, tuple(float(v) for v in value))

    def _check_mapping(self, f, value) -> None:
        """Names (str) to numbers in ``f``'s range, given as a dict or as (name, number) pairs."""
        try:
            pairs = sorted(dict(value).items())
        except (TypeError, ValueError):
            raise ValueError(f"{f.name} must be a dict of names to numbers, got {value!r}") from None
        for name, v in pairs:
            if not isinstance(name, str):
                raise ValueError(f"{f.name}'s names must be strings, got {name!r}")
            self._check_number(f, v, value)
        object.__setattr__(self, f.name, tuple((name, float(v)) for name, v in pairs))

    def _check_number(self, f, v, value) -> None:
        """``v`` (``value`` itself, or one entry of it) finite, real and in ``f``'s range."""
        meta = f.metadata
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ValueError(f"{f.name} must be a finite number, got {value!r}")
        if not meta["check"](v, self):
            why = f" ({meta['why']})" if meta["why"] else ""
            raise ValueError(f"{f.name} must be {meta['valid']}{why}, got {value!r}")

    def _check_choice(self, f, value, choices) -> None:
        """A name among ``choices``; for a tuple field, a subset of them without repeats (one
        name alone is that name's tuple); for a boolean field, a bool, not 0 or 1."""
        if isinstance(f.default, tuple):
            value = (value,) if isinstance(value, str) else value
            if not isinstance(value, (list, tuple)):
                raise ValueError(
                    f"{f.name} must be a tuple of names among {', '.join(map(str, choices))}, got {value!r}"
                )
            bad = [v for v in value if v not in choices]
            if bad:
                raise ValueError(f"unknown {f.name} {bad}; valid: {', '.join(map(str, choices))}")
            if len(set(value)) != len(value):
                raise ValueError(f"{f.name} repeats a name: {tuple(value)}")
            object.__setattr__(self, f.name, tuple(value))
        elif all(isinstance(c, bool) for c in choices) and not isinstance(value, bool):
            raise ValueError(f"{f.name} must be True or False, got {value!r}")
        elif value not in choices:
            raise ValueError(
                f"unknown {f.name} {value!r}; valid: " + ", ".join(repr(c) if c is None else str(c) for c in choices)
            )

    @classmethod
    def randomisations(cls) -> dict[str, str]:
        """The kwargs that set domain randomisation, each with its kind
        (:data:`RANDOMISATION_KINDS`): what evaluation strips from a training's kwargs."""
        return {f.name: f.metadata["randomises"] for f in dataclasses.fields(cls) if f.metadata["randomises"]}

    @classmethod
    def document(cls, doc: str, render_modes: str) -> str:
        """``doc`` with its ``{arguments}`` placeholder replaced by the Arguments table, a
        ``render_mode`` row (``render_modes``, the valid values) included, indented as a section."""
        table = cls.arguments_table(extra=(("render_mode", "str", "None", "", render_modes),))
        return doc.replace("{arguments}", table.replace("\n", "\n    "))

    @classmethod
    def arguments_table(cls, extra: tuple = ()) -> str:
        """The Arguments table (reStructuredText simple table) of the fields, plus ``extra`` rows
        (name, type, default, unit, meaning) for arguments the config does not hold."""
        rows = [
            (
                f.name,
                f.type if isinstance(f.type, str) else f.type.__name__,
                repr(f.default),
                f.metadata["unit"],
                f.metadata["meaning"]
                + (
                    f" (randomisation: {RANDOMISATION_KINDS[f.metadata['randomises']]})"
                    if f.metadata["randomises"]
                    else ""
                ),
            )
            for f in dataclasses.fields(cls)
        ] + list(extra)
        head = ("name", "type", "default", "unit", "meaning")
        widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(5)]
        rule = "  ".join("=" * w for w in widths)
        line = lambda r: "  ".join(str(c).ljust(w) for c, w in zip(r, widths)).rstrip()  # noqa: E731
        return "\n".join([rule, line(head), rule, *map(line, rows), rule])
