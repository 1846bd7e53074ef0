"""Built-in parameter sets. ``paper_1to5.toml`` is the paper's 1:5 model, each value citing the
paper or marked as an assumption; it is the default every user scenario overlays."""

from __future__ import annotations

import tomllib
from importlib import resources


def default_dict() -> dict:
    """The default scenario (the paper's 1:5 setup) as a fresh two-level dict."""
    text = resources.files(__package__).joinpath("paper_1to5.toml").read_text()
    return tomllib.loads(text)


def default():
    """The default scenario as a validated :class:`~quiltroll.scenario.Scenario`."""
    from quiltroll.scenario import from_dict

    return from_dict(default_dict())
