"""The sizing's whole answers (issue 39), on the semi-analytic roll (seconds): a house no design
fits shows each layout's shortfall, the conditions not checked are named, the tube series follow
their standards, and each template's answer is pinned."""

import json

import pandas as pd
import pytest

from quiltroll import cli, presets, tubes
from quiltroll.sizing_loads import design_torque


def _quick(tmp_path, scenario: str, *argv: str) -> dict:
    out = tmp_path / "o"
    assert cli.main(["size", scenario, "--quick", "--out", str(out), *argv]) == 0
    return json.loads((out / "sizing.json").read_text()) | {"csv": pd.read_csv(out / "sizing.csv")}


def test_a_house_no_design_fits_shows_every_layouts_shortfall(tmp_path):
    # the 60 m template with 50 kg/m^2 on its quilt: twenty times its own 2.4 kg/m^2
    text = open(presets.templates()["liaoshen_60x8"]).read().replace(
        "density_kg_m3 = 80.0", "density_kg_m3 = 80.0\nadded_load_kg_m2 = 50.0", 1)
    p = tmp_path / "heavy.toml"
    p.write_text(text)
    info = _quick(tmp_path, str(p))
    table = info["csv"]
    assert len(table) == 3 and not table["feasible"].any()  # one row a layout, each failing
    for _, row in table.iterrows():
        over = [c for c in table.columns if c.endswith("_utilisation") and row[c] > 1.0]
        assert over, row["layout"]
    answer = info["answer"]
    assert answer.startswith("No design meets every limit") and "Shortfalls:" in answer
    for words in ("one motor at one end", "one motor in the middle", "two-end drive"):
        assert words in answer


def test_the_answer_names_the_kinds_of_condition_not_checked(tmp_path):
    info = _quick(tmp_path, "liaoshen_60x8", "--conditions", "dry,wet")
    assert "Not checked: snow, icy" in info["answer"]
    info = _quick(tmp_path, "liaoshen_60x8")
    assert "Not checked" not in info["answer"]


def test_en10255_medium_walls_from_the_shared_notes():
    # ../shared/notes/drive-sizing-sources.md: EN 10255 medium series DN80 88.9 x 4.0, DN100 114.3 x 4.5,
    # DN125 139.7 x 5.0 mm
    sizes = {dn: (d, t) for dn, d, t in tubes.SERIES["en10255"].sizes}
    assert sizes[80] == (0.0889, 0.0040) and sizes[100] == (0.1143, 0.0045) and sizes[125] == (0.1397, 0.0050)


# Each template's chosen design on the semi-analytic roll (issue 39: the restart at the worm's
# efficiency from rest, the worm's friction at its sliding speed, each worm stage on its AGMA
# rating). A change here is a change of the answer a user gets: say why in docs/sizing.md.
PINS = {
    "liaoshen_60x8": ("middle", 1, 1.1, "DN100 114.3 x 4.0 mm (GB/T 3091, Q235)", 400.0, 16.0),
    "type_80x10": ("middle", 1, 2.2, "DN125 139.7 x 4.0 mm (GB/T 3091, Q235)", 500.0, 32.0),
    "type_100x12": ("two_ends", 2, 2.2, "DN150 168.3 x 4.5 mm (GB/T 3091, Q235)", 500.0, 32.0),
}


@pytest.mark.parametrize("template", sorted(PINS))
def test_each_templates_answer_is_pinned(tmp_path, template):
    info = _quick(tmp_path, template)
    t = info["csv"]
    ok = t[t["feasible"]]
    best = ok.sort_values(["cost", "installed_kW", "tube_mass_kg"], kind="stable").iloc[0]
    got = (best["layout"], int(best["motors"]), float(best["motor_kW"]), best["tube"], float(best["worm_centre_mm"]),
           float(best["brake_Nm"]))
    assert got == PINS[template]
    # the chosen design meets every criterion, the restart and the gearbox's three included
    for k in ("thermal", "overload", "breakdown", "starting", "gear_duty", "gear_peak", "gear_stall", "strength"):
        assert best[f"{k}_utilisation"] <= 1.0, k
    assert best["gear_start_efficiency"] < best["gear_efficiency"]


def test_the_design_torque_is_never_below_either_method():
    # a simulated 1 s peak of 100 N m with a grid error of 5 against the semi-analytic band's top
    assert design_torque({"peak_1s_Nm": 100.0, "model_peak_1s_top_Nm": 120.0}, 5.0) == {
        "design_Nm": 120.0, "design_from": "semi-analytic band's top"}
    assert design_torque({"peak_1s_Nm": 100.0, "model_peak_1s_top_Nm": 90.0}, 5.0) == {
        "design_Nm": 105.0, "design_from": "1 s peak + grid error"}
    assert design_torque({"peak_1s_Nm": 100.0}, None) == {"design_Nm": 100.0, "design_from": "1 s peak"}


def test_a_sizing_stopped_part_way_says_so_first_and_gives_no_answer(tmp_path):
    # the small 1:5 case's two conditions, each with its companion on half the rows, one worker: a stop
    # requested as the first run ends leaves the rest stopped part way or not run
    from quiltroll import scenario_io, sizing_study

    p = tmp_path / "s.toml"
    p.write_text("[quilt]\nlength_m = 1.0\nrows = 20\ngrid = \"reduced\"\n[greenhouse]\napron_m = 0.0\n"
                 "[conditions.dry]\n[conditions.wet]\n")
    base, conds = scenario_io.load_conditions(str(p))
    ended = []
    res = sizing_study.size(tmp_path / "o", base, sizing_study.chosen(conds), jobs=1,
                            on_done=lambda *a: ended.append(a[0]), should_stop=lambda: bool(ended))
    assert res.interrupted or res.not_run
    answer = json.loads((tmp_path / "o" / "sizing.json").read_text())["answer"]
    assert answer.startswith("**Not an answer: this sizing was stopped before it finished** (cancelled, or interrupted)")
    assert "For this greenhouse" not in answer and "no second simulation needed" not in answer
    assert "not confirmed" in answer or "no design meets every limit" in answer
    assert "SIGINT" not in answer
