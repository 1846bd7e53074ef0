"""Scenario files: the default, the built-in templates and a user's TOML overlaid on it, with its
``[conditions.NAME]`` tables.

Above :mod:`quiltroll.scenario` (the dataclasses and their checks) and :mod:`quiltroll.conditions`
(the operating conditions, overlays on a scenario): reading a file needs both, and neither needs
this module.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from quiltroll import conditions, presets
from quiltroll.errors import ScenarioError
from quiltroll.scenario import Scenario, from_dict, merge


def default() -> Scenario:
    """The default scenario (the paper's 1:5 setup, :data:`quiltroll.presets`), validated."""
    return from_dict(presets.default_dict())


def load(path: str | Path | None = None, overrides: dict | None = None) -> Scenario:
    """The default scenario, overlaid with the TOML file ``path`` (if any) and ``overrides``.

    The file's ``[conditions.NAME]`` tables (operating conditions, for ``quiltroll size``) are
    checked and set aside: :func:`load_conditions` returns them."""
    return _load(path, overrides)[0]


def load_conditions(path: str | Path | None = None, overrides: dict | None = None):
    """The scenario and its operating conditions: ``(Scenario, list[Condition])``, the file's
    ``[conditions.NAME]`` tables in their order (empty if it has none)."""
    return _load(path, overrides)


def _load(path, overrides):
    data = presets.default_dict()
    base_dir: Path = Path(".")
    conds = []
    if path is not None:
        p = Path(path)
        if not p.exists() and str(path) in presets.templates():
            p = Path(presets.templates()[str(path)])
        try:
            text = p.read_text()
        except FileNotFoundError:
            raise ScenarioError(str(p), "file not found") from None
        except OSError as exc:
            raise ScenarioError(str(p), f"cannot read: {exc.strerror}") from None
        except UnicodeDecodeError:
            raise ScenarioError(str(p), "is not a text file (UTF-8)") from None
        try:
            user = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ScenarioError(str(p), f"malformed TOML: {exc}") from None
        tables = user.pop("conditions", {})
        if not isinstance(tables, dict):
            raise ScenarioError("conditions", "must be tables [conditions.NAME]")
        conds = [conditions.from_table(str(name), table) for name, table in tables.items()]
        data = merge(data, user)
        base_dir = p.parent
    if overrides:
        data = merge(data, overrides)
    return from_dict(data, base_dir=base_dir), conds
