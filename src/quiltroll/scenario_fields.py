"""The fields of a scenario's sections and of the operating conditions: their metadata (kind,
range, unit, choices) and the one check of a value against it (:func:`check_value`), which the
scenario's loader, the operating conditions and the web form's inline messages all use.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, field
from typing import Any

from quiltroll.errors import ScenarioError

AUTO = "auto"


def check_value(where: str, meta: dict, value: Any) -> Any:
    """``value`` checked against a field's metadata (kind, range, choices; :func:`_f` and the
    others below), converted (an int to float where a float is asked); a ScenarioError naming
    ``where`` and the allowed values otherwise. Scenarios and operating conditions both check
    their values here."""
    kind = meta["kind"]
    if kind == "choice":
        if value not in meta["choices"]:
            raise ScenarioError(where, f"must be one of {', '.join(map(repr, meta['choices']))}; got {value!r}")
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise ScenarioError(where, f"must be true or false; got {value!r}")
        return value
    if kind == "str":
        if not isinstance(value, str):
            raise ScenarioError(where, f"must be a string; got {value!r}")
        return value
    if meta.get("auto") and value == AUTO:
        return AUTO
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        extra = ' or "auto"' if meta.get("auto") else ""
        raise ScenarioError(where, f"must be a number{extra}; got {value!r}")
    if kind == "int":
        if not float(value).is_integer():
            raise ScenarioError(where, f"must be an integer; got {value!r}")
        value = int(value)
    else:
        value = float(value)
    lo, hi = meta["lo"], meta["hi"]
    bad = not math.isfinite(value)
    if lo is not None:
        bad |= value <= lo if meta["lo_open"] else value < lo
    if hi is not None:
        bad |= value >= hi if meta["hi_open"] else value > hi
    if bad:
        lb = "(" if meta["lo_open"] else "["
        rb = ")" if meta["hi_open"] else "]"
        rng = f"{lb}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{rb}"
        unit = f" {meta['unit']}" if meta.get("unit") else ""
        raise ScenarioError(where, f"must be in {rng}{unit}; got {value!r}")
    return value



def _f(lo=None, hi=None, *, lo_open=True, hi_open=False, unit="", auto=False, default=MISSING):
    """Metadata of a float field: allowed range ``(lo, hi]`` by default; ``auto`` also allows "auto"."""
    return field(default=default, metadata={"kind": "float", "lo": lo, "hi": hi, "lo_open": lo_open,
                                            "hi_open": hi_open, "unit": unit, "auto": auto})


def _i(lo, hi=None, *, auto=False):
    return field(metadata={"kind": "int", "lo": lo, "hi": hi, "lo_open": False, "hi_open": False, "auto": auto})


def _c(*choices):
    return field(metadata={"kind": "choice", "choices": choices})


def _s():
    return field(metadata={"kind": "str"})
