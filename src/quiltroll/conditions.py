"""Operating conditions (issue 13): dry, wet, snow, icy, each an overlay on a scenario's quilt and
contacts. Every default is an ASSUMPTION with its reasoning in docs/assumptions.md ("Operating
conditions"); each can be changed.

- **wet**: the quilt takes up water, ``water_uptake`` times its dry mass, and a wet quilt's
  friction on film and steel differs from a dry one's;
- **snow**: a snow load on the laid quilt, of which the roll carries ``snow_carried`` (the rest
  slides off or is not wound in, and is not modelled): ``snow_load_kPa``, a code's basic snow
  pressure (GB 50009), or where a table gives ``snow_depth_m`` and not the load, that depth of
  snow of ``snow_density_kg_m3``;
- **icy**: the roof film is iced, ``friction_roof`` falls.

``operating``: whether the machine is run in the condition, so that it sizes the motor (every
condition sizes the shaft's strength and the brake). By default dry and wet are operating; snow
is not (rolling a snow-laden quilt is the operator's choice: many clear it or roll before
snowfall) and icy is not (its roll-up is dry's within 1 %).

Water and snow are carried as the quilt's ``added_load_kg_m2``: they add to its mass, not to its
density (which would also have to stay in range) nor to its thickness or stiffness.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from quiltroll.errors import ScenarioError
from quiltroll.scenario import Scenario
from quiltroll.scenario_fields import _f, check_value
from quiltroll.theory import G_M_S2

KINDS = ("dry", "wet", "snow", "icy")


@dataclass(frozen=True)
class Condition:
    """One operating condition: ``name``; ``water_uptake`` water taken up [fraction of the dry
    mass]; ``snow_load_kPa`` [kPa] on the laid quilt (None: ``snow_depth_m`` [m] of
    ``snow_density_kg_m3`` [kg/m^3] instead);
    ``snow_carried`` [-] the fraction the roll carries; ``friction_roof``, ``friction_shaft``,
    ``friction_quilt`` [-] that replace the scenario's (None: keep them); ``operating``: the motor is
    sized for it."""

    name: str
    water_uptake: float = _f(0.0, 5.0, lo_open=False, default=0.0)
    snow_depth_m: float = _f(0.0, 2.0, lo_open=False, unit="m", default=0.0)
    snow_density_kg_m3: float = _f(0.0, 917.0, unit="kg/m^3", default=100.0)  # up to ice
    snow_carried: float = _f(0.0, 1.0, lo_open=False, default=0.5)
    snow_load_kPa: float | None = _f(0.0, 20.0, lo_open=False, unit="kPa", default=None)
    friction_roof: float | None = _f(0.0, 5.0, lo_open=False, default=None)
    friction_shaft: float | None = _f(0.0, 5.0, lo_open=False, default=None)
    friction_quilt: float | None = _f(0.0, 5.0, lo_open=False, default=None)
    operating: bool = dataclasses.field(default=True, metadata={"kind": "bool"})


DEFAULTS: dict[str, Condition] = {
    "dry": Condition("dry"),
    # a felt quilt soaked by rain: twice its dry mass (straw mats "double", shared notes §4);
    # wet nonwovens grip more, wet steel less (shared notes §6)
    "wet": Condition("wet", water_uptake=1.0, friction_roof=0.7, friction_shaft=0.4, friction_quilt=0.9),
    # GB 50009-2012's basic snow pressure for Beijing at a 10-year return, 0.25 kN/m^2 (50 years:
    # 0.40), half of it wound in with the quilt (an ASSUMPTION: no source found); not an operating
    # condition: it sizes the shaft and the brake, not the motor
    "snow": Condition("snow", snow_load_kPa=0.25, snow_carried=0.5, operating=False),
    # iced film: ice on a polymer, mu ~0.1
    "icy": Condition("icy", friction_roof=0.1, operating=False),
}

def kinds_unchecked(sc: Scenario, conds: list[Condition]) -> list[str]:
    """The kinds of :data:`KINDS` that none of ``conds`` is (on scenario ``sc``): wet takes up
    water, snow carries a snow load, icy lowers the roof's friction, dry does none of these."""
    def kinds(c: Condition) -> set[str]:
        out = set()
        if c.water_uptake > 0:
            out.add("wet")
        if (c.snow_load_kPa or 0.0) > 0 or c.snow_depth_m > 0:
            out.add("snow")
        if c.friction_roof is not None and c.friction_roof < sc.contact.friction_roof:
            out.add("icy")
        return out or {"dry"}
    seen = set().union(*(kinds(c) for c in conds)) if conds else set()
    return [k for k in KINDS if k not in seen]


def from_table(name: str, table: dict) -> Condition:
    """A condition from a TOML table ``[conditions.NAME]``: ``kind`` (default: NAME if it is a kind)
    picks the defaults, the other keys overlay them. Bad keys or values raise ScenarioError naming
    ``conditions.NAME.KEY`` and the allowed range."""
    where = f"conditions.{name}"
    if not isinstance(table, dict):
        raise ScenarioError(where, "must be a table of keys")
    kind = table.get("kind", name if name in KINDS else None)
    if kind not in KINDS:
        raise ScenarioError(f"{where}.kind", f"must be one of {', '.join(map(repr, KINDS))}; got {kind!r}")
    keys = {f.name: f.metadata for f in dataclasses.fields(Condition) if f.name != "name"}
    values = {}
    if kind == "snow" and "snow_load_kPa" not in table and {"snow_depth_m", "snow_density_kg_m3"} & set(table):
        values["snow_load_kPa"] = None  # a depth of snow given: it, not the kind's code load
    for key, value in table.items():
        if key == "kind":
            continue
        if key not in keys:
            raise ScenarioError(f"{where}.{key}", f"unknown key; allowed: kind, {', '.join(keys)}")
        values[key] = check_value(f"{where}.{key}", keys[key], value)  # as a scenario's fields are checked
    return dataclasses.replace(DEFAULTS[kind], name=name, **values)


def added_load_kg_m2(sc: Scenario, cond: Condition) -> float:
    """The load [kg/m^2] ``cond`` adds to the quilt: the water, ``water_uptake`` x the dry areal
    density, plus the carried snow, ``snow_carried`` x the snow's mass per area: ``snow_load_kPa``
    over g, or ``snow_depth_m`` x ``snow_density_kg_m3``."""
    snow = (cond.snow_load_kPa * 1e3 / G_M_S2 if cond.snow_load_kPa is not None
            else cond.snow_depth_m * cond.snow_density_kg_m3)
    return sc.quilt.dry_areal_density_kg_m2 * cond.water_uptake + cond.snow_carried * snow


def areal_density_kg_m2(sc: Scenario, cond: Condition) -> float:
    """The quilt's areal density [kg/m^2] under ``cond``: the scenario's plus :func:`added_load_kg_m2`."""
    return sc.quilt.areal_density_kg_m2 + added_load_kg_m2(sc, cond)


def apply(sc: Scenario, cond: Condition) -> Scenario:
    """The scenario under ``cond``: :func:`added_load_kg_m2` added to the quilt's
    ``added_load_kg_m2`` (its density and thickness kept), the contacts' friction replaced where
    the condition sets it."""
    quilt = {"added_load_kg_m2": sc.quilt.added_load_kg_m2 + added_load_kg_m2(sc, cond)}
    contact = {k: getattr(cond, k) for k in ("friction_roof", "friction_shaft", "friction_quilt")
               if getattr(cond, k) is not None}
    return sc.replace(quilt=quilt, contact=contact)
