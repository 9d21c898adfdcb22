"""The optional dependencies, by extra: a core install (numpy, scipy, pin, numba, gymnasium,
matplotlib) runs the exact-engine envs and the solvers; PyBullet, training and logs each
have their extra (``pip install 'exo-gym[pybullet]'``; ``[all]`` has every one), and studies
on Ray theirs (``[studies]``)."""

from __future__ import annotations

import importlib
import importlib.util

EXTRAS = {
    "pybullet": "pybullet",
    "pybullet_data": "pybullet",
    "pybullet_utils": "pybullet",
    "torch": "train",
    "stable_baselines3": "train",
    "tensorboard": "train",
    "imageio": "train",
    "mcap": "logs",
    "foxglove": "logs",
    "ray": "studies",
}
"""The extra that installs each optional top-level module."""


def missing(module: str) -> ImportError:
    """The error for an absent optional ``module``: it names the extra that installs it."""
    extra = EXTRAS[module.split(".")[0]]
    return ImportError(
        f"{module} is not installed; it comes with exo-gym's '{extra}' extra: pip install 'exo-gym[{extra}]'",
        name=module,
    )


def installed(module: str) -> bool:
    """Whether ``module`` can be imported (without importing it)."""
    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:  # a finder that refuses it (as the core-install test does)
        return False


def require(module: str):
    """``import module``, or :func:`missing`'s ImportError naming its extra."""
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name is not None and exc.name.split(".")[0] == module.split(".")[0]:
            raise missing(module) from exc
        raise


def check_installed(*modules: str) -> None:
    """Raise :func:`missing`'s ImportError for the first of ``modules`` that is absent, without
    importing any (a package that needs them checks at its own import)."""
    for module in modules:
        if not installed(module):
            raise missing(module)
