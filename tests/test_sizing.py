"""Sizing arithmetic against hand values (issue 13, first part)."""

import math

import numpy as np
import pytest

from quiltroll import sizing


def test_iec_selection_by_hand():
    # 1600 N m smoothed peak at 16.8 deg/s = 0.293215 rad/s, gearbox efficiency 0.7, service
    # factor 1.5: 2400 N m needed; P >= 2400 x 0.293215 / 0.7 = 1005.3 W -> 1.1 kW, whose rated
    # torque is 0.7 x 1100 / 0.293215 = 2626.0 N m (1.0 kW would not exist; 0.75 kW gives 1790.5)
    w = math.radians(16.8)
    choice = sizing.select_motor(1600.0, w, 0.7, service_factor=1.5)
    assert choice.power_W == 1100.0
    assert choice.required_Nm == pytest.approx(2400.0, rel=1e-12)
    assert choice.rated_torque_Nm == pytest.approx(2626.0, rel=1e-4)
    assert choice.margin == pytest.approx(2626.0 / 2400.0, rel=1e-4)
    # exactly at a rating's torque: that rating (0.75 kW: 1790.5 N m / 1.5 = 1193.7 N m)
    at = 0.7 * 750.0 / w / 1.5
    assert sizing.select_motor(at, w, 0.7, service_factor=1.5).power_W == 750.0
    assert sizing.select_motor(at * 1.001, w, 0.7, service_factor=1.5).power_W == 1100.0
    # beyond the series
    assert sizing.select_motor(1e6, w, 0.7) is None


def test_gear_ratio_by_hand():
    # a 4-pole motor at 1400 r/min (146.608 rad/s) to 16.8 deg/s (0.293215 rad/s): 500.0
    assert sizing.gear_ratio(1400.0, math.radians(16.8)) == pytest.approx(500.0, rel=1e-6)


@pytest.mark.parametrize("lead_deg, mu", [(2.0, 0.05), (3.0, 0.08), (5.0, 0.05), (8.0, 0.05), (15.0, 0.05),
                                          (3.5, 0.05), (2.5, 0.03), (20.0, 0.1)])
def test_self_locking_from_efficiency_agrees_with_the_worm_geometry(lead_deg, mu):
    """The rule on the forward efficiency alone against the exact criterion of the worm's
    geometry: it self-locks when its lead angle is at most the friction angle atan(mu)."""
    gamma, rho = math.radians(lead_deg), math.atan(mu)
    eta = math.tan(gamma) / math.tan(gamma + rho)  # forward efficiency by the geometry
    assert sizing.worm_efficiency(gamma, mu) == pytest.approx(eta, rel=1e-12)
    assert sizing.self_locks(eta) == (gamma <= rho)
    # and the back-driving efficiency tan(gamma - rho) / tan(gamma), exact, against 2 - 1/eta:
    # the same sign always, the same value where the angles are small (worm gears: lead <= ~8 deg)
    exact_back = math.tan(gamma - rho) / math.tan(gamma)
    assert (sizing.back_driving_efficiency(eta) <= 0) == (exact_back <= 0)
    if lead_deg <= 8.0:
        assert sizing.back_driving_efficiency(eta) == pytest.approx(exact_back, abs=0.02)


def test_paper_motor_and_brake_by_hand():
    # the paper's 120 W motor at 16.8 deg/s and 0.5 efficiency: 0.5 x 120 / 0.293215 = 204.63 N m,
    # which the default's simulated peak (30.3 N m) x 1.5 = 45.5 N m is far below; a 60 W motor
    # (102.3 N m) would do
    choice = sizing.select_motor(30.3, math.radians(16.8), 0.5, service_factor=1.5)
    assert choice.power_W == 60.0 and choice.rated_torque_Nm == pytest.approx(102.31, rel=1e-4)
    assert sizing.rated_output_torque_Nm(120.0, math.radians(16.8), 0.5) == pytest.approx(204.63, rel=1e-4)
    assert sizing.brake_torque_Nm(20.0, 1.5) == 30.0 and sizing.brake_torque_Nm(-3.0) == 0.0
    assert sizing.self_locks(0.5) and not sizing.self_locks(0.51)


@pytest.mark.parametrize("layout", sizing.LAYOUTS)
def test_shaft_torsion_by_numerical_statics(layout):
    """Second method: the shaft cut into 2000 pieces, each loaded by its share of the quilt torque;
    the torsion in each cut from equilibrium of what lies beyond it (a running sum from the free
    end, or from the symmetry plane), the twist as the sum of torsion x piece / (G J)."""
    length, torque, g = 60.0, 900.0, 7.93e10
    d_out, d_in = 0.076, 0.068
    j = math.pi * (d_out**4 - d_in**4) / 32
    n = 2000
    dx = length / n
    load = np.full(n, torque / n)  # N m per piece, evenly
    x = (np.arange(n) + 0.5) * dx
    if layout == "one_end":  # drive at x = 0: the cut at x carries everything beyond it
        torsion = np.cumsum(load[::-1])[::-1]
        twist = float((torsion * dx).sum() / (g * j))
    else:  # the middle (drive at L/2: the half beyond it) or both ends (drive at 0: up to L/2)
        half = x < 0.5 * length
        part = load[half] if layout == "two_ends" else load[~half]
        torsion = np.cumsum(part[::-1])[::-1]  # from the free end (or the symmetry plane) back
        twist = float((torsion * dx).sum() / (g * j))
    got = sizing.shaft_load(layout, torque, length, g, j, 0.5 * d_out, 235e6)
    assert got.max_torsion_Nm == pytest.approx(torsion.max(), rel=1e-9)
    assert got.twist_rad == pytest.approx(twist, rel=1e-3)  # the pieces' midpoint sum: O(1/n^2)
    assert got.motor_torque_Nm == pytest.approx(torque / (2 if layout == "two_ends" else 1))
    # one end twists four times as much as the other two (T L / 2 against T L / 8)
    ratio = sizing.shaft_load("one_end", torque, length, g, j, 0.038, 235e6).twist_rad / got.twist_rad
    assert ratio == pytest.approx(1.0 if layout == "one_end" else 4.0, rel=1e-12)
    # shear at the outer fibre and its von Mises safety against 235 MPa
    tau = torsion.max() * 0.038 / j
    assert got.safety_factor == pytest.approx(235e6 / (math.sqrt(3) * tau), rel=1e-9)


def test_tube_selection_by_hand():
    """4000 N m into one end of a tube of yield 235 MPa at safety factor 2: von Mises sqrt(3) tau,
    so tau <= 235e6 / (2 sqrt 3) = 67.84 MPa and J / r >= 4000 / 67.84e6 = 5.896e-5 m^3. By hand,
    J / r of DN65 76.1 x 3.6 is 2.839e-5, DN80 88.9 x 4.0 4.336e-5, DN100 114.3 x 4.5 8.20e-5 m^3:
    DN100. From the middle each half carries 2000 N m (2.948e-5 needed): DN80."""
    one = sizing.select_tube("one_end", 4000.0, 60.0, 79.3e9, 235e6, 2.0)
    mid = sizing.select_tube("middle", 4000.0, 60.0, 79.3e9, 235e6, 2.0)
    assert (one.d_out_m, one.wall_m) == (0.1143, 0.0045)
    assert (mid.d_out_m, mid.wall_m) == (0.0889, 0.0040)
    # the safety factor it reaches: 235e6 / (sqrt 3 x 4000 / 8.20e-5)
    assert one.load.safety_factor == pytest.approx(235e6 / (math.sqrt(3) * 4000 / 8.20e-5), rel=2e-3)
    # 114.3 x 4.5 mm of steel: 7850 x pi x (0.1143^2 - 0.1053^2) / 4 = 12.19 kg/m
    assert one.mass_kg_m == pytest.approx(12.19, rel=1e-3)
    # nothing in the series holds 100 kN m
    assert sizing.select_tube("one_end", 1e5, 60.0, 79.3e9, 235e6, 2.0) is None
