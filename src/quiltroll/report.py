"""Markdown reports: tables, embedded figures, resolved scenarios, software versions."""

from __future__ import annotations

import platform
from collections.abc import Sequence
from pathlib import Path

from quiltroll import atomic


def md_table(rows: Sequence[dict], columns: Sequence[tuple[str, str, str]]) -> str:
    """Markdown table; ``columns`` are ``(key, header, format)`` with a ``str.format`` spec."""
    head = "| " + " | ".join(h for _, h, _ in columns) + " |"
    sep = "|" + "|".join("---" for _ in columns) + "|"
    body = []
    for r in rows:
        cells = []
        for key, _, fmt in columns:
            v = r.get(key)
            cells.append("" if v is None else (format(v, fmt) if fmt else str(v)))
        body.append("| " + " | ".join(cells) + " |")
    return "\n".join([head, sep, *body])


def versions() -> str:
    """Software versions as a Markdown bullet list."""
    import matplotlib
    import mujoco
    import numpy
    import pandas
    import scipy

    from quiltroll import __version__

    items = {"quiltroll": __version__, "python": platform.python_version(), "mujoco": mujoco.__version__,
             "numpy": numpy.__version__, "scipy": scipy.__version__, "pandas": pandas.__version__,
             "matplotlib": matplotlib.__version__, "machine": f"{platform.machine()}, {platform.system()}"}
    return "\n".join(f"- {k}: {v}" for k, v in items.items())


def scenario_block(name: str, toml_text: str) -> str:
    """A collapsible block with a resolved scenario."""
    return f"<details><summary>scenario {name}</summary>\n\n```toml\n{toml_text}```\n\n</details>\n"


def write(path: str | Path, title: str, sections: Sequence[tuple[str, str]]) -> Path:
    """Write ``# title`` and ``## heading`` + text for each section; figures are linked relative."""
    parts = [f"# {title}\n"]
    for heading, text in sections:
        parts.append(f"## {heading}\n\n{text.rstrip()}\n")
    return atomic.write_text(path, "\n".join(parts))
