"""``quiltroll size`` end to end on a small 1:5 case: the outputs, the table's own consistency,
the layouts' relations by hand, and bad input."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from quiltroll import cli, scenario_io, sizing

SMALL = """[quilt]
length_m = 1.0
rows = 20
grid = "reduced"
[greenhouse]
apron_m = 0.0
[conditions.dry]
[conditions.heavy_snow]
kind = "snow"
snow_depth_m = 0.2
"""


@pytest.fixture(scope="module")
def sized(tmp_path_factory):
    d = tmp_path_factory.mktemp("size")
    (d / "s.toml").write_text(SMALL)
    assert cli.main(["size", str(d / "s.toml"), "--out", str(d / "out"), "--jobs", "2"]) == 0
    return d / "out"


def test_size_writes_table_json_report_and_figures(sized):
    for name in ("sizing.csv", "sizing.json", "report.md", "torque_dry.png", "torque_heavy_snow.png",
                 "dry/summary.json", "heavy_snow/summary.json"):
        assert (sized / name).exists(), name
    info = json.loads((sized / "sizing.json").read_text())
    assert info["answer"].startswith("For this greenhouse:") and "governing case: heavy_snow" in info["answer"]
    assert (sized / "report.md").read_text().count(info["answer"]) == 1


def test_layouts_and_motors_by_hand(sized):
    info = json.loads((sized / "sizing.json").read_text())
    t = pd.DataFrame(info["rows"])  # full precision
    for cond, g in t.groupby("condition"):
        g = g.set_index("layout")
        # the design torque: the 1 s peak plus its change from the companion on half the 20 rows
        assert (g["rows"] == 20).all() and (g["companion_rows"] == 10).all()
        one = g.loc["one_end"]
        assert one["grid_error_1s_Nm"] == pytest.approx(abs(one["peak_1s_Nm"] - one["companion_peak_1s_Nm"]))
        peak = one["design_Nm"]
        assert peak == pytest.approx(one["peak_1s_Nm"] + one["grid_error_1s_Nm"]) and peak > one["peak_1s_Nm"]
        # one motor carries the whole torque; two ends share it
        assert g.loc["one_end", "motor_torque_Nm"] == g.loc["middle", "motor_torque_Nm"] == pytest.approx(peak)
        assert g.loc["two_ends", "motor_torque_Nm"] == pytest.approx(peak / 2)
        # the middle and two ends twist a quarter of one end (T L/8 against T L/2)
        assert g.loc["middle", "shaft_twist_deg"] == pytest.approx(g.loc["one_end", "shaft_twist_deg"] / 4)
        assert g.loc["two_ends", "shaft_twist_deg"] == pytest.approx(g.loc["one_end", "shaft_twist_deg"] / 4)
        # the roll's radius at the 1 s peak lies between the bare shaft's and the full roll's
        r_full = math.sqrt(0.033**2 + 0.015 * 1.0 / math.pi)  # Eq. 9: 1.0 m of a 1.5 cm quilt
        assert 0.033 <= g.loc["one_end", "peak_radius_m"] <= 1.05 * r_full
        # each motor is sizing.select_motor's pick (tested by hand in test_sizing.py) for its torque at
        # the speed and efficiency of the condition's own resolved scenario
        sc = scenario_io.load(sized / cond / "scenario.toml")
        for lay, r in g.iterrows():
            pick = sizing.select_motor(r["motor_torque_Nm"], math.radians(sc.drive.speed_deg_s), sc.motor.efficiency,
                                       service_factor=info["service_factor"])
            assert r["motor_kW"] == pytest.approx(pick.power_W / 1e3)
            assert r["motor_rated_Nm"] == pytest.approx(pick.rated_torque_Nm)
        # the brake holds 1.5 x the larger of the steady release torque and the roll at rest
        # (no rolling resistance), shared by the motors
        held = max(g.loc["two_ends", "holding_Nm"], g.loc["two_ends", "static_holding_Nm"])
        assert g.loc["two_ends", "brake_Nm"] == pytest.approx(1.5 * held / 2, rel=1e-5)
        assert g.loc["one_end", "stop"] == "released"
    snow, dry = (t[t.condition == c].iloc[0] for c in ("heavy_snow", "dry"))
    # 1.5 + 0.5 x 0.2 m x 100 kg/m^3 = 11.5 kg/m^2 against 1.5
    assert snow["areal_density_kg_m2"] == pytest.approx(11.5) and dry["areal_density_kg_m2"] == pytest.approx(1.5)
    assert snow["peak_1s_Nm"] > dry["peak_1s_Nm"]


def test_static_holding_is_the_largest_weight_moment_on_the_path_by_hand(sized):
    """At rest the brake holds the weight moment G r sin(a) (no rolling resistance), at its largest
    along the path. By hand on the arc roof: a circle from the foot to the ridge, 2 m wide and
    1.5 m high, 10 deg at the ridge, has ``(cos 10 - cos a_f) / (sin a_f - sin 10) = 1.5 / 2``,
    so a foot slope a_f = 63.74 deg, radius R = 2 / (sin a_f - sin 10) = 2.766 m, and its slope
    grows by 1/R per metre down from the ridge. The roll's contact lies 1.0 - s below the ridge
    after s of the 1.0 m quilt is wound (to s = 0.75: the 0.25 m stop margin); the roll weighs
    16.08 kg + 3 m x 1.5 kg/m^2 x s and its radius is Eq. 9's sqrt(0.033^2 + 0.015 s / pi)."""
    from scipy.optimize import brentq

    t = pd.DataFrame(json.loads((sized / "sizing.json").read_text())["rows"])
    static = t[t.condition == "dry"]["static_holding_Nm"].iloc[0]
    a0 = math.radians(10.0)
    foot = brentq(lambda a: (math.cos(a0) - math.cos(a)) / (math.sin(a) - math.sin(a0)) - 0.75, 0.2, 1.5)
    radius = 2.0 / (math.sin(foot) - math.sin(a0))
    s = np.linspace(0.0, 0.75, 20001)
    slope = a0 + (1.0 - s) / radius
    moment = (16.08 + 3.0 * 1.5 * s) * 9.81 * np.sqrt(0.033**2 + 0.015 * s / math.pi) * np.sin(slope)
    assert math.degrees(foot) == pytest.approx(63.74, abs=0.01)
    assert static == pytest.approx(moment.max(), rel=2e-3)
    # and it is below the winding peak, which adds the rolling resistance
    assert static < t[t.condition == "dry"]["theory_peak_Nm"].iloc[0]


def test_release_holding_skips_the_reversal_transient():
    """A release whose torque spikes while the drive reverses and then settles to a steady level:
    the holding figure is the steady level, not the spike."""
    import numpy as np

    from quiltroll.run.summary import summarize_release

    t = np.arange(0.0, 20.0, 0.1)
    phase = (t >= 5.0).astype(float)
    torque = np.where(t < 5.0, 10.0, 4.0)
    torque[(t >= 5.0) & (t < 6.0)] = 25.0  # the reversal's spike
    ch = {"t_s": t, "phase": phase, "torque_Nm": torque, "rolled_length_m": 10.0 - t * 0.1}
    r = summarize_release(ch)
    assert r["max_torque_Nm"] == 25.0 and r["holding_1s_Nm"] == pytest.approx(4.0)
    assert r["steady_from_s"] > 6.0
    # a run that stops inside the transient has no steady figure
    cut = {k: v[t < 6.5] for k, v in ch.items()}
    assert summarize_release(cut)["holding_1s_Nm"] is None


@pytest.mark.parametrize("extra, argv, field", [
    ("[conditions.deep]\nkind = \"snow\"\nsnow_depth_m = -1\n", [], "conditions.deep.snow_depth_m"),
    ("[conditions.x]\nkind = \"hail\"\n", [], "conditions.x.kind"),
    ("", ["--conditions", "dry,tornado"], "--conditions"),
    ("", ["--layouts", "middle,three_ends"], "--layouts"),
])
def test_bad_conditions_are_one_line_errors(tmp_path, capsys, extra, argv, field):
    p = tmp_path / "s.toml"
    p.write_text("[quilt]\ngrid = \"reduced\"\n" + extra)
    assert cli.main(["size", str(p), "--out", str(tmp_path / "o"), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"quiltroll: error: {field}") and "\n" not in err


def test_edge_lag_is_the_twist_on_the_roll_radius_by_hand():
    """The 60 m template's 76 x 4 mm tube, J = pi/32 (0.076^4 - 0.068^4) = 1.176e-6 m^4, G J =
    79.3 GPa x J = 9.33e4 N m^2, under a 4470 N m 1 s peak at a roll radius of 0.10 m. From one end
    the far end twists T L / (2 G J) = 4470 x 60 / 1.865e5 = 1.438 rad (82.4 deg), so the quilt
    there winds 1.438 rad less and its edge trails by 0.10 m x 1.438 = 144 mm; from the middle or
    both ends a quarter, 36 mm. A condition that never ran past its start-up has no lag."""
    from quiltroll import scenario_io, sizing_study

    sc = scenario_io.load("liaoshen_60x8")
    cond = sizing_study.with_grid_error({"condition": "snow", "peak_1s_Nm": 4470.0, "peak_radius_m": 0.10,
                                         "holding_Nm": None, "static_holding_Nm": 2650.0}, None, 166, None)
    lag = {r["layout"]: r["edge_lag_mm"] for r in sizing_study.layout_rows(sc, cond, 1.5)}
    assert lag["one_end"] == pytest.approx(143.8, rel=2e-3)
    assert lag["middle"] == pytest.approx(35.9, rel=2e-3) and lag["two_ends"] == pytest.approx(35.9, rel=2e-3)
    none = sizing_study.layout_rows(sc, dict(cond, peak_1s_Nm=None, design_Nm=None, peak_radius_m=None), 1.5)
    assert all("edge_lag_mm" not in r for r in none)


def test_answer_names_a_standard_tube_when_the_shaft_is_too_weak():
    """The 60 m template's 76 x 4 mm tube under a 4470 N m 1 s peak. By hand: one motor must cover
    1.5 x 4470 = 6705 N m at 16.8 deg/s through 50 %: 3.93 kW, a 4 kW motor (one end or middle);
    two ends need 2 x 2.2 kW. From the middle each half carries 2235 N m, needing J / r >= 2235 /
    67.84 MPa = 3.29e-5 m^3: DN80 88.9 x 4.0 (4.34e-5; the given tube has 3.1e-5). One end would
    need J / r >= 6.59e-5: DN100, heavier. So: one 4 kW motor in the middle, DN80."""
    from quiltroll import scenario_io, sizing_study

    sc = scenario_io.load("liaoshen_60x8")
    cond = {"condition": "snow", "areal_density_kg_m2": 7.4, "peak_Nm": 4600.0, "peak_1s_Nm": 4470.0,
            "peak_power_W": 1310.0, "theory_peak_Nm": 3016.0, "k_fitted": 0.12, "holding_Nm": 3340.0,
            "static_holding_Nm": 2650.0, "released": True, "stop": "released"}
    cond = sizing_study.with_grid_error(cond, None, 166, None)  # no companion: designed on the 1 s peak
    assert cond["design_Nm"] == 4470.0 and cond["grid_error_1s_Nm"] is None
    rows = sizing_study.layout_rows(sc, cond, 1.5)
    text = sizing_study.answer(sc, rows)
    assert text.startswith("For this greenhouse: 1 x 4 kW motor (one motor in the middle)")
    assert "shaft 88.9 x 4.0 mm" in text and "governing case: snow" in text
    # the given tube falls short: torsion 2235 N m on J / r = 3.1e-5 m^3
    assert min(r["shaft_safety_factor"] for r in rows) < 2.0
    # a machine builder who makes only two-end drives: 2 x 2.2 kW, the same DN80 (same torsion)
    two = sizing_study.layout_rows(sc, cond, 1.5, layouts=("two_ends",))
    assert [r["layout"] for r in two] == ["two_ends"]
    assert sizing_study.answer(sc, two).startswith("For this greenhouse: 2 x 2.2 kW motors (two-end drive)")
    assert "shaft 88.9 x 4.0 mm" in sizing_study.answer(sc, two)


def test_sizing_docstrings_hold_no_control_characters():
    # regression: a docstring's \t and \r (of \tan, \rho) became a tab and a carriage return;
    # every string statement of the module (module, class, function and attribute docstrings) as
    # Python reads it may hold newlines only
    import ast
    import inspect
    import re

    tree = ast.parse(inspect.getsource(sizing))
    docs = [n.value.value for n in ast.walk(tree)
            if isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant) and isinstance(n.value.value, str)]
    assert len(docs) > 10  # the module's docstrings were found
    bad = [(d[:60], sorted(set(re.findall(r"[\x00-\x09\x0b-\x1f\x7f]", d)))) for d in docs
           if re.search(r"[\x00-\x09\x0b-\x1f\x7f]", d)]
    assert bad == []


def test_sizing_designs_on_the_1s_peak_plus_its_grid_error():
    """The same 60 m snow case with a companion on half the rows whose 1 s peak is 4000 N m: the
    grid error is 470 N m and the design torque 4940 N m. By hand: one motor must cover 1.5 x 4940
    = 7410 N m at 16.8 deg/s = 0.29322 rad/s through 50 %: 4.35 kW, beyond the 4 kW motor's
    0.5 x 4000 / 0.29322 = 6821 N m, so 5.5 kW; two ends each 3705 N m, under the 2.2 kW motor's
    3751 N m: 2 x 2.2 = 4.4 kW installed, the least. Each half of the shaft then carries 2470 N m,
    needing J / r >= 2470 / 67.84 MPa = 3.64e-5 m^3: DN80 88.9 x 4.0 (4.34e-5) still."""
    from quiltroll import scenario_io, sizing_study

    sc = scenario_io.load("liaoshen_60x8")
    cond = {"condition": "snow", "areal_density_kg_m2": 7.4, "peak_Nm": 4600.0, "peak_1s_Nm": 4470.0,
            "peak_power_W": 1310.0, "theory_peak_Nm": 3016.0, "k_fitted": 0.12, "holding_Nm": 3340.0,
            "static_holding_Nm": 2650.0, "released": True, "stop": "released"}
    row = sizing_study.with_grid_error(cond, {"peak_1s_Nm": 4000.0}, 166, 83)
    assert (row["grid_error_1s_Nm"], row["design_Nm"]) == (470.0, 4940.0)
    assert (row["rows"], row["companion_rows"]) == (166, 83)
    rows = sizing_study.layout_rows(sc, row, 1.5)
    by = {r["layout"]: r for r in rows}
    assert by["one_end"]["motor_kW"] == 5.5 and by["two_ends"]["motor_kW"] == 2.2
    text = sizing_study.answer(sc, rows)
    assert text.startswith("For this greenhouse: 2 x 2.2 kW motors (two-end drive)")
    assert "shaft 88.9 x 4.0 mm" in text
