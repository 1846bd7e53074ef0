"""The semi-analytic roll's two assumptions it cannot settle (quiltroll.roll_layers, issue 37 item 3),
each against a second method or a limit: the turns pressed by their winding tension solved as a
system of equations by a root finder (the code iterates a fixed point), the tension the first turn
enters with from the roll's balance on the level apron, and the step's ramp carried outward as an
angle in its limit, where each turn's own bending gives a narrower one."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy import integrate, optimize

from quiltroll import felt_law, roll_layers, roll_model as rm, scenario_io
from quiltroll.geometry import build_profile

G = 9.81   # the package's g (quiltroll.theory)


def _inputs(**quilt):
    sc = scenario_io.load(None)
    return rm.RollInputs.from_scenario(sc.replace(quilt=quilt) if quilt else sc), sc


def _weight_pressure(inner_N, radius_m, width_m):
    """A pin in a bore: p0 cos(phi) over the lower half carries the weight (p0 by integration),
    averaged over the whole turn."""
    carried = integrate.quad(lambda f: math.cos(f) ** 2 * radius_m * width_m, -math.pi / 2, math.pi / 2)[0]
    p0 = inner_N / carried
    return integrate.quad(lambda f: p0 * math.cos(f), -math.pi / 2, math.pi / 2)[0] / (2 * math.pi)


def _band_pressure(pull_N_m, radius_m):
    """Bands outside a cylinder of radius r pulling with ``pull`` [N/m] in all: cut the roll through
    its axis; the half below carries twice the pull, balanced by the pressure's vertical part over
    the half cylinder, the integral of p cos(phi) r dphi (by quadrature)."""
    return 2.0 * pull_N_m / integrate.quad(lambda f: math.cos(f) * radius_m, -math.pi / 2, math.pi / 2)[0]


def test_wound_tension_presses_the_inner_turns_as_a_root_finder_solves_it():
    """Three turns wound at 30, 50 and 70 N/m on a soft felt. Turn m, while turn n winds, carries
    its weight's pressure and the bands outside it: the complete turns m < j < n in full and
    itself through its thickness, half its own (by the half-roll balance at its midline). The
    felt law gives its thickness. Solved here for all thicknesses at once with scipy's root
    finder on P(eps) = p (the code inverts the law and iterates), turn by turn, with the quilt
    wound by each turn from the turns before."""
    inp, _ = _inputs(compression_modulus_Pa=2000.0, compression_exponent=0.4)
    tension, h, r0, width = (30.0, 50.0, 70.0), 0.015, 0.033, 3.0
    inp = replace(inp, winding_tension_N_m=tension)
    r_n, h_n, s_n = roll_layers.compressed_layers(inp, 3)
    wound = 0.0
    for n in range(3):
        def residual(t):
            surface = r0 + np.concatenate([[0.0], np.cumsum(t[:-1])])
            mid = surface + t / 2
            out = []
            for m in range(n + 1):
                inner = (16.08 + inp.areal_density_kg_m2 * width * wound_by[m]) * G
                pull = 0.5 * tension[m] + sum(tension[j] for j in range(m + 1, n))
                p = _weight_pressure(inner, surface[m] + h / 2, width) + _band_pressure(pull, mid[m])
                out.append(felt_law.pressure_Pa(1 - t[m] / h, 2000.0, 0.4) - p)
            return out

        wound_by = [float(s) for s in s_n[: n + 1]]
        t = optimize.fsolve(residual, np.full(n + 1, 0.9 * h), xtol=1e-13)
        assert r_n[n] == pytest.approx(r0 + t[:-1].sum(), rel=1e-9)
        assert h_n[n] == pytest.approx(t[-1], rel=1e-9)
        wound += 2 * math.pi * (r_n[n] + h_n[n] / 2)
        if n + 1 < 3:
            assert s_n[n + 1] == pytest.approx(wound, rel=1e-12)
    weight_only = roll_layers.compressed_layers(replace(inp, winding_tension_N_m=None), 3)
    assert np.all(r_n[1:] < weight_only[0][1:])      # the tension packs the roll tighter


def test_no_tension_and_a_rigid_quilt_are_the_limits():
    """A tension of zero is the weight-only spiral; a rigid quilt keeps every turn ``h`` thick
    (Eq. 12's spiral) whatever it is wound with."""
    inp, _ = _inputs()
    base = roll_layers.compressed_layers(inp, 6)
    zero = roll_layers.compressed_layers(replace(inp, winding_tension_N_m=(0.0,)), 6)
    for a, b in zip(base, zero, strict=True):
        assert np.array_equal(a, b)
    rigid = roll_layers.compressed_layers(replace(inp.rigid(), winding_tension_N_m=(500.0,)), 6)
    assert np.allclose(rigid[1], 0.015, rtol=0, atol=0)
    assert rigid[0] == pytest.approx(0.033 + 0.015 * np.arange(6), rel=1e-12)


def test_the_first_turn_enters_with_the_pull_that_moves_the_roll_on_the_apron():
    """The default's first turn winds on the level apron (its 0.25 m of quilt within the apron's
    1 m): the roll's balance along the ground puts the quilt's pull at the rolling resistance
    alone, k W g / L, with the roll's weight growing evenly through the turn (its mean: the shaft
    and half the turn's quilt)."""
    inp, sc = _inputs()
    tension = roll_layers.winding_tensions_N_m(inp, build_profile(sc.greenhouse, sc.base_dir), 10)
    turn = 2 * math.pi * (0.033 + 0.5 * roll_layers.compressed_layers(inp, 1)[1][0])
    assert turn < 1.0
    assert tension[0] == pytest.approx(0.05 * (16.08 + 1.5 * 3.0 * turn / 2) * G / 3.0, rel=1e-9)


def test_the_tension_is_the_pull_behind_the_drive_torque():
    """A second method: the drive torque's lift and rolling terms are the moment of the quilt's pull
    about the axis, T L r (Eq. 6's balance; the model on a tilting track frame, so no curvature
    factor). Averaged over each whole turn on the roof, with 40 kg of frames towed on rails, the
    winding tension equals (lift + rolling) / (L r) to the turn's sampling (16 points against the
    model's 720)."""
    inp, sc = _inputs()
    inp = replace(inp, towed_mass_kg=40.0, drive_frame="track", step=False)
    prof = build_profile(sc.greenhouse, sc.base_dir)
    tension = roll_layers.winding_tensions_N_m(inp, prof, 10)
    ch = rm.roll_up(inp, prof)
    pull = (ch["torque_lift_Nm"] + ch["torque_rolling_Nm"]) / (inp.width_m * ch["roll_radius_m"])
    turn = (np.radians(ch["winding_angle_deg"]) // (2 * math.pi)).astype(int)
    for n in range(2, int(turn.max())):
        assert tension[n] == pytest.approx(pull[turn == n].mean(), rel=5e-3), n


def test_the_ramp_carried_as_an_angle_keeps_the_first_turns_width():
    """On the default the turns' own bending gives ramps that narrow in angle outward (the drape
    grows as n^(1/4), the radius about as n). Carried as an angle, each turn keeps the first
    turn's angular width, L_n = L_0 R_n / R_0, and never less than its own bending's."""
    inp, _ = _inputs()
    r_n, h_n, s_n = roll_layers.compressed_layers(inp, 6)
    local = roll_layers.layer_drapes(inp, r_n, h_n, s_n)
    carried = roll_layers.layer_drapes(replace(inp, drape="angle"), r_n, h_n, s_n)
    assert np.all(np.diff(local / r_n) < 0)           # the precondition of the limit
    assert carried == pytest.approx(local[0] * r_n / r_n[0], rel=1e-12)
    assert np.all(carried >= local)


def test_the_band_holds_the_models_own_peak_and_each_piece_lowers_it():
    """The band's four cases on the default: the model's own (weight only, each turn's own ramp)
    is its upper end; a tighter roll (tension) has a shorter lever and a wider ramp a gentler
    climb, so each piece alone lowers the peak, and both together lower it most."""
    _, sc = _inputs()
    fig = rm.figures(sc)
    c = fig["band_cases"]
    assert fig["peak_1s_band_Nm"] == [c["tension_angle"][0], c["weight_local"][0]]
    assert c["weight_local"][0] == fig["peak_1s_Nm"]
    assert c["tension_local"][0] < c["weight_local"][0] and c["weight_angle"][0] < c["weight_local"][0]
    assert c["tension_angle"][0] < min(c["tension_local"][0], c["weight_angle"][0])
    assert fig["mean_band_Nm"][0] <= fig["mean_torque_Nm"] <= fig["mean_band_Nm"][1]


@pytest.mark.parametrize("scenario", [None, "thin_shaft_points.toml"])
def test_the_band_is_converged_on_its_grid(scenario):
    """The band's cases on their 2 deg grid against eight times finer: the 1 s peaks within 0.15 %
    and the means within 0.1 % (measured: under 0.1 % and 0.05 %)."""
    from pathlib import Path

    sc = scenario_io.load(Path(__file__).parents[1] / "examples" / scenario if scenario else None)
    inp = rm.RollInputs.from_scenario(sc)
    prof = build_profile(sc.greenhouse, sc.base_dir)
    coarse = rm.band(inp, prof)["band_cases"]
    fine = rm.band(inp, prof, points_per_turn=8 * rm.BAND_POINTS_PER_TURN)["band_cases"]
    for name, (peak, mean) in coarse.items():
        assert peak == pytest.approx(fine[name][0], rel=1.5e-3), name
        assert mean == pytest.approx(fine[name][1], rel=1e-3), name
