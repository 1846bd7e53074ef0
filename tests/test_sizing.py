"""Sizing arithmetic against hand values (issue 13, first part)."""

import math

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
