"""The house's rules, checked on the source: imports point down the layers only
(model -> gait -> sim -> task -> envs -> the package's wrappers and logs -> baselines -> train),
no module imports another's private names, and no import cycle exists."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAYERS = [
    "exo_envs.optional",  # the optional imports by extra: below everything that needs one
    "exo_envs.model",
    "exo_envs.gait",
    "exo_envs.sim",
    "exo_envs.task",
    "exo_envs.envs",
    "exo_envs",
    "baselines",
    "train",
    "benchmarks",
    "tests",
]
"""Lowest first; a module belongs to the first prefix it starts with, read from the most specific."""


def _modules() -> dict[str, Path]:
    out = {}
    for top in ("exo_envs", "baselines", "train", "benchmarks", "tests"):
        for path in (ROOT / top).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path):
    """(imported module, imported names) of every import statement, lazy ones included."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, ()
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            yield module, tuple(a.name for a in node.names)


def _layer(module: str) -> int:
    for i in sorted(range(len(LAYERS)), key=lambda i: -len(LAYERS[i])):
        if module == LAYERS[i] or module.startswith(LAYERS[i] + "."):
            return i
    return -1  # a third-party module


def _project_targets(module: str, names: tuple) -> list[str]:
    """The project's modules an import statement loads (a ``from package import module`` too)."""
    found = [module] if module in MODULES else []
    return found + [f"{module}.{n}" for n in names if f"{module}.{n}" in MODULES]


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_point_down_the_layers(name):
    own = _layer(name)
    for module, names in _imports(name, MODULES[name]):
        for target in _project_targets(module, names):
            assert _layer(target) <= own, f"{name} (layer {LAYERS[own]}) imports {target} from above"


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_private_name_crosses_a_module(name):
    for module, names in _imports(name, MODULES[name]):
        if module in MODULES and module != name:
            private = [n for n in names if n.startswith("_") and f"{module}.{n}" not in MODULES]
            assert not private, f"{name} imports private {private} from {module}"


def test_no_import_cycle():
    graph = {
        name: {t for m, ns in _imports(name, path) for t in _project_targets(m, ns)} - {name}
        for name, path in MODULES.items()
    }
    # a package's __init__ re-exporting its own submodules is not a cycle of the code's ideas
    for name in graph:
        graph[name] = {t for t in graph[name] if not t.startswith(name + ".")}
    state: dict[str, int] = {}

    def visit(node, stack):
        state[node] = 1
        for nxt in sorted(graph[node]):
            assert state.get(nxt) != 1, "import cycle: " + " -> ".join(stack[stack.index(nxt) :] + [node, nxt])
            if nxt not in state:
                visit(nxt, stack + [node])
        state[node] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [])


def test_papers_are_named_by_their_authors_and_seed_means_an_rng_seed():
    """The three papers are Aoustin & Formalskii 2017, Aoustin 2015 and Soliman et al., never
    by the numbers of their seed files, which would collide with RNG seeds."""
    pattern = re.compile(r"\bseeds?[ -]*\s*00[012]\b", re.IGNORECASE)
    texts = [
        p for top in ("exo_envs", "baselines", "train", "benchmarks", "tests", "docs") for p in (ROOT / top).rglob("*")
    ]
    texts += [ROOT / "README.md", ROOT / "CHANGELOG.md", ROOT / "Makefile", ROOT / "pyproject.toml"]
    found = [
        f"{p.relative_to(ROOT)}: {m.group()!r}"
        for p in texts
        if p.suffix in {".py", ".md", ".yaml", ".yml", ".toml", ""} and p.is_file()
        for m in pattern.finditer(p.read_text(errors="ignore"))
    ]
    assert not found, found


ENV_LIBRARY_REFUSES = ("ray", "argparse", "baselines", "train")
"""What the env library holds none of: the unit runner (Ray) and the command-line tools live in
the layers that use them (``baselines.studies.units``, ``baselines.cli``)."""


@pytest.mark.parametrize("name", sorted(n for n in MODULES if n == "exo_envs" or n.startswith("exo_envs.")))
def test_the_env_library_holds_envs_and_their_physics(name):
    imported = {module.split(".")[0] for module, _ in _imports(name, MODULES[name])}
    assert not imported & set(ENV_LIBRARY_REFUSES), f"{name} imports {sorted(imported & set(ENV_LIBRARY_REFUSES))}"


MAX_MODULE_LINES = 300
MAX_README_LINES = 200


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_is_over_300_lines(name):
    """A module a newcomer can read whole: split one that grows past this (by idea, not by count)."""
    lines = len(MODULES[name].read_text().splitlines())
    assert lines <= MAX_MODULE_LINES, f"{MODULES[name].relative_to(ROOT)} has {lines} lines"


def test_the_readme_is_a_front_door():
    lines = len((ROOT / "README.md").read_text().splitlines())
    assert lines <= MAX_README_LINES, f"README.md has {lines} lines (results and how-tos belong in docs/)"
