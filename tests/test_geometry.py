"""Roof profiles: the fitted arc, arc length, slopes, projection, measured points."""

import math

import numpy as np
import pytest

from quiltroll import geometry
from quiltroll.errors import ScenarioError

W, H, RIDGE = 2.0, 1.5, math.radians(10.0)  # Table 3 span and height, Section 4.5 ridge slope


def test_fit_arc_by_hand():
    arc = geometry.fit_arc(W, H, RIDGE)
    # chord angle atan(1.5/2) = 36.8699 deg -> foot slope 2*36.8699 - 10 = 63.7398 deg
    assert math.degrees(arc.foot_slope_rad) == pytest.approx(63.7398, abs=1e-4)
    # R = chord / (2 sin(turn/2)) = 2.5 / (2 sin(26.8699 deg)) = 2.76569 m
    assert arc.radius_m == pytest.approx(2.5 / (2 * math.sin(math.radians(26.8699))), rel=1e-5)
    # foot and ridge on the circle
    cy, cz = arc.center_yz
    assert math.hypot(0 - cy, 0 - cz) == pytest.approx(arc.radius_m, rel=1e-12)
    assert math.hypot(W - cy, H - cz) == pytest.approx(arc.radius_m, rel=1e-12)
    assert arc.length_m == pytest.approx(2.594045, abs=1e-5)


def test_profile_length_slope_and_points():
    p = geometry.arc_profile(W, H, RIDGE, apron_m=1.0)
    arc = p.arc
    assert p.roof_length_m == pytest.approx(arc.length_m, rel=1e-7)
    assert p.total_length_m == pytest.approx(arc.length_m + 1.0, rel=1e-7)
    np.testing.assert_allclose(p.point(0.0), [W, H], atol=1e-12)
    np.testing.assert_allclose(p.point(p.roof_length_m), [0.0, 0.0], atol=1e-7)
    np.testing.assert_allclose(p.point(p.roof_length_m + 0.5), [-0.5, 0.0], atol=1e-7)
    u = np.linspace(0, p.roof_length_m, 50)
    # on a circle the slope grows linearly with arc length: alpha = alpha_ridge + u / R
    np.testing.assert_allclose(p.slope_rad(u), RIDGE + u / arc.radius_m, atol=1e-6)
    assert p.slope_rad(p.roof_length_m + 0.2) == 0.0


def test_projection_recovers_position_and_distance():
    p = geometry.arc_profile(W, H, RIDGE, apron_m=1.0)
    for u0 in (0.3, 1.0, 2.2, 3.0):
        pt = p.point(u0) + 0.08 * p.normal(u0)
        u, dist = p.project(pt)
        assert float(u) == pytest.approx(u0, abs=1e-4)
        assert float(dist) == pytest.approx(0.08, abs=1e-5)


def test_points_profile_matches_arc(tmp_path):
    arc = geometry.fit_arc(W, H, RIDGE)
    a = np.linspace(arc.ridge_slope_rad, arc.foot_slope_rad, 200)
    cy, cz = arc.center_yz
    pts = np.column_stack([cy - arc.radius_m * np.sin(a), cz + arc.radius_m * np.cos(a)])
    f = tmp_path / "roof.csv"
    f.write_text("y_m,z_m\n" + "\n".join(f"{y:.9f},{z:.9f}" for y, z in pts))
    p = geometry.points_profile(geometry.read_points_csv(f), apron_m=0.0)
    # chord polygon of 199 segments: relative length deficit ~ (turn/199)^2/24
    assert p.roof_length_m == pytest.approx(arc.length_m, rel=1e-5)
    assert math.degrees(p.ridge_slope_rad) == pytest.approx(10.0, abs=0.2)


def test_points_profile_rejects_non_convex_and_bad_files(tmp_path):
    with pytest.raises(ScenarioError, match="convex"):
        geometry.points_profile(np.array([[0, 0], [1, 0.2], [2, 1.5]]), 0.0)
    with pytest.raises(ScenarioError, match="rise"):
        geometry.points_profile(np.array([[0, 0], [1, 1.0], [2, 0.5]]), 0.0)
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ScenarioError, match="y_m,z_m"):
        geometry.read_points_csv(bad)
    with pytest.raises(ScenarioError, match="cannot read"):
        geometry.read_points_csv(tmp_path / "missing.csv")


def test_arc_rejects_impossible_ridge_slope():
    with pytest.raises(ScenarioError, match="greenhouse.ridge_slope_deg"):
        geometry.fit_arc(W, H, math.radians(40.0))


def test_touch_point_of_a_roll():
    p = geometry.arc_profile(W, H, RIDGE, apron_m=1.0)
    u0, radius = 1.2, 0.07
    center = p.point(u0) + radius * p.normal(u0)
    u, point, slope, dist = p.touch(center)
    assert u == pytest.approx(u0, abs=1e-4)
    np.testing.assert_allclose(point, p.point(u0), atol=1e-4)
    assert slope == pytest.approx(RIDGE + u0 / p.arc.radius_m, abs=1e-4)
    assert dist == pytest.approx(radius, abs=1e-5)


def test_rail_offset_is_trimmed_at_the_concave_foot():
    """The double layout's rail over an arc roof with an apron. By hand: above the arc the offset
    is the concentric circle of radius R + d, above the apron the line z = d, and they meet where
    the circle crosses z = d; the rail never turns back uphill. Before issue 12 a convex corner's
    arc was put there: the rail doubled back 13.5 cm at the foot."""
    d, step = 0.08, 0.02
    p = geometry.arc_profile(W, H, RIDGE, apron_m=1.0)
    cy, cz = p.arc.center_yz
    r = p.arc.radius_m
    y_corner = cy - math.sqrt((r + d) ** 2 - (d - cz) ** 2)
    track = geometry.offset_path(p, d, step)
    y, z = track[:, 0], track[:, 1]
    assert np.all(np.diff(y) < 0)  # ridge to the apron's end, never back
    on_arc, on_apron = y > y_corner + 1e-6, y < y_corner - 1e-6
    assert np.hypot(y[on_arc] - cy, z[on_arc] - cz) == pytest.approx(r + d, abs=2e-4)
    assert z[on_apron] == pytest.approx(d, abs=1e-9)
    # the corner itself is on the rail, and its two ends are where they belong (the roof is offset
    # as a polyline of step/4 chords: the end's normal is off by half a chord's turn)
    assert np.min(np.hypot(y - y_corner, z - d)) < step
    assert track[0] == pytest.approx(p.point(0.0) + d * p.normal(0.0), abs=d * 0.5 * (step / 4) / r)
    assert track[-1] == pytest.approx([-1.0, d], abs=1e-9)


def _profiles():
    """The fitted arc (4001 samples) and a roof of 200 points on the same arch, each with and
    without an apron, and a coarse survey of 10 points (corners far apart)."""
    arc = geometry.fit_arc(W, H, RIDGE)
    a = np.linspace(arc.ridge_slope_rad, arc.foot_slope_rad, 200)
    cy, cz = arc.center_yz
    pts = np.column_stack([cy - arc.radius_m * np.sin(a), cz + arc.radius_m * np.cos(a)])
    out = {}
    for apron in (0.0, 0.6):
        out[f"arc, apron {apron}"] = geometry.arc_profile(W, H, RIDGE, apron_m=apron)
        out[f"points, apron {apron}"] = geometry.points_profile(pts, apron_m=apron)
    coarse = pts[::25]
    out["coarse points, apron 0.6"] = geometry.points_profile(np.vstack([coarse, pts[-1:]]), apron_m=0.6)
    return out


@pytest.mark.parametrize("name", ["arc, apron 0.0", "arc, apron 0.6", "points, apron 0.0", "points, apron 0.6",
                                  "coarse points, apron 0.6"])
def test_scalar_projection_equals_the_batched_one(name):
    """RoofProfile.project has two implementations: one point (a pruned search over blocks of
    segments, used by touch() at every record) and a batch (every point against every segment,
    used for the fragments). On 3000 random points around the profile, beyond its ends and far off
    it, both give the same foot and signed distance, and touch() gives the batch's contact point and
    slope (point() and slope_rad() at the batch's u). And the foot is the nearest surface point: no
    point of a 1 mm sampling of the profile is nearer (brute force, no code of project reused)."""
    p = _profiles()[name]
    rng = np.random.default_rng(12)
    u0 = rng.uniform(-0.3, p.total_length_m + 0.3, 3000)
    off = rng.uniform(-0.05, 0.6, 3000)
    pts = p.point(u0) + off[:, None] * p.normal(u0) + rng.normal(0.0, 0.02, (3000, 2))
    pts[:100] = rng.uniform([-2.0, -1.0], [4.0, 4.0], (100, 2))  # far from the roof as well
    u_batch, d_batch = p.project(pts)
    u_one = np.array([float(p.project(q)[0]) for q in pts])
    d_one = np.array([float(p.project(q)[1]) for q in pts])
    np.testing.assert_allclose(d_one, d_batch, rtol=0, atol=1e-12)
    np.testing.assert_allclose(u_one, u_batch, rtol=0, atol=1e-9)
    for q, u, d in zip(pts[::10], u_batch[::10], d_batch[::10]):
        tu, tpoint, tslope, tdist = p.touch(q)
        assert tu == pytest.approx(u, abs=1e-9) and tdist == pytest.approx(d, abs=1e-12)
        np.testing.assert_allclose(tpoint, p.point(u), atol=1e-12)
        assert tslope == pytest.approx(float(p.slope_rad(u)), abs=1e-12)
    samples = p.point(np.linspace(0.0, p.total_length_m, int(p.total_length_m / 1e-3) + 1))
    sub = pts[::6]
    nearest = np.sqrt(((sub[:, None, :] - samples[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
    to_foot = np.hypot(*(sub - p.point(u_batch[::6])).T)
    assert np.all(to_foot <= nearest + 1e-12)
    assert np.all(nearest - to_foot < 1e-3)  # and the sampling finds it to within its spacing
