"""MkDocs hook: a page's ``<!-- env-doc: module -->`` marker becomes that env module's
docstring as Markdown (sections as headings, the Arguments table from the env's config), so
the env pages and ``help(env)`` have one source; ``<!-- reproduced: DIR -->`` becomes the
reports ``make reproduce`` wrote under DIR (their figures named, not shown: they live in
DIR), or a line saying none were found."""

from __future__ import annotations

import importlib
import re
import textwrap
from pathlib import Path

MARKER = re.compile(r"<!-- env-doc: ([\w.]+) -->")
ROLE = re.compile(r":(?:class|func|meth|mod|data|attr):`~?([^`]+)`")
"""Sphinx roles (``:class:`x```) in the docstrings: Markdown shows them as code."""


def _rst_table(lines: list[str]) -> str:
    """A reStructuredText simple table (``EnvConfig.arguments_table``) as a Markdown table."""
    rule = next(line for line in lines if set(line.strip()) <= {"=", " "} and line.strip())
    spans, start = [], None
    for i, ch in enumerate(rule + " "):
        if ch == "=" and start is None:
            start = i
        elif ch != "=" and start is not None:
            spans.append((start, i))
            start = None
    spans[-1] = (spans[-1][0], None)  # the last column runs to the line's end
    rows = [[line[a:b].strip() for a, b in spans] for line in lines if line.strip() and line.strip()[0] != "="]
    out = ["| " + " | ".join(rows[0]) + " |", "|" + " --- |" * len(rows[0])]
    out += ["| " + " | ".join(f"`{c}`" if k in (0, 2) and c else c for k, c in enumerate(r)) + " |" for r in rows[1:]]
    return "\n".join(out)


def _paragraphs(text: str) -> str:
    """Each blank-line separated paragraph dedented on its own (no stray code blocks)."""
    return "\n\n".join(textwrap.dedent(p).strip("\n") for p in re.split(r"\n\s*\n", text) if p.strip())


def env_markdown(module: str) -> str:
    """The module docstring: its first paragraph, then each unindented title with its indented
    body as a section."""
    doc = importlib.import_module(module).__doc__
    lines = doc.strip("\n").split("\n")
    out, body, title = [], [], None

    def flush():
        text = textwrap.dedent("\n".join(body)).strip("\n").split("\n")
        rules = [i for i, line in enumerate(text) if line.strip() and set(line.strip()) <= {"=", " "}]
        parts = ["\n".join(text)]
        if len(rules) >= 2:  # a simple table between its first and last rule
            table = _rst_table(text[rules[0] : rules[-1] + 1])
            parts = ["\n".join(text[: rules[0]]), table, _paragraphs("\n".join(text[rules[-1] + 1 :]))]
        section = "\n\n".join(t.strip("\n") for t in parts if t.strip())
        out.append(section if title is None else f"## {title}\n\n{section}")

    for i, line in enumerate(lines):
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if line and not line.startswith(" ") and nxt.startswith("    ") and (title is not None or body):
            flush()
            title, body = line.strip(), []
        else:
            body.append(line)
    flush()
    return ROLE.sub(r"`\1`", "\n\n".join(out))


REPRODUCED = re.compile(r"<!-- reproduced: ([\w./-]+) -->")
IMAGE = re.compile(r"!\[([^\]]*)\]\(([^)]+)\)")
REPORTS = ("sweep", "sensitivity", "assist", "zmp", "report")
"""The folders of ``make reproduce``'s output, in the order it writes them."""


def reproduced_markdown(folder: str, root: Path) -> str:
    """Every ``*.md`` report under ``root/folder``'s report folders, headings moved down a
    level, images as their file names."""
    base = root / folder
    parts = []
    for name in REPORTS:
        for path in sorted((base / name).glob("*.md")) if (base / name).is_dir() else []:
            text = IMAGE.sub(lambda m: f"*(figure: `{folder}/{name}/{m.group(2)}`)*", path.read_text())
            text = re.sub(r"^(#+) ", r"#\1 ", text, flags=re.M)
            parts.append(f"## `{folder}/{name}/{path.name}`\n\n{text.strip()}")
    if not parts:
        return f"No reports under `{folder}/` yet: run `make reproduce` in the checkout, then `make docs`."
    return "\n\n".join(parts)


def on_page_markdown(markdown, page, config, files):
    markdown = MARKER.sub(lambda m: env_markdown(m.group(1)), markdown)
    root = Path(config["config_file_path"]).parent
    return REPRODUCED.sub(lambda m: reproduced_markdown(m.group(1), root), markdown)
