"""The docs site's hook: the reproduction page shows make reproduce's reports, or says how to
make them."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("docs_hooks", ROOT / "docs" / "hooks.py")
hooks = importlib.util.module_from_spec(spec)
spec.loader.exec_module(hooks)


def test_the_reproduction_page_shows_the_reports_with_their_figures_named(tmp_path):
    assert "run `make reproduce`" in hooks.reproduced_markdown("results", tmp_path)
    report = tmp_path / "results" / "assist" / "histogram.md"
    report.parent.mkdir(parents=True)
    report.write_text("# Aoustin 2015\n\n| a |\n| --- |\n\n![h](histogram.png)\n")
    text = hooks.reproduced_markdown("results", tmp_path)
    assert "## `results/assist/histogram.md`" in text and "\n## Aoustin 2015" in text  # one level down
    assert "*(figure: `results/assist/histogram.png`)*" in text and "![" not in text


def test_env_pages_come_from_the_env_docstrings():
    text = hooks.env_markdown("exo_envs.envs.assist_walk_v0")
    assert "## Arguments" in text and "| `branch` |" in text
