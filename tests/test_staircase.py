"""The staircase's measures (quiltroll.staircase) on a staircase drawn by hand: half-sine ramps of
known rise and width, and a torque bump of known height during each climb."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quiltroll import staircase


def _drawn(width_deg=60.0, rise_m=0.012, bump_Nm=3.0):
    theta = np.arange(0.0, 2200.0, 0.1)
    centres = [300.0, 660.0, 1020.0, 1380.0, 1740.0]
    height, torque = np.full_like(theta, 0.05), np.full_like(theta, 10.0)
    for k, c in enumerate(centres):
        x = np.clip((theta - c) / width_deg, -0.5, 0.5)
        height += rise_m * (1 + k * 0.1) * 0.5 * (1 + np.sin(math.pi * x))
        torque += bump_Nm * np.where(np.abs(theta - c) < 0.5 * width_deg, np.cos(math.pi * (theta - c) / width_deg), 0.0)
    return theta, height, torque, centres


def test_each_climb_of_a_drawn_staircase_is_measured_by_hand():
    """A half-sine ramp 0.5 (1 + sin(pi x)) over x in (-1/2, 1/2) passes 10 % and 90 % at
    x = -/+ asin(0.8) / pi: its 10-90 width is 2 asin(0.8) / pi of the ramp's. The rises grow by
    10 % a climb; the torque's bump is 3 N m over a flat 10 N m (no averaging window); the
    climbs whose turn is cut by the channels' ends are left out (all five are whole here)."""
    theta, height, torque, centres = _drawn()
    got = staircase.climbs(theta, height, torque, thickness_m=0.015, window_deg=0.0, smooth_deg=0.0)
    assert len(got) == 5 and not any(c["foot"] for c in got)
    assert [c["drive_deg"] for c in got] == pytest.approx(centres, abs=0.5)
    assert [c["rise_m"] for c in got] == pytest.approx([0.012 * (1 + 0.1 * k) for k in range(5)], rel=1e-9)
    assert [c["ramp_deg"] for c in got] == pytest.approx([60.0 * 2 * math.asin(0.8) / math.pi] * 5, abs=0.05)
    assert [c["extra_Nm"] for c in got] == pytest.approx([3.0] * 5, abs=1e-3)
    # the ramp's steepest slope, at its middle: (pi / 2) rise / width, per radian
    steepest = [math.pi / 2 * 0.012 * (1 + 0.1 * k) / math.radians(60.0) for k in range(5)]
    assert [c["rate_m_rad"] for c in got] == pytest.approx(steepest, rel=1e-3)


def test_the_extra_torque_is_over_the_line_between_the_plateaus():
    """The torque steps up by 1 N m through each climb (a half-sine, like the height) under the
    3 N m bump 3 cos(pi x). Its peak lies where (pi / 2) cos(pi x) = 3 pi sin(pi x), tan(pi x) = 1/6;
    the plateaus' line runs from 10 N m at 150 deg before the centre to 11 N m at 150 deg after."""
    theta, height, torque, centres = _drawn()
    for c in centres:
        x = np.clip((theta - c) / 60.0, -0.5, 0.5)
        torque = torque + 0.5 * (1 + np.sin(math.pi * x))
    got = staircase.climbs(theta, height, torque, thickness_m=0.015, window_deg=0.0, smooth_deg=0.0)
    assert len(got) == 5
    xp = math.atan(1 / 6) / math.pi
    step = 0.5 * (1 + math.sin(math.pi * xp)) + 3 * math.cos(math.pi * xp)
    line = 10.5 + 60.0 * xp / 300.0
    for k, c in enumerate(got):
        base = 10.0 + k          # the steps of the climbs before this one
        assert c["at_peak_deg"] == pytest.approx(centres[k] + 60.0 * xp, abs=staircase.GRID_DEG / 2)
        assert c["extra_Nm"] == pytest.approx(base + step - (base + line - 10.0), abs=2e-3)


def test_a_smooth_spiral_has_no_climb_and_a_cut_turn_is_left_out():
    """A roll that grows evenly (no step: h / 360 per degree) has no climb; cut the channels 100
    deg after the first climb and that climb's turn is not whole."""
    theta = np.arange(0.0, 1800.0, 0.5)
    assert staircase.climbs(theta, 0.05 + 0.015 * theta / 360, np.full_like(theta, 10.0), thickness_m=0.015,
                            window_deg=0.0, smooth_deg=0.0) == []
    theta, height, torque, _ = _drawn()
    keep = theta < 400.0
    assert staircase.climbs(theta[keep], height[keep], torque[keep], thickness_m=0.015, window_deg=0.0,
                            smooth_deg=0.0) == []


def test_averaging_windows_and_the_roofs_foot():
    """The torque averaged over a window of w deg turns the bump 3 cos(pi x) over 60 deg into its
    mean over the window at the peak: 3 sin(pi w / 120) / (pi w / 120) for w = 30 deg (by
    integration). Smoothing the height keeps each rise (the plateaus are flat). A jump of the
    height at a kink of the roof (a 20 deg slope step) is no climb, and the climb whose turn
    spans it says so; a record that is not finite is left out."""
    theta, height, torque, centres = _drawn()
    got = staircase.climbs(theta, height, torque, thickness_m=0.015, window_deg=30.0, smooth_deg=10.0)
    q = math.pi * 30.0 / 120.0
    assert [c["extra_Nm"] for c in got] == pytest.approx([3 * math.sin(q) / q] * 5, abs=2e-3)
    assert [c["rise_m"] for c in got] == pytest.approx([0.012 * (1 + 0.1 * k) for k in range(5)], rel=1e-9)
    slope = np.where(theta < 1250.0, 0.0, 20.0)
    kinked = height + np.where(theta < 1250.0, 0.0, 0.02)
    torque[5] = np.nan
    got = staircase.climbs(theta, kinked, torque, thickness_m=0.015, window_deg=0.0, smooth_deg=10.0,
                           slope_deg=slope)
    assert [c["drive_deg"] for c in got] == pytest.approx(centres, abs=0.5)
    assert [c["foot"] for c in got] == [False, False, False, True, False]
    assert staircase.climbs([], [], [], thickness_m=0.015, window_deg=0.0) == []
