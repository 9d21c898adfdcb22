"""A study's outputs as files: its rows as CSV, its Markdown printed and written, its figures as
PNG (every study and report of ``baselines`` and ``train`` writes through these)."""

from __future__ import annotations

import csv
from pathlib import Path


def write_csv(rows: list[dict], path: Path, fields: list[str] | None = None) -> Path:
    """``rows`` (dicts) as a CSV file at ``path``, its columns ``fields`` (default: the first row's keys)."""
    path = Path(path)
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(fields or rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def publish(text: str, out, name: str) -> None:
    """Print a study's Markdown and, if ``out`` (a folder) is given, write it there as ``name``."""
    print(text)
    if out:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / name).write_text(text)


def save_figure(fig, path: Path, dpi: int = 110, rect=None) -> Path:
    """Lay out ``fig`` (within ``rect``, figure fractions, if given: room for a figure legend)
    and write it to ``path`` as a PNG at ``dpi``; a bare ``matplotlib.figure.Figure`` gets its Agg
    canvas here."""
    if type(fig.canvas).__name__ == "FigureCanvasBase":
        from matplotlib.backends.backend_agg import FigureCanvasAgg  # here: a CSV writer needs no matplotlib

        FigureCanvasAgg(fig)
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=dpi)
    return path
