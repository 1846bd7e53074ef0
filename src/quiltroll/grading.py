"""Fragment rows along the quilt: uniform, or graded to the roll they wind into.

A rigid fragment wound onto the roll is a chord of it: it spans an angle ``l / r`` of the spiral,
so a row that winds onto the small radius near the shaft must be short and one that winds last,
onto the full roll, may be long. ``"roll"`` grading gives every row the same angle ``phi`` on the
spiral at the place where it winds (Eq. 9-11, with the spiral started at the midline of the
first layer, ``r0 + delta/2``): the row boundaries, counted from the quilt's lower end, are
``S(k phi)`` with :func:`quiltroll.theory.rolled_length_m`. ``"uniform"`` rows are all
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


def row_count(length_m: float, angle_rad: float, grading: str, shaft_radius_m: float,
              thickness_m: float) -> int:
    """Fewest rows (at least 2) whose angle on the roll is at most ``angle_rad`` everywhere."""
    if grading == "roll":
        n = wound_angle_rad(length_m, shaft_radius_m, thickness_m) / angle_rad
    else:  # the first row, on the smallest radius, spans the widest angle: at most S(angle) long
        r0 = spiral_start_radius_m(shaft_radius_m, thickness_m)
        n = length_m / float(theory.rolled_length_m(angle_rad, r0, thickness_m))
    return max(2, int(math.ceil(n - 1e-9)))


def boundaries_m(length_m: float, rows: int, grading: str, shaft_radius_m: float,
                 thickness_m: float) -> np.ndarray:
    """Row boundaries (rows + 1) [m] along the quilt, from its lower end (tied to the shaft)."""
    if grading == "uniform":
        return np.linspace(0.0, length_m, rows + 1)
    if grading != "roll":
        raise ValueError(f"unknown row grading {grading!r}")
    r0 = spiral_start_radius_m(shaft_radius_m, thickness_m)
    theta = np.linspace(0.0, wound_angle_rad(length_m, shaft_radius_m, thickness_m), rows + 1)
    s = np.asarray(theory.rolled_length_m(theta, r0, thickness_m), dtype=float)
    s[0], s[-1] = 0.0, length_m
    return s


def row_lengths_m(length_m: float, rows: int, grading: str, shaft_radius_m: float,
                  thickness_m: float) -> np.ndarray:
    """Fragment lengths (rows,) [m] in build order: from the ridge (row 0) to the shaft."""
    return np.diff(boundaries_m(length_m, rows, grading, shaft_radius_m, thickness_m))[::-1].copy()
