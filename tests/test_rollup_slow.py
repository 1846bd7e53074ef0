"""Whole roll-ups (minutes each): marked slow, run by CI after the default suite."""

import numpy as np
import pytest

from quiltroll import engine, scenario_io

pytestmark = pytest.mark.slow

RIGID = {"fragment_shape": "box", "compression_modulus_Pa": 0.0, "clamp_length_m": 0.0}
"""These whole roll-ups check the paper's rigid-fragment model (the default until issue 26: box
fragments on MuJoCo's contacts, the ball tie), with the figures measured on it; the felt default's
convergence is the README's ("The quilt model")."""


def test_default_3d_rollup_is_stable_and_matches_reduced_model():
    # the paper's setup, 35 x 10 fragments, to the end of the roll-up (the default's grid until
    # issue 24: examples/paper_grid.toml)
    sc = scenario_io.default().replace(quilt={"rows": 35, "row_grading": "uniform", "grid": "full", **RIGID},
                                   numerics={"max_penetration_m": 0.01})
    full = engine.simulate(sc)
    s = full.summary.to_dict()
    assert s["stable"] and s["stop_reason"] == "wound"
    ch = full.channels
    assert ch["rolled_length_m"][-1] >= sc.quilt.length_m - sc.numerics.stop_margin_m
    # the roll ends high on the roof, where the slope approaches the ridge's 10 deg
    assert ch["slope_deg"][-1] < 20.0
    # no interpenetration beyond 20 % of the quilt thickness
    assert ch["max_penetration_m"].max() < 0.2 * sc.quilt.thickness_m
    # symmetric quilt and drive: one column of full width carries the same load; mean torque
    # within 1 % (measured 0.15 %), the 1 s peak within 5 % (measured 3.4 %: 30.91 against 31.98
    # N m). The raw maximum is one stick-slip event of a rigid box, no load figure: on friction
    # that holds (issue 37) it is 34.52 against 36.94 N m (-6.5 %); on the old creeping friction
    # 30.22 against 29.84 (the 1 s peaks 28.78 and 29.03), when this test compared it
    one = engine.simulate(sc.replace(quilt={"columns": 1})).summary.to_dict()
    assert s["mean_torque_Nm"] == pytest.approx(one["mean_torque_Nm"], rel=0.01)
    assert s["peak_1s_Nm"] == pytest.approx(one["peak_1s_Nm"], rel=0.05)
    # the laid quilt slept (the default, numerics.sleep_ahead_m): the whole quilt awake carries
    # the same load, mean within 0.5 % and peak within 2 % (measured 0.01 % and 0.2 % on friction
    # that holds), and the sleepers stayed put (under 0.05 mm; measured 0.002 mm)
    assert s["sleep"]["asleep_at_start"] > 250 and s["sleep"]["max_creep_m"] < 5e-5
    awake = engine.simulate(sc.replace(numerics={"sleep_ahead_m": 0})).summary.to_dict()
    assert s["mean_torque_Nm"] == pytest.approx(awake["mean_torque_Nm"], rel=5e-3)
    assert s["max_torque_Nm"] == pytest.approx(awake["max_torque_Nm"], rel=0.02)


def test_full_rollup_converges_towards_theory():
    # Table 2 case 4 (200 cm quilt on the roof), one column, with the paper's free revolute joints
    # (no bending stiffness: the quasi-static theory has none): the mean torque over the whole
    # roll-up approaches the theory as the rows are refined (measured: 1.24x at 35, 1.056x at 130
    # rows) and the ripple about the theory shrinks (2.50 -> 1.23 N m). With the felt's bending
    # (D = 0.02 N m, the default) the finer rows bend over the quilt's leading edge once a turn
    # and the ripple grows instead (2.29 -> 2.98 N m): the theory does not describe that.
    ratios, ripple = {}, {}
    for rows in (35, 70, 130):
        sc = scenario_io.default().replace(quilt={"length_m": 2.0, "columns": 1, "rows": rows, "row_grading": "uniform",
                                              "bending_stiffness_Nm": 0.0, **RIGID},
                                       greenhouse={"apron_m": 0.0}, numerics={"max_penetration_m": 0.01})
        res = engine.simulate(sc)
        assert res.summary.stable and res.summary.stop_reason == "wound"
        on = res.channels["t_s"] > 3.0
        tq, th = res.channels["torque_Nm"][on], res.channels["theory_torque_Nm"][on]
        ratios[rows] = tq.mean() / th.mean()
        ripple[rows] = np.std(tq - th)
    assert ratios[130] < ratios[70] < ratios[35]
    assert ripple[130] < ripple[35]
    assert abs(ratios[130] - 1.0) < abs(ratios[70] - 1.0)


def test_graded_and_uniform_rows_wind_the_same_curve():
    # the roof from points with a 48 mm shaft (examples/thin_shaft_points.toml), one column, 130
    # rows either way: equal rows (1.5 cm) and rows graded to the roll (1.5-1.8 cm) give the same
    # load curve. Means of 5 s windows within 5 % of the 1 s peak (measured 2.1 %), mean torque
    # within 2 % (measured 0.2 %), 1 s peaks within 5 % (measured 2.1 %)
    from pathlib import Path

    from quiltroll import scenario_io, studies

    base = scenario_io.load(Path(__file__).parent.parent / "examples" / "thin_shaft_points.toml").replace(
        quilt=RIGID, numerics={"max_penetration_m": 0.01})
    runs = {g: engine.simulate(base.replace(quilt={"rows": 130, "row_grading": g, "columns": 1}))
            for g in ("uniform", "roll")}
    for res in runs.values():
        assert res.summary.stable and res.summary.stop_reason == "wound"
    a, b = runs["uniform"].channels, runs["roll"].channels
    end = min(a["t_s"][-1], b["t_s"][-1]) - 5.0
    peak = studies.smoothed(a, 1.0).max()
    for start in np.arange(3.0, end, 5.0):
        means = [ch["torque_Nm"][(ch["t_s"] >= start) & (ch["t_s"] < start + 5.0)].mean() for ch in (a, b)]
        assert abs(means[0] - means[1]) < 0.05 * peak, start
    assert runs["roll"].summary.mean_torque_Nm == pytest.approx(runs["uniform"].summary.mean_torque_Nm, rel=0.02)
    assert studies.smoothed(b, 1.0).max() == pytest.approx(peak, rel=0.05)


# The 60 m template's grid on the rigid fragments (166 against 250 rows, the whole roll-up: 1567 s
# of CI) is bench/full_scale_grid.py since 25 December 2026 (docs/assumptions.md).
