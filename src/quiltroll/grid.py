"""The quilt's discretisation: its rows along the quilt (uniform, or graded to the roll they wind
into) and its columns across the width (each column's lengths, thickness and density scales and
patch load). :class:`quiltroll.scenario.Scenario` counts its rows and their lengths here, and the
model builder (:mod:`quiltroll.model`) takes every column's values from here.

**Rows.**

A rigid fragment wound onto the roll is a chord of it: it spans an angle ``l / r`` of the spiral,
so a row that winds onto the small radius near the shaft must be short and one that winds last,
onto the full roll, may be long. ``"roll"`` grading gives every row the same angle ``phi`` on the
spiral at the place where it winds (Eq. 9-11, with the spiral started at the midline of the
first layer, ``r0 + delta/2``), but no row shorter than ``min_length_m`` (the quilt's thickness,
:data:`quiltroll.scenario.MIN_ROW_PER_THICKNESS`): counted from the quilt's lower end, boundary ``k + 1`` is
``max(s_k + min_length, S(theta(s_k) + phi))`` with :func:`quiltroll.theory.rolled_length_m`,
``phi`` chosen so that the last one is the quilt's length. ``"uniform"`` rows are all
``length / rows`` long.

The number of rows is either given, or "auto": the fewest rows whose angle on the roll is at
most ``row_angle_deg`` everywhere (uniform rows: on the first layer, where the roll is smallest).
"""

from __future__ import annotations

import math

import numpy as np

from quiltroll import theory


def spiral_start_radius_m(shaft_radius_m: float, thickness_m: float) -> float:
    """Radius [m] of the first layer's midline, where the spiral of the rows starts."""
    return shaft_radius_m + 0.5 * thickness_m


def wound_angle_rad(length_m: float, shaft_radius_m: float, thickness_m: float) -> float:
    """Spiral angle [rad] of the whole quilt wound from the first layer's midline (Eq. 11)."""
    r0 = spiral_start_radius_m(shaft_radius_m, thickness_m)
    return float(theory.spiral_angle_rad(length_m, r0, thickness_m))


def _next_boundary(s_m: float, angle_rad: float, r0: float, thickness_m: float, min_length_m: float) -> float:
    """The boundary after ``s_m``: ``angle_rad`` further along the spiral, or ``min_length_m``."""
    theta = float(theory.spiral_angle_rad(s_m, r0, thickness_m))
    return max(s_m + min_length_m, float(theory.rolled_length_m(theta + angle_rad, r0, thickness_m)))


def row_count(length_m: float, angle_rad: float, grading: str, shaft_radius_m: float,
              thickness_m: float, min_length_m: float = 0.0) -> int:
    """Fewest rows (at least 2) whose angle on the roll is at most ``angle_rad`` everywhere (rows
    held at ``min_length_m`` excepted)."""
    r0 = spiral_start_radius_m(shaft_radius_m, thickness_m)
    if grading == "roll":
        s, n = 0.0, 0
        while s < length_m * (1 - 1e-12):
            s, n = _next_boundary(s, angle_rad, r0, thickness_m, min_length_m), n + 1
        return max(2, n)
    # uniform: the first row, on the smallest radius, spans the widest angle: at most S(angle) long
    first = max(float(theory.rolled_length_m(angle_rad, r0, thickness_m)), min_length_m)
    return max(2, int(math.ceil(length_m / first - 1e-9)))


def boundaries_m(length_m: float, rows: int, grading: str, shaft_radius_m: float,
                 thickness_m: float, min_length_m: float = 0.0) -> np.ndarray:
    """Row boundaries (rows + 1) [m] along the quilt, from its lower end (tied to the shaft)."""
    if grading == "uniform":
        return np.linspace(0.0, length_m, rows + 1)
    if grading != "roll":
        raise ValueError(f"unknown row grading {grading!r}")
    r0 = spiral_start_radius_m(shaft_radius_m, thickness_m)
    if rows * min_length_m >= length_m:  # every row at the floor: uniform
        return np.linspace(0.0, length_m, rows + 1)

    def walk(angle: float) -> list[float]:
        out = [0.0]
        for _ in range(rows):
            out.append(_next_boundary(out[-1], angle, r0, thickness_m, min_length_m))
        return out

    # the angle whose last row ends at the quilt's length (the end grows with the angle): bisection
    lo, hi = 0.0, 2.0 * wound_angle_rad(length_m, shaft_radius_m, thickness_m) / rows
    while walk(hi)[-1] < length_m:
        hi *= 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if walk(mid)[-1] < length_m else (lo, mid)
    s = np.array(walk(hi))
    s[-1] = length_m
    return s


def row_lengths_m(length_m: float, rows: int, grading: str, shaft_radius_m: float,
                  thickness_m: float, min_length_m: float = 0.0) -> np.ndarray:
    """Fragment lengths (rows,) [m] in build order: from the ridge (row 0) to the shaft."""
    b = boundaries_m(length_m, rows, grading, shaft_radius_m, thickness_m, min_length_m)
    return np.diff(b)[::-1].copy()


def column_across(q) -> np.ndarray:
    """Each built column's centre across the width, as a fraction of it: -1/2 at the left end
    (-x), 1/2 at the right."""
    return (np.arange(q.n_columns) + 0.5) / q.n_columns - 0.5


def column_scales(q) -> tuple[np.ndarray, np.ndarray]:
    """Thickness and density multipliers of each column: linear across the width, from
    ``1 + g/2`` at the left (-x) column to ``1 - g/2`` at the right, g the quilt's gradients."""
    x = column_across(q)
    return 1.0 - q.thickness_gradient * x, 1.0 - q.density_gradient * x


def column_lengths_m(sc) -> np.ndarray:
    """Fragment lengths [m] of each column of scenario ``sc``, (rows, columns): its rows scaled to the
    column's quilt length, ``length_m - d x`` with ``d`` = ``length_difference_m`` and ``x`` the
    column's centre across the width (-1/2 at the left end, 1/2 at the right)."""
    q = sc.quilt
    x = column_across(q)
    return np.outer(sc.row_lengths_m, 1.0 - q.length_difference_m * x / q.length_m)


def column_patch_kg_m2(q) -> np.ndarray:
    """Areal mass [kg/m^2] the wet or snow patch adds to each column: ``patch_load_kg_m2`` times
    the share of the column's width inside the band ``patch_from_m``-``patch_to_m``."""
    lx = q.column_width_m
    left = np.arange(q.n_columns) * lx
    inside = np.clip(np.minimum(left + lx, q.patch_to_m) - np.maximum(left, q.patch_from_m), 0.0, None)
    return q.patch_load_kg_m2 * inside / lx
