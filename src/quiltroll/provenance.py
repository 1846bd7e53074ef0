"""Versions of quiltroll, Python and every declared dependency, for ``summary.json``."""

from __future__ import annotations

import importlib.metadata as md
import platform
import re


def versions() -> dict[str, str]:
    """``{"quiltroll": ..., "python": ..., "<dependency>": ...}`` for the installed distribution's
    declared (non-optional) requirements; ``"not installed"`` where one is missing."""
    out = {"quiltroll": _version("quiltroll"), "python": platform.python_version()}
    for req in md.requires("quiltroll") or []:
        if "extra ==" in req:
            continue
        name = re.split(r"[<>=!~ ;\[]", req, maxsplit=1)[0]
        out[name] = _version(name)
    return out


def _version(name: str) -> str:
    try:
        return md.version(name)
    except md.PackageNotFoundError:
        return "not installed"
