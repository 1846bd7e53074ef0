"""The first page's greenhouse: a full-scale template with the few numbers a grower knows changed
(length, the front roof's run and ridge height, the quilt's thickness and mass), turned into a
complete scenario (no UI here).

What follows from those numbers follows the template's own rules (docs/assumptions.md,
"Full-scale templates"): the quilt is as wide as the house is long and covers the front roof's arc
plus the template's length on the ground; its rows keep the template's mean row length; the
shaft's mass is the template's tube per metre times the house's length. Everything else (drive
speed, tube, machine, numerics) is the template's.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from quiltroll import geometry, scenario
from quiltroll.errors import ScenarioError
from quiltroll.web import fields


@dataclass(frozen=True)
class House:
    """The first page's inputs, SI [m, kg/m^2]; shown as m, m, m, cm and kg/m^2."""

    template: str
    length_m: float
    """Greenhouse length along the ridge = the quilt's width and the shaft's length [m]."""
    span_m: float
    """Horizontal run of the front roof, foot to ridge [m]."""
    ridge_height_m: float
    thickness_m: float
    """Quilt thickness [m]."""
    areal_density_kg_m2: float
    """Quilt mass per area, dry [kg/m^2]."""


INPUTS = (("length_m", "greenhouse length (along the ridge)", "greenhouse.length_m"),
          ("span_m", "front roof, horizontal run", "greenhouse.span_m"),
          ("ridge_height_m", "ridge height", "greenhouse.ridge_height_m"),
          ("thickness_m", "quilt thickness", "quilt.thickness_m"),
          ("areal_density_kg_m2", "quilt mass", None))
"""The inputs: :class:`House` field, words, and the scenario field whose bounds, display unit and
exact conversion (the editor's :class:`~quiltroll.web.fields.FieldSpec`) it has; the quilt's mass
is no field (its density times its thickness): any number over 0, in kg/m^2."""

MASS_UNIT = "kg/m^2"

FIELD_OF = {"greenhouse.length_m": "length_m", "quilt.width_m": "length_m", "shaft.mass_kg": "length_m",
            "greenhouse.span_m": "span_m", "quilt.length_m": "span_m", "quilt.rows": "span_m",
            "greenhouse.ridge_height_m": "ridge_height_m", "greenhouse.ridge_slope_deg": "ridge_height_m",
            "quilt.thickness_m": "thickness_m", "quilt.density_kg_m3": "areal_density_kg_m2"}
"""Which input a scenario field's error belongs to."""


@functools.cache
def _specs() -> dict[str, fields.FieldSpec]:
    return {s.name: s for s in fields.specs()}


def _spec(key: str) -> fields.FieldSpec | None:
    name = next(n for k, _, n in INPUTS if k == key)
    return None if name is None else _specs()[name]


def words(key: str) -> str:
    return next(w for k, w, _ in INPUTS if k == key)


def unit(key: str) -> str:
    """The display unit of input ``key`` (its scenario field's, as the editor shows it)."""
    spec = _spec(key)
    return MASS_UNIT if spec is None else spec.unit


def allowed(key: str) -> str:
    """The allowed values of input ``key`` in words and its display unit, as the editor says them
    (``> 0 and at most 500 m``)."""
    spec = _spec(key)
    return f"> 0 {MASS_UNIT}" if spec is None else spec.allowed


def text(key: str, value: float) -> str:
    """SI ``value`` of input ``key`` as its box shows it (exactly: ``0.015`` m is ``1.5`` cm)."""
    spec = _spec(key)
    return fields.shown(value, 0 if spec is None else spec.exp)


def value(key: str, typed: str) -> float:
    """The SI value of ``typed`` in input ``key``'s box (exactly, as the editor converts); a text
    that is no number raises :class:`HouseError` on that input."""
    spec = _spec(key)
    v = fields.parse_text(typed) if spec is None else fields.from_text(typed, spec)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        exc = HouseError(ScenarioError(words(key), f"must be a number; got {typed!r}"))
        exc.input, exc.text = key, f"{words(key)}: must be a number, {allowed(key)}; got {typed.strip()!r}"
        raise exc
    return float(v)


class HouseError(ScenarioError):
    """A :class:`ScenarioError` of the first page: ``input`` names the :data:`INPUTS` field at fault
    (None: the scenario as a whole); ``text`` says it in the input's words and display unit."""

    def __init__(self, exc: ScenarioError, at=None):
        super().__init__(exc.field, exc.allowed)
        self.input = FIELD_OF.get(exc.field)
        self.text = str(exc)
        if self.input is not None and at is not None:
            self.text = f"{words(self.input)}: must be {allowed(self.input)}; got {_got(self.input, at)}"


def _got(key: str, v) -> str:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        return repr(v)
    return f"{text(key, v)} {unit(key)}"


def templates() -> list[str]:
    """The full-scale templates the first page offers (the 1:5 model is the editor's)."""
    return [n for n in fields.template_names() if n != fields.PAPER]


def of_template(name: str) -> House:
    """The inputs as template ``name`` has them."""
    d = fields.template_dict(name)
    gh, q = d["greenhouse"], d["quilt"]
    return House(name, gh["length_m"], gh["span_m"], gh["ridge_height_m"], q["thickness_m"],
                 q["density_kg_m3"] * q["thickness_m"])


def _front_arc_m(gh: dict) -> float:
    return geometry.fit_arc(gh["span_m"], gh["ridge_height_m"], math.radians(gh["ridge_slope_deg"])).length_m


def scenario_dict(h: House) -> dict:
    """The complete scenario dict of ``h`` (the template's, with ``h``'s numbers and what follows
    from them); a value out of range raises :class:`HouseError` naming the input."""
    d = fields.template_dict(h.template)
    gh, q, shaft = d["greenhouse"], d["quilt"], d["shaft"]
    at = None
    try:
        on_ground_m = q["length_m"] - _front_arc_m(gh)
        row_m = q["length_m"] / q["rows"]
        per_m = shaft["mass_kg"] / gh["length_m"]
        for key, _, name in INPUTS[:4]:
            at = getattr(h, key)
            scenario.check_field(*name.split("."), at)
        at = None
        for key in ("length_m", "span_m", "ridge_height_m"):
            gh[key] = float(getattr(h, key))
        at = h.areal_density_kg_m2
        if not (isinstance(at, (int, float)) and math.isfinite(at) and at > 0):
            raise ScenarioError("quilt.density_kg_m3", f"must be > 0 {MASS_UNIT}; got {at!r}")
        at = None  # what fails from here on is the whole scenario's (an arc, a density), said as it is
        q["width_m"] = gh["length_m"]
        q["thickness_m"] = float(h.thickness_m)
        # to 6 digits, as a person would type it (2 kg/m^2 on 3 cm: 66.6667, not 66.66666666666667)
        q["density_kg_m3"] = float(f"{h.areal_density_kg_m2 / h.thickness_m:.6g}")
        q["length_m"] = round(_front_arc_m(gh) + on_ground_m, 3)
        # the template's mean row length, but no fragment shorter than its shape allows at this
        # thickness (a thicker quilt takes fewer, longer rows)
        shortest = scenario.MIN_ROW_PER_THICKNESS[q.get("fragment_shape", "box")] * q["thickness_m"]
        q["rows"] = max(2, min(round(q["length_m"] / row_m), int(q["length_m"] / shortest + 1e-9)))
        shaft["mass_kg"] = round(per_m * gh["length_m"], 1)
        scenario.from_dict(d)
    except ScenarioError as exc:
        raise _in_words(HouseError(exc, at), h) from None
    return d


def _in_words(err: HouseError, h: House) -> HouseError:
    """``err`` said in the inputs' words and units where a whole-scenario field stands for one of
    them: the quilt's density is its mass over its thickness, the ridge's slope is the template's
    and must stay below the roof's chord."""
    mass = h.areal_density_kg_m2
    if (err.field == "quilt.density_kg_m3" and err.input == "areal_density_kg_m2" and isinstance(mass, (int, float))
            and math.isfinite(mass) and mass > 0):  # over the density's top (the bottom is said as it is)
        most = _specs()["quilt.density_kg_m3"].meta["hi"] * h.thickness_m
        err.text = (f"{words('areal_density_kg_m2')}: at most {most:.4g} {MASS_UNIT} for a "
                    f"{text('thickness_m', h.thickness_m)} {unit('thickness_m')} quilt; got "
                    f"{h.areal_density_kg_m2:.4g} {MASS_UNIT}")
    elif err.field == "greenhouse.ridge_slope_deg" and err.input == "ridge_height_m":
        slope = math.radians(fields.template_dict(h.template)["greenhouse"]["ridge_slope_deg"])
        # the arc is convex while the ridge's slope stays below the chord's, atan(H / W), and its
        # foot below 90 deg: 2 atan(H / W) - slope < 90 deg (geometry.fit_arc)
        least, most = h.span_m * math.tan(slope), h.span_m * math.tan((math.pi / 2 + slope) / 2)
        bound = f"more than {least:.3g} m" if h.ridge_height_m <= least else f"less than {most:.3g} m"
        err.text = (f"{words('ridge_height_m')}: must be {bound} for a {h.span_m:g} m front roof (the template's "
                    f"roof leaves the ridge at {math.degrees(slope):g} deg); got {h.ridge_height_m:g} m")
    return err


def label(h: House) -> str:
    """A job's default label: the template and the numbers changed from it."""
    base = of_template(h.template)
    changed = [f"{words(key).split(' (')[0]} {text(key, getattr(h, key))} {unit(key)}" for key, _, _ in INPUTS
               if not math.isclose(getattr(h, key), getattr(base, key), rel_tol=1e-9)]
    return h.template + (f" ({', '.join(changed)})" if changed else "")
