"""The scenario editor's fields, built from the scenario dataclasses' metadata (no UI here).

Each :class:`FieldSpec` carries what the form shows: the TOML section and key, its kind (number,
choice, switch, text), unit, allowed range (written as the CLI's error message writes it) and the
help note, taken from the comment beside the key in the paper 1:5 preset. Text typed into a
number box is parsed as the TOML would give it (:func:`parse_text`) and checked by the very
function the CLI's loader uses (:func:`quiltroll.scenario.check_field`), so the form's inline
message is the CLI's message.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, fields
from importlib import resources
from typing import Any

from quiltroll import presets, scenario, scenario_io
from quiltroll.errors import ScenarioError

UPLOADED_CSV = "profile.csv"
"""Name ``greenhouse.profile_csv`` takes once a roof profile CSV is uploaded (beside the scenario
in the session's folder and in the run folder): the browser never names a server path."""

_SUFFIX_UNITS = (("_kg_m3", "kg/m^3"), ("_kg_m2", "kg/m^2"), ("_kgm2", "kg m^2"), ("_Nms_rad", "N m s/rad"),
                 ("_Nm_rad", "N m/rad"), ("_Nm_A", "N m/A"), ("_Nms", "N m s/rad"), ("_Nm", "N m"),
                 ("_deg_s", "deg/s"), ("_per_m_s", "1/(m s)"), ("_per_m", "1/m"), ("_deg", "deg"),
                 ("_Pa", "Pa"), ("_kg", "kg"), ("_m", "m"), ("_s", "s"), ("_W", "W"), ("_A", "A"))


@dataclass(frozen=True)
class FieldSpec:
    section: str
    key: str
    kind: str  # "float", "int", "choice", "bool", "str"
    unit: str
    allowed: str  # e.g. "[0.005, 0.5] m", "one of 'arc', 'points'"
    note: str
    choices: tuple = ()
    auto: bool = False

    @property
    def name(self) -> str:
        return f"{self.section}.{self.key}"

    @property
    def help(self) -> str:
        """The tooltip: allowed values, then the preset's note."""
        return f"allowed: {self.allowed}" + (f". {self.note}" if self.note else "")


def unit_of(key: str, meta: dict) -> str:
    """The field's unit: its metadata's, else from the key's suffix (``_m`` -> m), else '-'."""
    if meta.get("unit"):
        return meta["unit"]
    for suffix, unit in _SUFFIX_UNITS:
        if key.endswith(suffix):
            return unit
    return "-"


def allowed_text(meta: dict, unit: str) -> str:
    """The allowed values of a field, in the notation of the CLI's range message."""
    kind = meta["kind"]
    if kind == "choice":
        return "one of " + ", ".join(map(repr, meta["choices"]))
    if kind == "bool":
        return "true or false"
    if kind == "str":
        return "a string"
    lo, hi = meta["lo"], meta["hi"]
    lb = "(" if meta["lo_open"] else "["
    rb = ")" if meta["hi_open"] else "]"
    text = f"{lb}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{rb}"
    if unit != "-":
        text += f" {unit}"
    if kind == "int":
        text = "an integer in " + text
    if meta.get("auto"):
        text += ' or "auto"'
    return text


def preset_notes(text: str | None = None) -> dict[str, str]:
    """``section.key`` -> the comment beside it in the preset TOML (with its continuation lines)."""
    if text is None:
        text = resources.files(presets).joinpath("paper_1to5.toml").read_text()
    notes: dict[str, str] = {}
    section, last = "", None
    for line in text.splitlines():
        m = re.match(r"\s*\[([A-Za-z_]+)\]", line)
        if m:
            section, last = m.group(1), None
            continue
        m = re.match(r"\s*([A-Za-z_0-9]+)\s*=[^#]*(?:#\s*(.*))?$", line)
        if m and section:
            last = f"{section}.{m.group(1)}"
            notes[last] = (m.group(2) or "").strip()
            continue
        m = re.match(r"\s+#\s*(.*)$", line)
        if m and last is not None:  # an indented comment goes on the note above
            notes[last] = (notes[last] + " " + m.group(1).strip()).strip()
        elif not line.strip():
            last = None
    return notes


def specs() -> list[FieldSpec]:
    """Every scenario field in the TOML's order of sections and keys."""
    notes = preset_notes()
    out = []
    for sec, cls in scenario.SECTIONS.items():
        for f in fields(cls):
            meta = f.metadata
            unit = unit_of(f.name, meta) if meta["kind"] in ("float", "int") else "-"
            out.append(FieldSpec(sec, f.name, meta["kind"], unit, allowed_text(meta, unit),
                                 notes.get(f"{sec}.{f.name}", ""), tuple(meta.get("choices", ())),
                                 bool(meta.get("auto"))))
    return out


def to_text(value: Any) -> str:
    """A number box's text for a scenario value (``repr`` keeps every digit)."""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def parse_text(text: str) -> Any:
    """What a TOML value typed into a number box would be: an int, a float, or the text itself
    (``auto``, or a wrong value that the check then names)."""
    t = str(text).strip()
    if t.startswith('"') and t.endswith('"') and len(t) >= 2:
        t = t[1:-1]
    for conv in (int, float):
        try:
            return conv(t)
        except ValueError:
            continue
    return t


def check(spec: FieldSpec, value: Any) -> str | None:
    """The CLI's message for this field's value alone (``quilt.thickness_m: must be in ...``), or None."""
    try:
        scenario.check_field(spec.section, spec.key, value)
    except ScenarioError as exc:
        return str(exc)
    return None


def template_names() -> list[str]:
    """Templates the editor offers: the paper 1:5 default first, then the full-scale greenhouses."""
    return [PAPER] + sorted(presets.templates())


PAPER = "paper 1:5 (default)"


def template_dict(name: str) -> dict:
    """The fully resolved scenario dict of template ``name`` (one of :func:`template_names`)."""
    if name == PAPER:
        return scenario_io.default().to_dict()
    known = presets.templates()
    if name not in known:
        raise ScenarioError("template", f"must be one of {', '.join(template_names())}; got {name!r}")
    return scenario_io.load(known[name]).to_dict()
