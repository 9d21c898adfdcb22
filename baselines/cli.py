"""What every command-line tool of the project shares: argument types that refuse NaN and
numbers out of range (argparse then exits 2 with one line), and :func:`exit_on_error`, which
turns a bad input found later (a kwarg, a path, a file) into one line on stderr and exit 2."""

from __future__ import annotations

import argparse
import functools
import math
import sys
from typing import Callable

import gymnasium

from exo_envs.envs.config import interval

ERRORS = (ValueError, TypeError, OSError, gymnasium.error.Error)
"""The exceptions a bad input raises (an unknown env id is Gymnasium's ``Error``); any other is a
bug and keeps its traceback."""


class OneLineParser(argparse.ArgumentParser):
    """argparse with its errors on one line (``prog: error: ...``) and exit status 2."""

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def number(spec: str | None = None, whole: bool = False) -> Callable[[str], float]:
    """An argparse ``type``: a finite number within ``spec`` (:func:`exo_envs.envs.config.interval`,
    e.g. ``"> 0"``), an integer if ``whole``."""
    inside = interval(spec) if spec else (lambda v: True)

    def parse(text: str):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
        if whole and not value.is_integer():
            raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}")
        if not inside(value):
            raise argparse.ArgumentTypeError(f"must be {spec}, got {text!r}")
        return int(value) if whole else value

    parse.__name__ = "whole number" if whole else "number"  # argparse names the type in its errors
    return parse


def exit_on_error(prog: str):
    """Decorate a CLI's ``main(argv) -> int``: a bad input (:data:`ERRORS`) prints
    ``prog: error: ...`` on stderr and returns 2."""

    def wrap(main):
        @functools.wraps(main)
        def run(argv=None) -> int:
            try:
                return main(argv)
            except ERRORS as exc:
                print(f"{prog}: error: {exc}", file=sys.stderr)
                return 2

        return run

    return wrap
