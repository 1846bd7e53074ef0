"""Rows graded to the roll (quiltroll.grid): lengths, equal angles on the spiral, auto count."""

import math

import numpy as np
import pytest

from quiltroll import grid, scenario_io
from quiltroll.model import build

R_SHAFT, T, L = 0.033, 0.015, 3.0  # the default: 66 mm shaft, 1.5 cm quilt, 3 m long


def _angles_on_spiral(boundaries, r_start, thickness, dtheta=1e-4):
    """Angle each row spans when wound on the spiral r = r_start + thickness theta / 2 pi, found by
    stepping the winding (ds = r dtheta) rather than by the closed form of Eq. 10."""
    theta, s, out, k = 0.0, 0.0, [], 1
    start = 0.0
    while k < len(boundaries):
        r = r_start + thickness * theta / (2 * math.pi)
        ds = r * dtheta
        if s + ds >= boundaries[k]:  # the boundary falls inside this step: interpolate
            frac = (boundaries[k] - s) / ds
            out.append(theta + frac * dtheta - start)
            start = theta + frac * dtheta
            k += 1
            continue
        s += ds
        theta += dtheta
    return np.array(out)


def test_uniform_rows_are_equal():
    lengths = grid.row_lengths_m(L, 35, "uniform", R_SHAFT, T)
    np.testing.assert_allclose(lengths, 3.0 / 35)


def test_roll_rows_span_equal_angles_and_grow_towards_the_ridge():
    n = 48
    lengths = grid.row_lengths_m(L, n, "roll", R_SHAFT, T)
    assert lengths.sum() == pytest.approx(L, rel=1e-12)
    assert np.all(np.diff(lengths) < 0)  # build order: ridge first, longest
    bounds = np.concatenate([[0.0], np.cumsum(lengths[::-1])])
    angles = _angles_on_spiral(bounds, R_SHAFT + T / 2, T)
    assert len(angles) == n
    np.testing.assert_allclose(angles, angles.mean(), rtol=2e-3)
    # the first row winds onto the first layer: its angle is about its length over the radius
    # there, the midline's radius half-way through the row (the roll grows T per turn)
    first = lengths[-1] / (R_SHAFT + T / 2)
    assert angles[0] == pytest.approx(lengths[-1] / (R_SHAFT + T / 2 + T * first / (4 * math.pi)), rel=2e-3)


@pytest.mark.parametrize("kind", ["uniform", "roll"])
def test_auto_count_is_the_fewest_rows_within_the_angle(kind):
    phi = math.radians(30.0)
    n = grid.row_count(L, phi, kind, R_SHAFT, T)

    def widest(rows):
        bounds = grid.boundaries_m(L, rows, kind, R_SHAFT, T)
        return _angles_on_spiral(bounds, R_SHAFT + T / 2, T).max()

    assert widest(n) <= phi * 1.002
    assert widest(n - 1) > phi


def test_built_grid_has_the_graded_fragments_and_the_quilt_mass():
    sc = scenario_io.default().replace(quilt={"rows": 40, "row_grading": "roll", "grid": "reduced"})
    b = build(sc)
    m = b.model
    # each fragment's body starts where the one above ends; the last is tied to the shaft at its end
    lengths = np.append(m.body_pos[b.frag_body[1:, 0], 1], m.eq_data[m.equality("tie_c00").id, 1])
    np.testing.assert_allclose(lengths, sc.row_lengths_m, rtol=1e-9)
    q = sc.quilt
    mass = sum(m.body_mass[i] for i in b.frag_body.reshape(-1))
    assert mass == pytest.approx(q.width_m * q.length_m * q.density_kg_m3 * q.thickness_m, rel=1e-9)
