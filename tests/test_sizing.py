"""The sizing's rules against hand values (issue 28): motors by duty and breakdown, gearboxes as
built, worm self-locking, tubes by their standards, shaft and brake, and the search's choice."""

import math

import numpy as np
import pytest

from quiltroll import design_search, drive_design, gearbox, motors, scenario_io, sizing, tubes
from quiltroll.machine import TubeSection
from quiltroll.sizing_loads import duty_rms_Nm


def test_duty_rms_of_a_ramp_and_of_two_levels_by_hand():
    # T = a t over [0, tau]: RMS = a tau / sqrt(3) exactly; 1000 N m for 3 min then 2000 for 1 min:
    # sqrt((3 x 1e6 + 1 x 4e6) / 4) = 1322.9 N m (the mean, 1250, would undersize it)
    t = np.linspace(0.0, 360.0, 3601)
    assert duty_rms_Nm(t, 5.0 * t) == pytest.approx(5.0 * 360.0 / math.sqrt(3.0), rel=1e-5)
    t2 = np.array([0.0, 180.0, 180.0, 240.0])  # a step: both levels at its instant
    assert duty_rms_Nm(t2, np.array([1000.0, 1000.0, 2000.0, 2000.0])) == pytest.approx(1322.876, rel=1e-6)


def test_motor_criteria_by_hand():
    # per motor: RMS 600, design peak 2000, start 1800 N m, the climb 5 s; AGMA 0.8; breakdown 2.5 and
    # locked rotor 2.0 x rated at 90 % voltage (torque x 0.81)
    lim = motors.MotorLimits(0.8, 2.5, 2.0, 0.9)
    req = motors.requirements(motors.Duty(600.0, 2000.0, 1800.0, 5.0), lim)
    assert req["thermal"] == pytest.approx(480.0)          # 0.8 x 600
    assert req["overload"] == pytest.approx(1250.0)        # 2000 / 1.6 (IEC 60034-1: 15 s)
    assert req["breakdown"] == pytest.approx(987.65, rel=1e-5)  # 2000 / (2.5 x 0.81)
    assert req["starting"] == pytest.approx(1111.11, rel=1e-5)  # 1800 / (2.0 x 0.81)
    # a peak that lasts 20 s is past the 15 s of excess torque: the rating itself must carry it
    assert motors.requirements(motors.Duty(600.0, 2000.0, 1800.0, 20.0), lim)["overload"] == pytest.approx(2000.0)
    # so must a 5 s peak that comes back every turn: IEC 60034-1's excess torque is an occasional withstand
    assert motors.requirements(motors.Duty(600.0, 2000.0, 1800.0, 5.0, recurs=True), lim)["overload"] == pytest.approx(2000.0)
    # the smallest IEC rating: 1250 N m at 1.37 r/min (0.143117 rad/s) through 0.6 asks
    # 1250 x 0.143117 / 0.6 = 298.2 W: 370 W (250 W gives 0.6 x 250 / 0.143117 = 1048 N m)
    pick = motors.select_motor(req, 0.143117, 0.6)
    assert pick.power_W == 370.0 and pick.governing == "overload"
    assert pick.rated_Nm == pytest.approx(0.6 * 370.0 / 0.143117, rel=1e-12)
    assert motors.select_motor({"thermal": 1e9}, 0.143117, 0.6) is None


def test_agma_service_factors_from_nords_table():
    # Nord's AGMA table: 1/2 h or less 0.8 0.8 1.0; 2 h intermittently 1.0 1.0 1.25; 10 h 1.0 1.25 1.5
    assert [motors.service_factor(0.5, k) for k in ("uniform", "moderate", "heavy")] == [0.8, 0.8, 1.0]
    assert [motors.service_factor(1.5, k) for k in ("uniform", "moderate", "heavy")] == [1.0, 1.0, 1.25]
    assert [motors.service_factor(8.0, k) for k in ("uniform", "moderate", "heavy")] == [1.0, 1.25, 1.5]
    assert motors.service_factor(24.0, "heavy") == 1.75


def test_gear_ratio_from_the_motors_rated_speed_by_hand():
    # 4-pole, 50 Hz: 1500 r/min synchronous, 4 % slip: 1440 r/min; 60 Hz 6-pole: 1200 r/min
    assert motors.rated_speed_rpm(4, 50.0, 0.04) == pytest.approx(1440.0)
    assert motors.synchronous_speed_rpm(6, 60.0) == pytest.approx(1200.0)
    # to 8.2 deg/s = 1.36667 r/min: 1440 / 1.36667 = 1053.66
    assert gearbox.ratio_for(1440.0, math.radians(8.2)) == pytest.approx(1053.66, rel=1e-5)
    # the stages: helical at most 6.3 each, so 1053.66 takes 4 (6.3^3 = 250 < 1053.66 < 6.3^4 = 1575)
    box = gearbox.design("helical", 1053.66, math.radians(5.0), 0.1, 0.05)
    assert len(box.stages) == 4 and box.ratio == pytest.approx(1053.66, rel=1e-12)
    assert box.efficiency == pytest.approx(0.975 ** 4) and not box.locks_static  # no worm: a brake holds it
    # helical-worm: 100 on the worm, 10.54 in two helical stages of 3.246
    hw = gearbox.design("helical_worm", 1053.66, math.radians(5.0), 0.1, 0.05)
    assert [s.kind for s in hw.stages] == ["helical", "helical", "worm"]
    assert hw.stages[0].ratio == pytest.approx(math.sqrt(10.5366), rel=1e-6)


def test_worm_locking_on_its_lead_and_friction_angles_by_hand():
    # lead 5 deg; friction at rest 0.10 (5.71 deg), sliding 0.05 (2.86 deg): it holds at rest (5 < 5.71)
    # but not running (5 > 2.86); forward efficiency tan 5 / tan 7.862 = 0.08749 / 0.13810 = 0.6336,
    # the wheel driving the worm tan 2.138 / tan 5 = 0.4266
    box = gearbox.design("helical_worm", 500.0, math.radians(5.0), 0.10, 0.05)
    assert box.locks_static and not box.locks_dynamic
    assert box.stages[-1].efficiency == pytest.approx(0.6336, abs=2e-4)
    assert gearbox.back_driving_efficiency(math.radians(5.0), 0.05) == pytest.approx(0.4266, abs=2e-4)
    # lead 2.5 deg locks both ways; 6 deg neither; the exact limit is the friction angle itself
    assert gearbox.design("worm_worm", 900.0, math.radians(2.5), 0.10, 0.05).locks_dynamic
    six = gearbox.design("worm_worm", 900.0, math.radians(6.0), 0.10, 0.05)
    assert not six.locks_static and not six.locks_dynamic
    # at the limit the forward efficiency is (1 - tan^2 rho) / 2, just under a half: 0.4950 at mu = 0.1
    rho = math.atan(0.1)
    assert gearbox.worm_efficiency(rho, 0.1) == pytest.approx((1 - 0.01) / 2, rel=1e-12)
    assert gearbox.back_driving_efficiency(rho, 0.1) == pytest.approx(0.0, abs=1e-12)


def test_tube_grades_and_masses_from_the_standards():
    # the yield follows the grade: S195T 195 MPa (EN 10255), Q235 235 MPa (GB/T 3091)
    assert tubes.SERIES["en10255"].yield_Pa == 195e6 and tubes.SERIES["gbt3091"].yield_Pa == 235e6
    # the standards' formula (D - T) T x 0.02466 kg/m in mm: DN80 88.9 x 4.0 -> 84.9 x 4.0 x 0.02466 =
    # 8.3746; DN100 114.3 x 4.5 -> 109.8 x 4.5 x 0.02466 = 12.1845
    assert tubes.mass_kg_m(0.0889, 0.0040) == pytest.approx(8.3746, rel=2e-4)
    assert tubes.mass_kg_m(0.1143, 0.0045) == pytest.approx(12.1845, rel=2e-4)
    # and from the ring's area pi/4 (D^2 - d^2) at 7850 kg/m^3
    for t in tubes.tubes("en10255") + tubes.tubes("gbt3091"):
        assert t.mass_kg_m == pytest.approx(7850.0 * TubeSection(t.d_out_m, t.d_in_m).area_m2, rel=1e-12)
    # the same DN80 in both series: its safety factor goes with the yield, 235 / 195
    a, b = (next(t for t in tubes.tubes(s) if t.dn == 80) for s in ("gbt3091", "en10255"))
    la, lb = (sizing.tube_load("middle", 3000.0, 60.0, 7.93e10, t.d_out_m, t.d_in_m, t.yield_Pa) for t in (a, b))
    assert la.safety_factor / lb.safety_factor == pytest.approx(235.0 / 195.0)


def test_bending_between_arches_is_small_beside_torsion_by_hand():
    # the 60 m template's 76 x 4 mm tube under snow: the full roll, 7.4 kg/m^2 x 8.3 m plus 7.08 kg/m of
    # tube, 672.0 N/m; over arches 1 m apart w s^2 / 10 = 67.2 N m; J = 1.1762e-6 m^4, so
    # sigma = M D / J = 67.2 x 0.076 / 1.1762e-6 = 4.34 MPa, against torsion tau = 2250 N m x 0.038 / J
    # = 72.7 MPa from the middle of a 4500 N m load: von Mises sqrt(4.34^2 + 3 x 72.7^2) = 126.0 MPa
    m = sizing.bending_moment_Nm(672.02, 1.0)
    assert m == pytest.approx(67.2, rel=1e-3)
    ld = sizing.tube_load("middle", 4500.0, 60.0, 7.93e10, 0.076, 0.068, 235e6, m)
    assert ld.bending_Pa == pytest.approx(4.342e6, rel=1e-3) and ld.shear_Pa == pytest.approx(72.70e6, rel=1e-3)
    assert ld.safety_factor == pytest.approx(235.0 / 126.00, rel=1e-3)
    # bending costs the safety factor 0.06 %: negligible, but counted
    plain = sizing.tube_load("middle", 4500.0, 60.0, 7.93e10, 0.076, 0.068, 235e6)
    assert 1.0 - ld.safety_factor / plain.safety_factor == pytest.approx(0.0006, abs=1e-4)


@pytest.mark.parametrize("layout", sizing.LAYOUTS)
def test_shaft_torsion_by_numerical_statics(layout):
    """The quilt's torque spread evenly over the shaft, balanced by the drive points; the
    torsion T(x) integrated numerically and its twist by the trapezoid rule, against
    sizing.shaft_load's closed forms (largest torsion, twist, twist per metre)."""
    length, torque, g, j, r = 60.0, 3000.0, 7.93e10, 1.176e-6, 0.038
    x = np.linspace(0.0, length, 600001)
    q = torque / length
    if layout == "one_end":
        tx = q * (length - x)                        # driven at x = 0
    elif layout == "middle":
        tx = q * (0.5 * length - np.abs(x - 0.5 * length))  # from the middle outwards, zero at the ends
    else:
        tx = q * np.abs(0.5 * length - x)            # both ends drive, zero in the middle
    half = x <= (length if layout == "one_end" else 0.5 * length)
    if layout == "middle":
        half = x >= 0.5 * length
    twist = np.trapezoid(tx[half], x[half]) / (g * j)
    ld = sizing.shaft_load(layout, torque, length, g, j, r, 235e6)
    assert ld.max_torsion_Nm == pytest.approx(tx.max(), rel=1e-6)
    assert ld.twist_rad == pytest.approx(twist, rel=1e-5)
    assert ld.twist_rate_rad_m == pytest.approx(tx.max() / (g * j), rel=1e-6)


def test_brake_at_the_motor_side_by_hand():
    # 3600 N m held at the output through 1043:1, brake factor 2: 2 x 3600 / 1043 = 6.90 N m at the
    # motor, so the 8 N m size
    need = sizing.brake_at_motor_Nm(3600.0, 1043.0, 2.0)
    assert need == pytest.approx(6.903, rel=1e-3)
    assert sizing.brake_size_Nm(need) == 8.0 and sizing.brake_size_Nm(1e6) is None


def _liaoshen():
    sc = scenario_io.load("liaoshen_60x8")
    assert sc.drive.speed_deg_s == 8.2 and sc.motor.rated_slip == 0.05 and sc.shaft.min_safety_factor == 2.0
    return sc


def test_the_searchs_choice_on_a_case_small_enough_to_enumerate_by_hand():
    """One operating condition (RMS 600, design peak and restart 2000, holding 800 N m, 2.4 kg/m^2,
    radius 0.25 m), the middle or both ends, helical gears only, DN50 or DN80 (GB/T 3091), on the
    60 m template. By hand: 8.2 deg/s = 0.143117 rad/s; 1425 r/min over it, 1042.7:1 in 4 helical
    stages, 0.975^4 = 0.90368, so a rating gives 6.3143 N m per W. The overload governs (2000 / 1.6 =
    1250 N m from the middle: 198 W -> 250 W; 625 N m each at both ends: 99 W -> 2 x 120 W). Each
    layout's tube carries 1000 N m over 30 m: DN50 60.3 x 3.8 (J = 5.4071e-7 m^4) reaches
    235 MPa / sqrt(2.76^2 + 3 x 55.76^2) = 2.43 >= 2, and trails 0.25 m x 1000 x 30 / (2 G J)
    = 87 mm <= 150: feasible. Cost 250 x kW + kg: two ends on DN50, 60 + 317.7 = 377.7; the
    middle on DN50, 62.5 + 317.7 = 380.2, the runner-up, 2.5 dearer by 0.01 kW."""
    sc = _liaoshen()
    load = [drive_design.CaseLoad("dry", True, 600.0, 2000.0, 2000.0, 800.0, 2.4, 0.25, 5.0, recurs=False)]
    gb = {t.dn: t for t in tubes.tubes("gbt3091")}
    pool = [(gb[50], load), (gb[80], load)]
    designs, feasible, picks = design_search.evaluate_all(sc, pool, ("middle", "two_ends"), ("helical",))
    assert len(designs) == 4 and len(feasible) == 4
    win, runner = picks
    assert (win.layout, win.tube.dn, win.motor.power_W, win.motors) == ("two_ends", 50, 120.0, 2)
    assert (runner.layout, runner.tube.dn, runner.motor.power_W) == ("middle", 50, 250.0)
    assert win.cost == pytest.approx(60.0 + 60 * (60.3 - 3.8) * 3.8 * 0.02466, rel=1e-4)
    assert runner.cost - win.cost == pytest.approx(2.5, rel=1e-9)
    assert win.motor.governing == "overload"
    assert win.shaft["shaft_safety_factor"] == pytest.approx(2.43, abs=0.01)
    assert win.shaft["edge_lag_mm"] == pytest.approx(87.5, rel=2e-3)
    assert design_search.pareto(designs) == [win]  # it beats every other on power and on mass
    # a load half again as large breaks DN50 (1500 N m: 235 / 144.9 = 1.62 < 2); DN65 76.1 x 4.0
    # (J = 1.1811e-6 m^4: tau = 1500 x 0.03805 / J = 48.3 MPa, 235 / 83.7 = 2.8) is the lightest that holds
    big = [drive_design.CaseLoad("dry", True, 900.0, 3000.0, 3000.0, 800.0, 2.4, 0.25, 5.0, recurs=False)]
    best = drive_design.lightest(sc, big, "two_ends", "helical", "gbt3091", given_first=False)
    assert best.tube.dn == 65 and best.feasible and best.shaft["shaft_safety_factor"] == pytest.approx(2.81, abs=0.01)


def test_a_non_operating_condition_sizes_the_shaft_and_the_brake_not_the_motor():
    sc = _liaoshen()
    dry = drive_design.CaseLoad("dry", True, 600.0, 2000.0, 2000.0, 800.0, 2.4, 0.25, 5.0, recurs=False)
    snow = drive_design.CaseLoad("snow", False, 1800.0, 6000.0, 6000.0, 4000.0, 7.4, 0.25, 5.0, recurs=False)
    d = drive_design.evaluate(sc, [dry, snow], "middle", "helical", drive_design.given_tube(sc))
    alone = drive_design.evaluate(sc, [dry], "middle", "helical", drive_design.given_tube(sc))
    assert d.motor.power_W == alone.motor.power_W  # the motor is the dry one's
    assert d.checks["strength"][1] == "snow" and d.shaft["shaft_safety_factor"] < alone.shaft["shaft_safety_factor"]
    assert d.brake_case == "snow" and d.brake_required_Nm == pytest.approx(2.0 * 4000.0 / d.gear.ratio)
    assert "twist" in d.checks and d.checks["twist"][1] == "dry"  # the twist in operation only
    # the snow asks 6000 N m, but the motor (250 W: 0.975^4 x 250 / 0.143117 = 1578.6 N m rated)
    # stalls at 2.5 x 1578.6 = 3946.4 N m first; half of that from the middle on the 76 x 4 mm tube:
    # tau = 1973.2 x 0.038 / 1.1762e-6 = 63.75 MPa, with the snow roll's 4.34 MPa of bending,
    # 235 / sqrt(4.34^2 + 3 x 63.75^2) = 2.127
    assert d.motor.power_W == 250.0 and d.shaft["stalls_in"] == "snow"
    assert d.shaft["stall_Nm"] == pytest.approx(3946.4, rel=1e-4)
    assert d.shaft["shaft_safety_factor"] == pytest.approx(2.127, rel=1e-3)
