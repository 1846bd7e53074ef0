"""The paper's quasi-static equations (Eq. 6-13) against hand-computed values and identities."""

import math

import numpy as np
import pytest

from quiltroll import theory

R0, DELTA = 0.033, 0.015  # Table 3 shaft radius, Table 2 case 1 thickness [m]


def test_spiral_radius_hand_value():
    # Eq. 12 by hand: sqrt(0.033^2 + 1.0 * 0.015 / pi) = sqrt(0.001089 + 0.00477465) = 0.0765744
    assert theory.spiral_radius_m(1.0, R0, DELTA) == pytest.approx(0.0765744, abs=1e-7)
    assert theory.spiral_radius_m(0.0, R0, DELTA) == R0


def test_spiral_angle_inverts_rolled_length():
    s = np.linspace(0.0, 3.0, 31)
    theta = theory.spiral_angle_rad(s, R0, DELTA)
    np.testing.assert_allclose(theory.rolled_length_m(theta, R0, DELTA), s, atol=1e-12)


def test_archimedes_radius_eq9_matches_eq12():
    # Eq. 9 r = r0 + delta theta / 2 pi at the angle of Eq. 11 equals Eq. 12
    s = np.linspace(0.0, 3.0, 31)
    theta = theory.spiral_angle_rad(s, R0, DELTA)
    np.testing.assert_allclose(R0 + DELTA * theta / (2 * math.pi), theory.spiral_radius_m(s, R0, DELTA), rtol=1e-12)


def test_rolled_length_derivative_is_radius():
    # Eq. 10: dS/dtheta = r(theta), the wound length per radian is the current radius
    theta = np.linspace(0.0, 30.0, 3001)
    s = theory.rolled_length_m(theta, R0, DELTA)
    ds = np.gradient(s, theta)
    np.testing.assert_allclose(ds[1:-1], R0 + DELTA * theta[1:-1] / (2 * math.pi), rtol=1e-6)


def test_drive_torque_hand_value():
    # Eq. 13 by hand for S = 1 m, alpha = 30 deg, k = 0.05, L = 3 m, rho = 1.5 kg/m^2, m0 = 16.08 kg:
    # G = (16.08 + 3 * 1 * 1.5) * 9.81 = 201.8898 N; r = 0.0765744 m;
    # k cos a + sin a = 0.05 * 0.8660254 + 0.5 = 0.5433013; M = 201.8898 * 0.0765744 * 0.5433013 = 8.39924 N m
    m = theory.drive_torque_Nm(1.0, math.radians(30), width_m=3.0, areal_density_kg_m2=1.5, shaft_mass_kg=16.08,
                               shaft_radius_m=R0, thickness_m=DELTA, k=0.05)
    assert m == pytest.approx(8.39924, rel=1e-5)


def test_drive_torque_flat_is_rolling_resistance_only():
    # alpha = 0: M = G r k (Eq. 6)
    m = theory.drive_torque_Nm(0.0, 0.0, width_m=3.0, areal_density_kg_m2=1.5, shaft_mass_kg=10.0,
                               shaft_radius_m=0.05, thickness_m=0.02, k=0.1)
    assert m == pytest.approx(10.0 * 9.81 * 0.05 * 0.1, rel=1e-12)


def test_theory_curve_of_default(default_scenario):
    c = theory.theory_curve(default_scenario)
    # starts at the quilt's lower end on the apron (slope 0), ends near the ridge
    assert c["slope_deg"][0] == 0.0
    assert c["rolled_length_m"][-1] == pytest.approx(3.0 - default_scenario.numerics.stop_margin_m)
    assert np.all(np.diff(c["t_s"]) > 0)
    # on the roof the slope falls monotonically as the roll climbs
    on_roof = c["slope_deg"] > 0
    assert np.all(np.diff(c["slope_deg"][on_roof]) < 0)


def test_added_load_is_the_same_torque_as_a_denser_quilt(default_scenario):
    """Two routes to one number: 1.5 kg/m^2 of added load on the 100 kg/m^3 x 0.015 m quilt, and
    the density doubled to 200 kg/m^3 (200 x 0.015 = 3.0 = 1.5 + 1.5 kg/m^2), give the same
    theory torque along the path; and both exceed the dry quilt's."""
    loaded = default_scenario.replace(quilt={"added_load_kg_m2": 1.5})
    denser = default_scenario.replace(quilt={"density_kg_m3": 200.0})
    a, b = theory.theory_curve(loaded), theory.theory_curve(denser)
    np.testing.assert_allclose(a["theory_torque_Nm"], b["theory_torque_Nm"], rtol=1e-12)
    np.testing.assert_allclose(a["t_s"], b["t_s"], rtol=1e-12)
    dry = theory.theory_curve(default_scenario)["theory_torque_Nm"]
    assert (a["theory_torque_Nm"][1:] > dry[1:]).all()


def test_bending_torque_on_a_thin_shaft_by_hand():
    """Winding the default felt (D = 0.02 N m per metre of width, 3 m wide) onto the bare 48 mm
    shaft of examples/thin_shaft_points.toml: D L / (2 r0) = 0.02 x 3 / (2 x 0.024) = 1.25 N m; at
    a roll radius of 0.06 m (S = pi (0.06^2 - 0.024^2) / 0.015 = 0.6334 m), 0.5 N m."""
    kw = dict(width_m=3.0, bending_rigidity_Nm=0.02, shaft_radius_m=0.024, thickness_m=0.015)
    assert theory.bending_torque_Nm(0.0, **kw) == pytest.approx(1.25, rel=1e-12)
    assert theory.bending_torque_Nm(math.pi * (0.06**2 - 0.024**2) / 0.015, **kw) == pytest.approx(0.5, rel=1e-12)


def test_bending_torque_is_the_rate_of_the_stored_bending_energy():
    """A second method: the bending energy stored in the wound spiral, E(theta) = integral over the
    wound length of L D / (2 r(s)^2) ds, differentiated numerically in the shaft's angle (Eq. 10
    gives the length wound by theta), is the drive torque the bending costs."""
    from scipy.integrate import quad

    r0, h, width, d = 0.033, 0.015, 3.0, 0.02

    def energy(theta):
        s_wound = theory.rolled_length_m(theta, r0, h)
        return quad(lambda s: width * d / (2 * (r0**2 + s * h / math.pi)), 0.0, s_wound, epsabs=1e-13)[0]

    for theta in (1.0, 10.0, 40.0):
        dth = 1e-4
        rate = (energy(theta + dth) - energy(theta - dth)) / (2 * dth)
        s = theory.rolled_length_m(theta, r0, h)
        got = theory.bending_torque_Nm(s, width_m=width, bending_rigidity_Nm=d, shaft_radius_m=r0, thickness_m=h)
        assert got == pytest.approx(rate, rel=1e-6), theta
