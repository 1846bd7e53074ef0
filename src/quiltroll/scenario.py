"""Scenario: the sections together (:mod:`quiltroll.scenario_sections`), overlay, dump and validation.

:mod:`quiltroll.scenario_io` reads files: a user's TOML file overlays only the keys it names on
the built-in default (:mod:`quiltroll.presets`, the paper's 1:5 setup). Unknown sections or keys, wrong types
and out-of-range values raise :class:`~quiltroll.errors.ScenarioError` naming the field.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

import tomli_w

from quiltroll import grid
from quiltroll.errors import ScenarioError
from quiltroll.scenario_fields import check_value
from quiltroll.scenario_sections import (  # noqa: F401 -- the sections, re-exported
    AUTO, MAX_FRAGMENTS, MIN_ROW_PER_THICKNESS, MIN_THICKNESS_M, SECTIONS, Contact, Control, Drive, Frame,
    Greenhouse, Machine, Motor, Numerics, Quilt, Shaft, Sizing, Theory, choices,
)

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True)
class Scenario:
    """A complete, validated scenario. Build with :func:`quiltroll.scenario_io.load` or :func:`from_dict`."""

    greenhouse: Greenhouse
    quilt: Quilt
    shaft: Shaft
    drive: Drive
    machine: Machine
    motor: Motor
    frame: Frame
    control: Control
    contact: Contact
    numerics: Numerics
    theory: Theory
    sizing: Sizing
    base_dir: str = "."
    """Directory that relative paths in the scenario (``profile_csv``) are resolved against."""

    @property
    def max_penetration_m(self) -> float:
        """Contact depth [m] counted as divergence (``numerics.max_penetration_m``, "auto": the
        quilt's thickness)."""
        value = self.numerics.max_penetration_m
        return self.quilt.thickness_m if value == AUTO else float(value)

    @property
    def n_rows(self) -> int:
        """Rows of fragments per column (``quilt.rows``, or the count "auto" resolves to)."""
        q = self.quilt
        if q.rows != AUTO:
            return int(q.rows)
        return grid.row_count(q.length_m, math.radians(q.row_angle_deg), q.row_grading,
                                 self.shaft.radius_m, q.thickness_m, q.min_row_length_m)

    @functools.cached_property
    def row_lengths_m(self) -> "np.ndarray":
        """Fragment lengths down the roof [m], from the ridge (row 0) to the shaft (computed once:
        graded rows take a bisection)."""
        q = self.quilt
        lengths = grid.row_lengths_m(q.length_m, self.n_rows, q.row_grading, self.shaft.radius_m,
                                        q.thickness_m, q.min_row_length_m)
        lengths.flags.writeable = False
        return lengths

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return {name: dataclasses.asdict(getattr(self, name)) for name in SECTIONS}

    def replace(self, **changes: dict[str, Any]) -> "Scenario":
        """A copy with some values changed: ``sc.replace(quilt={"rows": 70})`` (validated)."""
        return from_dict(merge(self.to_dict(), changes), base_dir=self.base_dir)

    def dumps(self, folder: str | Path | None = None) -> str:
        """The fully resolved scenario as TOML; ``profile_csv`` is named by its absolute path or,
        given ``folder`` (where the TOML is written, the CSV inside it), relative to ``folder``,
        so a run folder names no path of the machine that wrote it and reloads wherever it is
        moved (:func:`quiltroll.runfolder.write`). A CSV outside ``folder`` raises ValueError."""
        d = self.to_dict()
        if d["greenhouse"]["profile_csv"]:
            path = Path(self.base_dir, d["greenhouse"]["profile_csv"]).resolve()
            d["greenhouse"]["profile_csv"] = (str(path) if folder is None
                                              else path.relative_to(Path(folder).resolve()).as_posix())
        return tomli_w.dumps(d)


def check_field(section: str, key: str, value: Any) -> Any:
    """``value`` of ``section.key`` checked alone (type and range, as :func:`from_dict` checks it),
    converted (an int to float where the field is a float); raises the same ScenarioError."""
    if section not in SECTIONS:
        raise ScenarioError(section, f"unknown section; allowed: {', '.join(SECTIONS)}")
    by_name = {f.name: f for f in fields(SECTIONS[section])}
    if key not in by_name:
        raise ScenarioError(f"{section}.{key}", f"unknown key; allowed: {', '.join(by_name)}")
    return check_value(f"{section}.{key}", by_name[key].metadata, value)


def merge(base: dict, overlay: dict, prefix: str = "") -> dict:
    """Overlay ``overlay`` on ``base`` (two-level dict); unknown keys raise ScenarioError."""
    out = {k: dict(v) for k, v in base.items()}
    for sec, vals in overlay.items():
        if sec not in SECTIONS:
            raise ScenarioError(f"{prefix}{sec}", f"unknown section; allowed: {', '.join(SECTIONS)}")
        if not isinstance(vals, dict):
            raise ScenarioError(f"{prefix}{sec}", "must be a table of keys")
        names = [f.name for f in fields(SECTIONS[sec])]
        for key, val in vals.items():
            if key not in names:
                raise ScenarioError(f"{prefix}{sec}.{key}", f"unknown key; allowed: {', '.join(names)}")
            out[sec][key] = val
    return out


def from_dict(data: dict, base_dir: str | Path = ".") -> Scenario:
    """Build and validate a Scenario from a complete two-level dict."""
    data = merge({s: {} for s in SECTIONS}, data)
    parts = {}
    for sec, cls in SECTIONS.items():
        vals = {}
        for f in fields(cls):
            where = f"{sec}.{f.name}"
            if f.name not in data[sec]:
                raise ScenarioError(where, "is required")
            vals[f.name] = check_value(where, f.metadata, data[sec][f.name])
        parts[sec] = cls(**vals)
    sc = Scenario(**parts, base_dir=str(base_dir))
    if sc.quilt.grid == AUTO:
        # the reduced model wherever the run is uniform across the width; the full grid for
        # everything left-right. Kept on the frozen Quilt outside its fields, so that the scenario
        # still reads (and dumps, and re-resolves after replace) "auto"
        full = sc.quilt.left_right or sc.machine.layout == "double"
        object.__setattr__(sc.quilt, "_auto_grid", "full" if full else "reduced")
    _check_consistency(sc)
    return sc


def _check_consistency(sc: Scenario) -> None:
    from quiltroll.geometry import build_profile

    q, gh = sc.quilt, sc.greenhouse
    if gh.profile == "points" and not gh.profile_csv:
        raise ScenarioError("greenhouse.profile_csv", 'is required when profile = "points"')
    if gh.profile != "points" and gh.profile_csv:
        # an ignored file name would be saved as a path it never was (dumps resolves it)
        raise ScenarioError("greenhouse.profile_csv",
                            f'must be "" unless profile = "points" (profile is "{gh.profile}"); got {gh.profile_csv!r}')
    if q.width_m > gh.length_m + 1e-12:
        raise ScenarioError("quilt.width_m", f"must be in (0, {gh.length_m}] (greenhouse.length_m); got {q.width_m}")
    prof = build_profile(gh, sc.base_dir)
    if q.length_m > prof.total_length_m + 1e-9:
        raise ScenarioError(
            "quilt.length_m",
            f"must be in (0, {prof.total_length_m:.3f}] m: roof {prof.roof_length_m:.3f} m plus apron "
            f"{gh.apron_m} m; got {q.length_m}")
    most = int(q.length_m / q.min_row_length_m + 1e-9)
    if sc.n_rows > most:
        where = "quilt.row_angle_deg" if q.rows == AUTO else "quilt.rows"
        least = "as the quilt is thick" if q.fragment_shape == "box" else f"as {MIN_ROW_PER_THICKNESS['round']} of its thickness"
        raise ScenarioError(where, f"must give at most {most} rows, so that every fragment is at least as long "
                                   f"{least} (quilt.fragment_shape = \"{q.fragment_shape}\"); got {sc.n_rows} rows")
    if sc.n_rows * q.n_columns > MAX_FRAGMENTS:
        # the message names every field of the product (the web form shows it on each, so on the
        # columns a user just raised too): the rows (or the angle "auto" rows follow) and the
        # columns, where the built grid has them
        rows = "quilt.row_angle_deg" if q.rows == AUTO else "quilt.rows"
        what = f"{rows} x quilt.columns" if q.n_columns > 1 else rows
        raise ScenarioError(rows, f"{what} must be at most {MAX_FRAGMENTS} fragments; got "
                                  f"{sc.n_rows} x {q.n_columns} = {sc.n_rows * q.n_columns}")
    if sc.shaft.inner_diameter_m >= sc.shaft.diameter_m:
        raise ScenarioError("shaft.inner_diameter_m", f"must be in [0, {sc.shaft.diameter_m}) (shaft.diameter_m)")
    if q.patch_load_kg_m2 > 0 and not 0 <= q.patch_from_m < q.patch_to_m <= q.width_m:
        raise ScenarioError("quilt.patch_to_m", f"must be in (quilt.patch_from_m, quilt.width_m] = ({q.patch_from_m}, "
                                                f"{q.width_m}] m with a patch load; got {q.patch_to_m}")
    if q.length_difference_m != 0:
        if sc.machine.layout != "double":
            raise ScenarioError("quilt.length_difference_m", 'must be 0 with machine.layout = "single" (a rigid '
                                                             f'shaft on one drive cannot skew); got {q.length_difference_m}')
        longest = q.length_m + 0.5 * abs(q.length_difference_m)
        if longest > prof.total_length_m + 1e-9 or sc.numerics.stop_margin_m >= q.length_m - 0.5 * abs(q.length_difference_m):
            half = min(2 * (prof.total_length_m - q.length_m), 2 * (q.length_m - sc.numerics.stop_margin_m))
            raise ScenarioError("quilt.length_difference_m",
                                f"must be in ({-half:.3f}, {half:.3f}) m: the longer end must fit on the roof and apron "
                                f"({prof.total_length_m:.3f} m), the shorter one exceed numerics.stop_margin_m; got "
                                f"{q.length_difference_m}")
    if q.grid == "reduced":
        asym = list(q.left_right)
        if sc.machine.layout == "double":
            asym.append(("drive.speed_mismatch", sc.drive.speed_mismatch))
        for where, value in asym:
            if value != 0:
                raise ScenarioError(where, f'must be 0 with quilt.grid = "reduced" (one column cannot carry '
                                           f'left-right differences; use grid = "full"); got {value}')
    if q.clamp_length_m > 0.5 * q.length_m:
        raise ScenarioError("quilt.clamp_length_m", f"must be in [0, {0.5 * q.length_m:g}] m (half the quilt's length); "
                                                    f"got {q.clamp_length_m}")
    if sc.numerics.stop_margin_m >= q.length_m:
        raise ScenarioError("numerics.stop_margin_m", f"must be in [0, {q.length_m}) (quilt.length_m)")
