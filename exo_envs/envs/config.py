"""Frozen, validated configurations behind the envs' kwargs: one home for each argument's
type, default, unit, meaning and valid range, from which the env docstrings' Arguments tables
are made.

    @dataclass(frozen=True)
    class MyConfig(EnvConfig):
        step_period: float = arg(0.5, "s", "T", check=lambda v, c: v > 0, valid="> 0 s")
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from typing import Any, Callable


def arg(default: Any, unit: str, meaning: str, *, choices: tuple | None = None,
        check: Callable[[Any, Any], bool] | None = None, valid: str = "", optional: bool = False):
    """One argument: ``choices`` for a name among fixed options; ``check(value, config)`` for a
    number (``valid`` says the range in the error); ``optional`` numbers may also be None."""
    return dataclasses.field(default=default, metadata={
        "unit": unit, "meaning": meaning, "choices": choices, "check": check, "valid": valid, "optional": optional})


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
                if isinstance(value, (list, tuple)) and isinstance(f.default, tuple):
                    bad = [v for v in value if v not in meta["choices"]]
                    if bad:
                        raise ValueError(f"unknown {f.name} {bad}; valid: {', '.join(map(str, meta['choices']))}")
                    object.__setattr__(self, f.name, tuple(value))
                elif value not in meta["choices"]:
                    raise ValueError(f"unknown {f.name} {value!r}; valid: "
                                     + ", ".join(repr(c) if c is None else str(c) for c in meta["choices"]))
            elif meta["check"] is not None:
                if value is None and meta["optional"]:
                    continue
                if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
                    raise ValueError(f"{f.name} must be a finite number, got {value!r}")
                if not meta["check"](value, self):
                    raise ValueError(f"{f.name} must be {meta['valid']}, got {value!r}")

    @classmethod
    def arguments_table(cls, extra: tuple = ()) -> str:
        """The Arguments table (reStructuredText simple table) of the fields, plus ``extra`` rows
        (name, type, default, unit, meaning) for arguments the config does not hold."""
        rows = [(f.name, f.type if isinstance(f.type, str) else f.type.__name__, repr(f.default),
                 f.metadata["unit"], f.metadata["meaning"]) for f in dataclasses.fields(cls)] + list(extra)
        head = ("name", "type", "default", "unit", "meaning")
        widths = [max(len(str(r[i])) for r in rows + [head]) for i in range(5)]
        rule = "  ".join("=" * w for w in widths)
        line = lambda r: "  ".join(str(c).ljust(w) for c, w in zip(r, widths)).rstrip()  # noqa: E731
        return "\n".join([rule, line(head), rule, *map(line, rows), rule])
