"""``quiltroll size`` end to end on a small 1:5 case: the outputs, the designs' figures against the
conditions' by hand, the second simulation on the chosen tube, the quick and optimising paths,
and bad input."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from quiltroll import cli, drive_design, gearbox, motors, scenario_io, sizing, tubes
from quiltroll.sizing_loads import duty_rms_Nm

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
WEAK = SMALL + "[shaft]\nmin_safety_factor = 300.0\n"
"""The same with a safety factor the given 66 x 3.5 mm tube cannot reach: a heavier tube is chosen
and simulated again."""


@pytest.fixture(scope="module")
def sized(tmp_path_factory):
    d = tmp_path_factory.mktemp("size")
    (d / "s.toml").write_text(WEAK)
    assert cli.main(["size", str(d / "s.toml"), "--out", str(d / "out"), "--jobs", "2"]) == 0
    return d / "out"


def _info(sized):
    return json.loads((sized / "sizing.json").read_text())


def test_size_writes_tables_json_report_and_figures(sized):
    for name in ("sizing.csv", "conditions.csv", "sizing.json", "report.md", "torque_dry.png",
                 "torque_heavy_snow.png", "dry/summary.json", "heavy_snow/summary.json"):
        assert (sized / name).exists(), name
    info = _info(sized)
    assert info["answer"].startswith("For this greenhouse:") and info["operating"] == ["dry"]
    assert (sized / "report.md").read_text().count(info["answer"]) == 1
    assert len(info["rows"]) == 3 and {r["layout"] for r in info["rows"]} == set(sizing.LAYOUTS)


def test_designs_follow_the_conditions_by_hand(sized):
    info = _info(sized)
    cond = {r["condition"]: r for r in info["condition_rows"]}
    for r in cond.values():  # the design torque: the 1 s peak plus its change from half the 20 rows, or
        # the semi-analytic band's top where that is larger
        assert (r["rows"], r["companion_rows"]) == (20, 10)
        own = r["peak_1s_Nm"] + abs(r["peak_1s_Nm"] - r["companion_peak_1s_Nm"])
        assert r["design_Nm"] == pytest.approx(max(own, r["model_peak_1s_top_Nm"]))
        assert r["model_peak_1s_top_Nm"] >= r["model_peak_1s_Nm"]
    # the dry run's RMS over its roll-up, from its own folder's records
    ts = pd.read_csv(sized / "dry" / "timeseries.csv")
    up = ts[ts["phase"] == 0]
    assert cond["dry"]["rms_Nm"] == pytest.approx(duty_rms_Nm(up["t_s"].to_numpy(), up["torque_Nm"].to_numpy()))
    omega = math.radians(16.8)
    rounds = {r["tube"]: r["rows"] for r in (info["confirm"] or {}).get("rounds", [])}
    for d in info["rows"]:
        # a design on a tube simulated again is judged on that tube's rows, the others on the first pass's
        cond = {r["condition"]: r for r in info["condition_rows"]} | {r["condition"]: r for r in rounds.get(d["tube"], [])}
        n = 2 if d["layout"] == "two_ends" else 1
        assert d["motors"] == n
        # power balance: the rating's output torque is eta P / omega; the pick is the smallest that covers
        # every criterion of the operating condition (dry)
        rated = d["gear_efficiency"] * d["motor_kW"] * 1e3 / omega
        assert d["motor_rated_Nm"] == pytest.approx(rated)
        # the restart from rest: the worm (lead 5 deg) at AGMA's friction at rest 0.15 (8.53 deg) behind one
        # helical stage (509:1 = 5.09 x 100): 0.975 x tan 5 / tan 13.53 = 0.975 x 0.08749 / 0.24063 = 0.3545,
        # against the running efficiency of the rated torque
        start_eff = 0.975 * math.tan(math.radians(5.0)) / math.tan(math.radians(5.0) + math.atan(0.15))
        assert d["gear_start_efficiency"] == pytest.approx(0.3545, abs=1e-4) and start_eff == pytest.approx(0.3545, abs=1e-4)
        restart = max(cond["dry"]["start_Nm"], cond["dry"]["design_Nm"])  # a restart anywhere on the path
        need = {"thermal": cond["dry"]["rms_Nm"] / n,  # an S1 rating on the RMS: no AGMA credit on the motor
                # the peak comes back every turn (the roll-up winds more than one): no 1.6 x allowance
                "overload": cond["dry"]["design_Nm"] / n,
                "breakdown": cond["dry"]["design_Nm"] / n / (2.5 * 0.81),
                "starting": restart / n * d["gear_efficiency"] / start_eff / (2.0 * 0.81)}
        assert cond["dry"]["roll_up_s"] * 16.8 / 360.0 > 1.0
        for k, v in need.items():
            assert d[f"{k}_utilisation"] * rated == pytest.approx(v, rel=1e-9) and d[f"{k}_case"] == "dry"
        smaller = [p for p in motors.IEC_RATED_POWER_W if p < d["motor_kW"] * 1e3]
        if smaller:
            assert d["gear_efficiency"] * max(smaller) / omega < max(need.values())
        # the ratio from the 4-pole motor's 1425 r/min (5 % slip) to 2.8 r/min
        assert d["gear_ratio"] == pytest.approx(1425.0 / 2.8, rel=1e-9)
        # the shaft's strength from every condition (the snow), its twist from the operating one
        assert d["strength_case"] == "heavy_snow" and d["twist_case"] == "dry"
        # the brake: 2 x the largest holding torque per motor, over the ratio, to the next size up
        held = max(max(r["holding_Nm"], r["static_holding_Nm"]) for r in cond.values())
        assert d["brake_required_Nm"] == pytest.approx(2.0 * held / n / d["gear_ratio"])
        assert d["brake_Nm"] == min(s for s in sizing.BRAKE_SIZES_NM if s >= d["brake_required_Nm"])


def test_the_chosen_tube_is_simulated_again(sized):
    """The given tube cannot reach the safety factor of 300: the answer names a standard tube, the
    conditions that govern the design ran again on it, and the heavier, thicker shaft asks more
    torque, as Eq. 13 says it must (the shaft's own weight and a larger lever)."""
    info = _info(sized)
    conf = info["confirm"]
    assert conf is not None and set(conf["rerun"]) <= {"dry", "heavy_snow"} and conf["rerun"] and conf["settled"]
    best = min((d for d in info["rows"] if d["feasible"]), key=lambda d: d["cost"])
    assert best["tube"] in {r["tube"] for r in conf["rounds"]}  # the answer's design was judged on its own tube
    assert "Simulated again on the DN" in info["answer"]
    first = {r["condition"]: r for r in info["condition_rows"]}
    for r in conf["rows"]:
        name = r["condition"]
        folder = next(p for p in sized.iterdir() if p.is_dir() and p.name.startswith(f"{name}~gbt3091-DN"))
        assert (folder / "summary.json").exists()
        sc = scenario_io.load(folder / "scenario.toml")
        assert sc.shaft.diameter_m > 0.066 and sc.shaft.mass_kg > 16.08
        assert r["theory_peak_Nm"] > first[name]["theory_peak_Nm"] and r["peak_1s_Nm"] > first[name]["peak_1s_Nm"]
        assert r["grid_error_1s_Nm"] == first[name]["grid_error_1s_Nm"]  # carried over from the first pass


def test_static_holding_is_the_largest_weight_moment_on_the_path_by_hand(sized):
    """At rest the brake holds the weight moment G r sin(a) (no rolling resistance), at its largest
    along the path. By hand on the arc roof: a circle from the foot to the ridge, 2 m wide and
    1.5 m high, 10 deg at the ridge, has ``(cos 10 - cos a_f) / (sin a_f - sin 10) = 1.5 / 2``,
    so a foot slope a_f = 63.74 deg, radius R = 2 / (sin a_f - sin 10) = 2.766 m, and its slope
    grows by 1/R per metre down from the ridge. The roll's contact lies 1.0 - s below the ridge
    after s of the 1.0 m quilt is wound (to s = 0.75: the 0.25 m stop margin); the roll weighs
    16.08 kg + 3 m x 1.5 kg/m^2 x s and its radius is Eq. 9's sqrt(0.033^2 + 0.015 s / pi)."""
    from scipy.optimize import brentq

    t = pd.DataFrame(_info(sized)["condition_rows"])
    static = t[t.condition == "dry"]["static_holding_Nm"].iloc[0]
    a0 = math.radians(10.0)
    foot = brentq(lambda a: (math.cos(a0) - math.cos(a)) / (math.sin(a) - math.sin(a0)) - 0.75, 0.2, 1.5)
    radius = 2.0 / (math.sin(foot) - math.sin(a0))
    s = np.linspace(0.0, 0.75, 20001)
    slope = a0 + (1.0 - s) / radius
    moment = (16.08 + 3.0 * 1.5 * s) * 9.81 * np.sqrt(0.033**2 + 0.015 * s / math.pi) * np.sin(slope)
    assert math.degrees(foot) == pytest.approx(63.74, abs=0.01)
    assert static == pytest.approx(moment.max(), rel=2e-3)
    assert static < t[t.condition == "dry"]["theory_peak_Nm"].iloc[0]  # the winding peak adds the rolling resistance
    snow, dry = (t[t.condition == c].iloc[0] for c in ("heavy_snow", "dry"))
    # 1.5 + 0.5 x 0.2 m x 100 kg/m^3 = 11.5 kg/m^2 against 1.5
    assert snow["areal_density_kg_m2"] == pytest.approx(11.5) and dry["areal_density_kg_m2"] == pytest.approx(1.5)


def test_release_holding_skips_the_reversal_transient():
    """A release whose torque spikes while the drive reverses and then settles to a steady level:
    the holding figure is the steady level, not the spike."""
    from quiltroll.run.summary import summarize_release

    t = np.arange(0.0, 20.0, 0.1)
    phase = (t >= 5.0).astype(float)
    torque = np.where(t < 5.0, 10.0, 4.0)
    torque[(t >= 5.0) & (t < 6.0)] = 25.0  # the reversal's spike
    ch = {"t_s": t, "phase": phase, "torque_Nm": torque, "rolled_length_m": 10.0 - t * 0.1}
    r = summarize_release(ch)
    assert r["max_torque_Nm"] == 25.0 and r["holding_1s_Nm"] == pytest.approx(4.0)
    assert r["steady_from_s"] > 6.0
    cut = {k: v[t < 6.5] for k, v in ch.items()}  # a run that stops inside the transient has no steady figure
    assert summarize_release(cut)["holding_1s_Nm"] is None


@pytest.mark.parametrize("extra, argv, field", [
    ("[conditions.deep]\nkind = \"snow\"\nsnow_depth_m = -1\n", [], "conditions.deep.snow_depth_m"),
    ("[conditions.x]\nkind = \"hail\"\n", [], "conditions.x.kind"),
    ("", ["--conditions", "dry,tornado"], "--conditions"),
    ("", ["--layouts", "middle,three_ends"], "--layouts"),
    ("[conditions.dry]\noperating = false\n", ["--conditions", "dry,snow"], "conditions"),
    ("[conditions.dry]\noperating = 1\n", [], "conditions.dry.operating"),
    ("[sizing]\ngearbox = \"chain\"\n", [], "sizing.gearbox"),
    ("", ["--conditions", "dry,,wet"], "--conditions"),  # an empty name is a typo, not a condition
    ("[drive]\nspeed_deg_s = 0.0001\n", [], "drive.speed_deg_s"),  # an 8.55e7:1 gearbox
])
def test_bad_input_is_a_one_line_error(tmp_path, capsys, extra, argv, field):
    p = tmp_path / "s.toml"
    p.write_text("[quilt]\ngrid = \"reduced\"\n" + extra)
    try:
        code = cli.main(["size", str(p), "--out", str(tmp_path / "o"), *argv])
    except SystemExit as stop:  # argparse's own refusals exit from the parser
        code = stop.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"quiltroll: error: {field}") and "\n" not in err
    assert not (tmp_path / "o").exists()


def test_edge_lag_is_the_twist_on_the_roll_radius_by_hand():
    """The 60 m template's 76 x 4 mm tube, J = pi/32 (0.076^4 - 0.068^4) = 1.176e-6 m^4, G J =
    79.3 GPa x J = 9.33e4 N m^2, under a 4470 N m peak at a roll radius of 0.10 m. From one end
    the far end twists T L / (2 G J) = 4470 x 60 / 1.865e5 = 1.438 rad (82.4 deg), so the quilt
    there winds 1.438 rad less and its edge trails by 0.10 m x 1.438 = 144 mm; from the middle or
    both ends a quarter, 36 mm."""
    sc = scenario_io.load("liaoshen_60x8")
    load = [drive_design.CaseLoad("wet", True, 2000.0, 4470.0, 4470.0, 3000.0, 4.8, 0.10, 8.0)]
    given = drive_design.given_tube(sc)
    lag = {lay: drive_design.evaluate(sc, load, lay, "helical_worm", given).shaft["edge_lag_mm"] for lay in sizing.LAYOUTS}
    assert lag["one_end"] == pytest.approx(143.8, rel=2e-3)
    assert lag["middle"] == pytest.approx(35.9, rel=2e-3) and lag["two_ends"] == pytest.approx(35.9, rel=2e-3)
    # against the 150 mm allowed: one end is near it (0.96), the middle far from it
    d = drive_design.evaluate(sc, load, "one_end", "helical_worm", given)
    assert d.checks["twist"][0] == pytest.approx(143.8 / 150.0, rel=2e-3)


def test_the_design_peak_is_the_1s_peak_plus_its_grid_error():
    """The 60 m snow case's 1 s peak of 4470 N m with a companion on half the rows at 4000 N m: the
    grid error is 470 N m and the design torque 4940 N m, which the rated torque must carry (a peak
    that recurs every turn: no 1.6 x overload allowance; the row gives no turns, so it is assumed to
    recur) and the shaft carries half of from the middle."""
    from quiltroll import sizing_study

    cond = {"condition": "wet", "areal_density_kg_m2": 4.8, "peak_Nm": 4600.0, "peak_1s_Nm": 4470.0,
            "rms_Nm": 2000.0, "start_Nm": 300.0, "peak_radius_m": 0.1, "climb_s": 8.0, "holding_Nm": 3340.0,
            "static_holding_Nm": 2650.0}
    row = sizing_study.with_grid_error(cond, {"peak_1s_Nm": 4000.0}, 166, 83)
    assert (row["grid_error_1s_Nm"], row["design_Nm"]) == (470.0, 4940.0)
    (load,) = sizing_study.case_loads([row])
    assert load.start_Nm == 4940.0  # a restart anywhere on the path: the design peak, not the start-up's 300
    sc = scenario_io.load("liaoshen_60x8")
    d = drive_design.evaluate(sc, [load], "middle", "helical_worm", drive_design.given_tube(sc))
    assert d.checks["overload"][0] * d.motor.rated_Nm == pytest.approx(4940.0)
    assert d.shaft["shaft_twist_deg"] == pytest.approx(math.degrees(2470.0 * 30.0 / (2 * 7.93e10 * 1.1762e-6)), rel=1e-3)


def test_quick_and_optimising_paths_on_the_semi_analytic_roll(tmp_path):
    (tmp_path / "s.toml").write_text(SMALL)
    assert cli.main(["size", str(tmp_path / "s.toml"), "--quick", "--out", str(tmp_path / "q")]) == 0
    assert "Quick: from the semi-analytic roll" in json.loads((tmp_path / "q" / "sizing.json").read_text())["answer"]
    assert cli.main(["size", str(tmp_path / "s.toml"), "--optimise", "--quick", "--out", str(tmp_path / "o")]) == 0
    info = json.loads((tmp_path / "o" / "sizing.json").read_text())
    every = pd.read_csv(tmp_path / "o" / "designs.csv")
    # every layout x family x tube: the given one and the 7 of each series
    assert len(every) == info["evaluated"] == 3 * len(gearbox.FAMILIES) * (1 + 2 * 7)
    # the winner is the cheapest feasible design of the table (written to 6 significant figures)
    ok = every[every["feasible"]]
    assert info["rows"][0]["cost"] == pytest.approx(ok["cost"].min(), rel=5e-6)
    # no design of the front is beaten by another feasible one on both power and mass
    assert info["pareto"]
    for f in info["pareto"]:
        (me,) = ok[(ok["layout"] == f["layout"]) & (ok["tube"] == f["tube"]) & (ok["gearbox"] == f["gearbox"])].itertuples()
        better = ok[(ok["installed_kW"] <= me.installed_kW) & (ok["tube_mass_kg"] <= me.tube_mass_kg)
                    & ((ok["installed_kW"] < me.installed_kW) | (ok["tube_mass_kg"] < me.tube_mass_kg))]
        assert better.empty
    # the 1:5 model's loads are far below any limit: the lightest tube and the smallest motor win
    assert info["rows"][0]["motor_kW"] == 0.06 and info["rows"][0]["tube"].startswith("DN40 48.3 x 3.2")


def test_sizing_docstrings_hold_no_control_characters():
    # regression: a docstring's \t and \r (of \tan, \rho) became a tab and a carriage return;
    # every string statement of the modules as Python reads it may hold newlines only
    import ast
    import inspect
    import re

    for mod in (sizing, motors, gearbox, tubes, drive_design):
        tree = ast.parse(inspect.getsource(mod))
        docs = [n.value.value for n in ast.walk(tree)
                if isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant) and isinstance(n.value.value, str)]
        assert len(docs) > 3, mod.__name__
        bad = [(d[:60], sorted(set(re.findall(r"[\x00-\x09\x0b-\x1f\x7f]", d)))) for d in docs
               if re.search(r"[\x00-\x09\x0b-\x1f\x7f]", d)]
        assert bad == [], mod.__name__


def test_optimise_simulates_the_finalists_sharing_the_runs_of_a_shared_tube(tmp_path):
    """``--optimise`` without ``--quick`` (3 s of each run, enough to exercise the path): the 1:5
    model's winner and runner-up both take the lightest tube, DN40 of EN 10255, so the conditions
    that govern them run once on it, not once for each."""
    (tmp_path / "s.toml").write_text(SMALL)
    assert cli.main(["size", str(tmp_path / "s.toml"), "--optimise", "--duration", "3", "--jobs", "1",
                     "--out", str(tmp_path / "o")]) == 0
    info = json.loads((tmp_path / "o" / "sizing.json").read_text())
    assert len(info["simulated"]) == 2 and "Simulated (" in info["answer"]
    tubes_used = {r["tube"] for r in info["rows"]}
    assert tubes_used == {"DN40 48.3 x 3.2 mm (EN 10255 medium, S195T)"}
    runs = sorted(p.name for p in (tmp_path / "o").iterdir() if p.is_dir())
    assert runs and all(n.endswith("~en10255-DN40") for n in runs) and len(runs) == len(set(runs))
    assert len(runs) <= len(info["conditions"])  # shared: at most one run a condition
