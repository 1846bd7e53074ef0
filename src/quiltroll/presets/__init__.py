"""Built-in parameter sets. ``paper_1to5.toml`` is the paper's 1:5 model, each value citing the
paper or marked as an assumption; it is the default every user scenario overlays. ``templates/``
holds full-scale greenhouses (overlays on it too), named on the command line by their name
(``quiltroll run liaoshen_60x8``)."""

from __future__ import annotations

import tomllib
from importlib import resources


def default_dict() -> dict:
    """The default scenario (the paper's 1:5 setup) as a fresh two-level dict."""
    text = resources.files(__package__).joinpath("paper_1to5.toml").read_text()
    return tomllib.loads(text)


def templates() -> dict[str, str]:
    """The built-in full-scale greenhouse templates: name -> the path of its TOML file."""
    folder = resources.files(__package__).joinpath("templates")
    return {p.name[:-5]: str(p) for p in folder.iterdir() if p.name.endswith(".toml")}
