"""``quiltroll size`` end to end on a small 1:5 case: the outputs, the table's own consistency,
the layouts' relations by hand, and bad input."""

import json
import math

import pandas as pd
import pytest

from quiltroll import cli, sizing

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
    t = pd.DataFrame(json.loads((sized / "sizing.json").read_text())["rows"])  # full precision
    w = math.radians(16.8)
    for cond, g in t.groupby("condition"):
        g = g.set_index("layout")
        peak = g.loc["one_end", "peak_1s_Nm"]
        # one motor carries the whole torque; two ends share it
        assert g.loc["one_end", "motor_torque_Nm"] == g.loc["middle", "motor_torque_Nm"] == pytest.approx(peak)
        assert g.loc["two_ends", "motor_torque_Nm"] == pytest.approx(peak / 2)
        # the middle and two ends twist a quarter of one end (T L/8 against T L/2)
        assert g.loc["middle", "shaft_twist_deg"] == pytest.approx(g.loc["one_end", "shaft_twist_deg"] / 4)
        assert g.loc["two_ends", "shaft_twist_deg"] == pytest.approx(g.loc["one_end", "shaft_twist_deg"] / 4)
        # each motor is the smallest rating that covers 1.5 x its torque at 0.5 efficiency
        for lay, r in g.iterrows():
            need = 1.5 * r["motor_torque_Nm"]
            assert 0.5 * r["motor_kW"] * 1e3 / w >= need
            smaller = [p for p in sizing.IEC_RATED_POWER_W if p < r["motor_kW"] * 1e3]
            assert not smaller or 0.5 * max(smaller) / w < need
        # the brake holds 1.5 x the release's holding torque, shared by the motors
        assert g.loc["two_ends", "brake_Nm"] == pytest.approx(1.5 * g.loc["two_ends", "holding_Nm"] / 2, rel=1e-5)
        assert g.loc["one_end", "stop"] == "released"
    snow, dry = (t[t.condition == c].iloc[0] for c in ("heavy_snow", "dry"))
    # 1.5 + 0.5 x 0.2 m x 100 kg/m^3 = 11.5 kg/m^2 against 1.5
    assert snow["areal_density_kg_m2"] == pytest.approx(11.5) and dry["areal_density_kg_m2"] == pytest.approx(1.5)
    assert snow["peak_1s_Nm"] > dry["peak_1s_Nm"]


@pytest.mark.parametrize("extra, argv, field", [
    ("[conditions.deep]\nkind = \"snow\"\nsnow_depth_m = -1\n", [], "conditions.deep.snow_depth_m"),
    ("[conditions.x]\nkind = \"hail\"\n", [], "conditions.x.kind"),
    ("", ["--conditions", "dry,tornado"], "--conditions"),
])
def test_bad_conditions_are_one_line_errors(tmp_path, capsys, extra, argv, field):
    p = tmp_path / "s.toml"
    p.write_text("[quilt]\ngrid = \"reduced\"\n" + extra)
    assert cli.main(["size", str(p), "--out", str(tmp_path / "o"), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"quiltroll: error: {field}") and "\n" not in err
