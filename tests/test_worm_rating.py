"""A worm stage's friction and rating (issue 39): AGMA 6034-B92's fits are piecewise, and each
piece must meet the next where the standard switches (a mistyped coefficient breaks that); the
friction at the issue's hand-checked point; the stage's geometry; and a design whose worm is the
smallest size that carries its loads."""

import math

import pytest

from quiltroll import drive_design, gearbox, scenario_io, worm_rating
from quiltroll.drive_design import CaseLoad

FPM = 0.00508  # m/s in a foot a minute
IN = 0.0254


def test_the_fits_meet_where_the_standard_switches_piece():
    eps = 1e-9
    # friction at 10 ft/min (0.0508 m/s): the two pieces 0.0894 and 0.0875, within 3 %
    lo, hi = worm_rating.friction(10 * FPM * (1 - eps)), worm_rating.friction(10 * FPM * (1 + eps))
    assert hi == pytest.approx(lo, rel=0.03)
    # the ratio factor at 20 and 76 (0.820 / 0.819, 0.644 / 0.648)
    for r in (20.0, 76.0):
        assert worm_rating.ratio_factor(r * (1 + eps)) == pytest.approx(worm_rating.ratio_factor(r), rel=0.01)
    # the velocity factor at 700 and 3000 ft/min (0.305 / 0.316, 0.138 / 0.133)
    for v in (700.0, 3000.0):
        assert worm_rating.velocity_factor(v * FPM * (1 + eps)) == pytest.approx(
            worm_rating.velocity_factor(v * FPM * (1 - eps)), rel=0.04)
    # the materials factor of each casting is 1000 up to its diameter, and its falling piece starts there
    big = 4.0 * IN  # a centre distance past the small-size rule
    for casting, d_in in (("sand", 2.5), ("chill", 8.0), ("centrifugal", 25.0)):
        assert worm_rating.materials_factor(big, d_in * IN * (1 - eps), casting) == 1000.0
        assert worm_rating.materials_factor(big, d_in * IN * (1 + eps), casting) == pytest.approx(1000.0, abs=1.0)
    # at rest the friction is AGMA's 0.15; it falls with the speed
    assert worm_rating.friction(0.0) == 0.15
    mus = [worm_rating.friction(v) for v in (0.01, 0.1, 0.3, 1.0, 5.0)]
    assert mus == sorted(mus, reverse=True)


def test_the_issues_hand_figures_for_the_60m_worm():
    # issue 39: the 60 m worm at 137 r/min slides at about 0.3 m/s, where bronze on steel runs at
    # mu 0.064, so eta 0.55 with two helical stages; at rest (mu 0.10) tan 5 / tan(5 + 5.71) x 0.975^2 = 0.44
    assert worm_rating.friction(0.3) == pytest.approx(0.064, abs=5e-4)
    box = gearbox.design("helical_worm", 1043.0, math.radians(5.0), 0.10, worm_rating.friction(0.3))
    assert box.efficiency == pytest.approx(0.55, abs=0.005)
    assert box.start_efficiency == pytest.approx(0.44, abs=0.005)


def test_a_stages_geometry_and_speeds():
    # the wheel's diameter over the worm's is the ratio times tan(lead), and the two make 2 C
    st = worm_rating.stage(0.160, 100.0, math.radians(5.0), 137.0)
    assert st.wheel_m / st.worm_m == pytest.approx(100.0 * math.tan(math.radians(5.0)), rel=1e-12)
    assert st.worm_m + st.wheel_m == pytest.approx(0.320, rel=1e-12)
    # sliding speed, from the kinematics of the mesh: the two pitch-line speeds are at right angles
    # (crossed axes), so the flanks slide at the length of their difference, sqrt(v_worm^2 + v_wheel^2),
    # the wheel turning at 137 / 100 r/min
    v_worm = math.pi * st.worm_m * 137.0 / 60.0
    v_wheel = math.pi * st.wheel_m * 137.0 / 100.0 / 60.0
    assert st.sliding_m_s == pytest.approx(math.hypot(v_worm, v_wheel), rel=1e-12)
    # a helical-worm box's worm turns at the motor's speed over the helical stages: 1425 / (3.23 x 3.23)
    box = gearbox.design("helical_worm", 1043.0, math.radians(5.0), 0.15, 0.05)
    assert box.input_rpm(1425.0)[-1] == pytest.approx(1425.0 / 10.43, rel=1e-12)
    # each stage's output torque drives the rest: the input stage's is the output's over the later stages
    t = box.output_torques_Nm(1000.0)
    last = box.stages[-1]
    assert t[-1] == 1000.0 and t[-2] == pytest.approx(1000.0 / (last.ratio * last.efficiency))


def test_a_larger_stage_is_rated_higher_and_runs_at_less_friction():
    lead = math.radians(5.0)
    stages = [worm_rating.stage(c, 100.0, lead, 137.0) for c in worm_rating.CENTRE_DISTANCES_M]
    ratings = [s.rating_Nm for s in stages]
    assert ratings == sorted(ratings)
    # a bigger worm slides faster at the same speed: its friction is lower
    assert [s.friction for s in stages] == sorted((s.friction for s in stages), reverse=True)


def test_the_design_takes_the_smallest_worm_that_carries_its_loads():
    sc = scenario_io.load("liaoshen_60x8")
    loads = [CaseLoad("dry", True, 900.0, 1600.0, 1700.0, 800.0, 4.0, 0.15, 20.0)]
    d = drive_design.evaluate(sc, loads, "two_ends", "helical_worm", drive_design.given_tube(sc))
    worst = max(d.checks[k][0] for k in ("gear_duty", "gear_peak", "gear_stall"))
    assert worst <= 1.0
    k = worm_rating.CENTRE_DISTANCES_M.index(d.worms[-1].centre_m)
    assert k > 0
    # one size smaller fails one of the three: the stall at the chosen motor's breakdown torque, the
    # peak per motor, or the service factor (0.8) times the RMS
    w = worm_rating.stage(worm_rating.CENTRE_DISTANCES_M[k - 1], d.gear.stages[-1].ratio, math.radians(5.0),
                          d.gear.input_rpm(d.motor_speed_rpm)[-1])
    # the smaller box's worm runs at more friction: its efficiency is lower, so its motor is at least
    # the chosen one's rating, and its stall at least that motor's breakdown torque through it
    small = gearbox.design("helical_worm", d.gear.ratio, math.radians(5.0), 0.15, w.friction)
    stall = sc.motor.breakdown_factor * small.efficiency * d.motor.power_W / d.output_speed_rad_s
    stage_of = small.output_torques_Nm
    assert max(stage_of(stall)[-1] / sc.sizing.gear_peak_factor, 1600.0 / 2, 0.8 * 900.0 / 2) > w.rating_Nm
