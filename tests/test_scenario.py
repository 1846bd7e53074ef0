"""Scenario defaults (the paper's values), overlay, validation errors, CLI error handling."""

import math
from pathlib import Path

import numpy as np
import pytest

from quiltroll import cli, presets, scenario, scenario_io
from quiltroll.errors import ScenarioError


def test_default_is_the_paper_setup(default_scenario):
    sc = default_scenario
    # Table 3
    assert (sc.greenhouse.length_m, sc.greenhouse.span_m, sc.greenhouse.ridge_height_m) == (3.0, 2.0, 1.5)
    assert (sc.shaft.mass_kg, sc.shaft.diameter_m, sc.drive.speed_deg_s) == (16.08, 0.066, 16.8)
    # Table 2 case 1, Section 4.3 (350 fragments), Section 2 (mu)
    assert (sc.quilt.thickness_m, sc.quilt.length_m) == (0.015, 3.0)
    # the paper's 350 fragments, 35 uniform rows x 10 columns, as the named example (issue 24: the
    # default runs 70 rows graded to the roll on the reduced model, uniform across the width)
    grid = scenario_io.load(Path(__file__).parent.parent / "examples" / "paper_grid.toml")
    assert grid.n_rows * grid.quilt.n_columns == 350 and grid.quilt.row_grading == "uniform"
    assert (sc.n_rows, sc.quilt.row_grading, sc.quilt.built_grid, sc.quilt.n_columns) == (70, "roll", "reduced", 1)
    assert sc.quilt.poisson_ratio == 0.35
    # the paper's E = 1.32 GPa (solid polypropylene) stays available as a named example, with
    # Eq. 2's isotropic bending D = E h^3 / 12
    paper = scenario_io.load(Path(__file__).parent.parent / "examples" / "paper_material.toml")
    assert paper.quilt.youngs_modulus_Pa == 1.32e9
    assert paper.quilt.bending_rigidity_Nm == pytest.approx(1.32e9 * 0.015**3 / 12)
    # 2.8 r/min = 16.8 deg/s (Section 4.3)
    assert 2.8 * 360 / 60 == pytest.approx(sc.drive.speed_deg_s)


def test_overlay_changes_only_named_keys(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("[quilt]\nthickness_m = 0.02\n[numerics]\ntimestep_s = 0.001\n")
    sc = scenario_io.load(f)
    assert sc.quilt.thickness_m == 0.02
    assert sc.numerics.timestep_s == 0.001
    base = scenario_io.default()
    assert sc.quilt.length_m == base.quilt.length_m and sc.shaft == base.shaft


def test_resolved_scenario_roundtrips(tmp_path, default_scenario):
    f = tmp_path / "resolved.toml"
    f.write_text(default_scenario.dumps())
    assert scenario_io.load(f) == scenario.from_dict(default_scenario.to_dict(), base_dir=tmp_path)


@pytest.mark.parametrize("overlay, field, text", [
    ({"quilt": {"colour": "red"}}, "quilt.colour", "unknown key"),
    ({"roof": {}}, "roof", "unknown section"),
    ({"quilt": {"thickness_m": -0.01}}, "quilt.thickness_m", "[0.005, 0.5]"),
    ({"quilt": {"thickness_m": 0.0}}, "quilt.thickness_m", "[0.005, 0.5]"),
    ({"quilt": {"thickness_m": math.nan}}, "quilt.thickness_m", "must be in"),
    ({"shaft": {"mass_kg": "heavy"}}, "shaft.mass_kg", "must be a number"),
    ({"quilt": {"rows": 3.5}}, "quilt.rows", "integer"),
    ({"quilt": {"stiffness_model": "fancy"}}, "quilt.stiffness_model", "one of"),
    ({"quilt": {"length_m": 5.0}}, "quilt.length_m", "roof 2.594 m plus apron"),
    ({"quilt": {"width_m": 4.0}}, "quilt.width_m", "greenhouse.length_m"),
    ({"numerics": {"timestep_s": "fast"}}, "numerics.timestep_s", '"auto"'),
    ({"greenhouse": {"profile": "points"}}, "greenhouse.profile_csv", "required"),
    ({"greenhouse": {"profile_csv": "auto"}}, "greenhouse.profile_csv", 'unless profile = "points"'),
])
def test_bad_values_name_field_and_range(overlay, field, text):
    with pytest.raises(ScenarioError) as exc:
        scenario_io.load(overrides=overlay)
    assert exc.value.field == field
    assert text in str(exc.value)


def _run_cli(args, capsys):
    rc = cli.main(args)
    err = capsys.readouterr().err
    return rc, err


def test_cli_missing_file_is_one_line_exit_2(tmp_path, capsys):
    rc, err = _run_cli(["run", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "o")], capsys)
    assert rc == 2
    assert err.strip().count("\n") == 0 and "file not found" in err and "Traceback" not in err


def test_cli_malformed_toml_exit_2(tmp_path, capsys):
    f = tmp_path / "bad.toml"
    f.write_text("[quilt\nthickness_m = ")
    rc, err = _run_cli(["theory", str(f), "--out", str(tmp_path / "o")], capsys)
    assert rc == 2 and "malformed TOML" in err and err.strip().count("\n") == 0


def test_cli_quilt_longer_than_roof_exit_2(tmp_path, capsys):
    f = tmp_path / "long.toml"
    f.write_text("[quilt]\nlength_m = 4.0\n")
    rc, err = _run_cli(["run", str(f), "--out", str(tmp_path / "o")], capsys)
    assert rc == 2 and err.startswith("quiltroll: error: quilt.length_m: must be in (0, 3.594]")


def test_cli_bad_duration_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["run", "--duration", "-3", "--out", str(tmp_path)])
    assert exc.value.code == 2
    # the bound of numerics.duration_s, as a TOML's duration is checked
    assert "--duration: must be in (0, 100000.0]; got -3.0" in capsys.readouterr().err


def test_cli_theory_writes_outputs(tmp_path, capsys):
    """Eq. 13's curve and the semi-analytic roll's beside it: the roll adds costs Eq. 13 leaves out
    (bending, lifts, the step's climb, 6-8 % of Eq. 13's peak and more), against which its drive
    frame saves only 1 + kappa r (under 4 %), so its 1 s peak lies above Eq. 13's peak."""
    import json

    import pandas as pd

    assert cli.main(["theory", "--out", str(tmp_path)]) == 0
    assert {p.name for p in tmp_path.iterdir()} == {"theory.csv", "theory.png", "scenario.toml", "roll_model.csv",
                                                   "roll_model.json"}
    eq13 = pd.read_csv(tmp_path / "theory.csv")["theory_torque_Nm"].max()
    assert json.loads((tmp_path / "roll_model.json").read_text())["peak_1s_Nm"] > eq13


def test_reduced_grid_needs_a_symmetric_case():
    from quiltroll.errors import ScenarioError

    sc = scenario_io.default().replace(quilt={"grid": "reduced"})
    assert sc.quilt.n_columns == 1 and sc.quilt.column_width_m == sc.quilt.width_m
    with pytest.raises(ScenarioError, match="quilt.thickness_gradient"):
        sc.replace(quilt={"thickness_gradient": 0.2})
    with pytest.raises(ScenarioError, match="drive.speed_mismatch"):
        sc.replace(machine={"layout": "double"}, drive={"speed_mismatch": 0.02})


def test_every_example_holds_its_file_and_roundtrips(tmp_path):
    """Two things validation does not check, for every example: the loaded scenario holds each
    value its file sets (the file read here with tomllib, not through the overlay), and its
    resolved scenario, written by dumps() and loaded again from elsewhere, is unchanged (every
    section and value, the same roof file, the same rows, the same TOML)."""
    import tomllib

    files = sorted((Path(__file__).resolve().parents[1] / "examples").rglob("*.toml"))
    assert len(files) >= 8
    for n, f in enumerate(files):
        sc = scenario_io.load(f)
        for sec, values in tomllib.loads(f.read_text()).items():
            for key, value in values.items():
                got = getattr(getattr(sc, sec), key)
                if key == "profile_csv":  # relative to the example's folder
                    assert Path(sc.base_dir, got).resolve() == (f.parent / value).resolve(), f
                else:
                    assert got == value, (f, sec, key)
        out = tmp_path / f"{n}_{f.name}"
        out.write_text(sc.dumps())
        back = scenario_io.load(out)
        assert back.dumps() == sc.dumps(), f
        a, b = sc.to_dict(), back.to_dict()
        for d, base in ((a, sc.base_dir), (b, back.base_dir)):
            csv = d["greenhouse"]["profile_csv"]
            d["greenhouse"]["profile_csv"] = str(Path(base, csv).resolve()) if csv else ""
        assert a == b, f
        assert list(back.row_lengths_m) == list(sc.row_lengths_m), f


def test_run_out_naming_a_file_is_a_one_line_error(tmp_path, capsys):
    # regression: --out naming an existing file ended in a FileExistsError traceback
    f = tmp_path / "taken"
    f.write_text("not a folder")
    assert cli.main(["run", "--out", str(f), "--duration", "0.1", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("quiltroll: error: --out: must be a folder")


def test_plausibility_bounds_refuse_absurd_but_legal_values(tmp_path, capsys):
    """Issue 12: a 1 um quilt ran (and diverged); a grid of a million fragments would exhaust memory."""
    from quiltroll import cli

    p = tmp_path / "thin.toml"
    p.write_text("[quilt]\nthickness_m = 1e-6\n")
    assert cli.main(["run", str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "quiltroll: error: quilt.thickness_m: must be in [0.005, 0.5]; got 1e-06"
    with pytest.raises(ScenarioError, match=r"quilt.rows: quilt.rows x quilt.columns must be at most 4000 fragments; got 200 x 30"):
        scenario_io.default().replace(quilt={"rows": 200, "columns": 30, "grid": "full"})


def test_report_rounds_to_the_digits_a_value_carries():
    """A person reads 30.5 N m at 87.4 s, not 30.48616610629251 at 87.41999999997766 (issue 12)."""
    from quiltroll.report import run_summary_rows

    s = {"max_torque_Nm": 30.48616610629251, "t_at_max_s": 87.41999999997766, "slope_at_max_deg": 12.4449,
         "mean_torque_Nm": 14.2831, "max_theory_torque_Nm": 21.0311, "mean_abs_dev_from_theory_Nm": 4.1234,
         "max_abs_dev_from_theory_Nm": 11.96, "final_rolled_length_m": 2.9012, "sim_s": 93.1, "wall_s": 78.53,
         "dt_s": 0.0011679266, "stop_reason": "wound"}
    s |= {"peak_1s_Nm": 28.9749, "t_at_peak_1s_s": 86.95000001, "slope_at_peak_1s_deg": 21.6612,
          "grid_error": {"available": True, "estimate": {"peak_1s_Nm": 4.4551, "mean_torque_Nm": 1.4349,
                                                         "max_torque_Nm": 6.7}}}
    rows = {r["quantity"]: r["value"] for r in run_summary_rows(s)}
    assert rows["raw peak (grid-dependent: spikes under 0.1 s)"] == "30.5 N m at t = 87.4 s, roof slope 12.4 deg"
    assert rows["1 s peak drive torque (sizes the motor)"] == "29.0 +- 4.5 N m (grid) at t = 87.0 s, roof slope 21.7 deg"
    assert rows["mean drive torque"] == "14.3 +- 1.4 N m (grid)"
    assert rows["simulated"] == "93.1 s in 79 s wall, time step 1.168 ms"
    assert rows["stop"].startswith("the quilt was wound up")


@pytest.mark.parametrize("name", ["liaoshen_60x8", "type_80x10", "type_100x12"])
def test_full_scale_templates_fit_their_roofs(name):
    """Each template loads by name; its quilt covers the front roof's arc plus a little ground,
    and its shaft's mass is the steel tube's: 7850 kg/m^3 x pi/4 (D^2 - d^2) x L."""
    from quiltroll import geometry, scenario_io

    assert name in presets.templates()
    sc = scenario_io.load(name)
    prof = geometry.build_profile(sc.greenhouse)
    assert prof.roof_length_m < sc.quilt.length_m <= prof.total_length_m
    assert sc.quilt.length_m - prof.roof_length_m < 0.5
    sh = sc.shaft
    tube = 7850.0 * math.pi / 4 * (sh.diameter_m**2 - sh.inner_diameter_m**2) * sc.greenhouse.length_m
    assert sh.mass_kg == pytest.approx(tube, rel=0.01)
    assert sc.quilt.width_m == sc.greenhouse.length_m
    # graded to the roll: rising from the shaft, none below the round fragments' floor (a quarter of
    # the thickness), 5 cm on average
    rows = sc.row_lengths_m
    assert np.all(np.diff(rows) <= 1e-12)  # row 0 at the ridge is the longest
    assert float(rows.min()) >= 0.25 * sc.quilt.thickness_m and float(rows.max()) < 0.09
    assert float(rows.mean()) == pytest.approx(0.05, rel=0.01)


def test_auto_grid_is_reduced_only_where_the_run_is_uniform_across_the_width(tmp_path):
    """grid = "auto" (the default) builds one column of full width for a single-layout run of a
    uniform quilt, and the full grid of ``columns`` for anything left-right; it stays "auto" in the
    resolved scenario, so a change made later re-resolves it."""
    sc = scenario_io.default()
    assert sc.quilt.grid == "auto" and sc.quilt.built_grid == "reduced" and sc.quilt.column_width_m == 3.0
    for change in ({"quilt": {"thickness_gradient": 0.1}}, {"quilt": {"density_gradient": -0.2}},
                   {"quilt": {"patch_load_kg_m2": 2.0, "patch_from_m": 0.0, "patch_to_m": 1.0}},
                   {"machine": {"layout": "double"}}):
        other = sc.replace(**change)
        assert (other.quilt.built_grid, other.quilt.n_columns) == ("full", 10), change
    assert 'grid = "auto"' in sc.dumps()
    (tmp_path / "s.toml").write_text(sc.dumps())
    again = scenario_io.load(tmp_path / "s.toml")
    assert again.quilt.built_grid == "reduced"
    # an explicit choice is kept
    assert sc.replace(quilt={"grid": "full"}).quilt.n_columns == 10
    with pytest.raises(ScenarioError, match="thickness_gradient"):
        sc.replace(quilt={"grid": "reduced", "thickness_gradient": 0.1})


@pytest.mark.parametrize("name", ["liaoshen_60x8", "type_80x10", "type_100x12"])
def test_full_scale_templates_roll_up_in_six_minutes(name):
    """Issue 28: each template's speed winds its quilt in about 6 min, within the 5-10 min quoted
    for such machines. Two ways: Eq. 9's spiral on the roof (the theory's path, wound at the set
    speed) and the semi-analytic roll's own winding; both within 5-10 min, and the model's within
    10 s of 6 min."""
    from quiltroll import geometry, roll_model, scenario_io, theory

    sc = scenario_io.load(name)
    eq9 = float(theory.theory_curve(sc)["t_s"][-1])
    ch = roll_model.roll_up(roll_model.RollInputs.from_scenario(sc), geometry.build_profile(sc.greenhouse),
                            points_per_turn=240)
    model = float(ch["t_s"][ch["phase"] == 0][-1])
    assert 300.0 <= eq9 <= 600.0 and 300.0 <= model <= 600.0
    assert model == pytest.approx(360.0, abs=10.0)


def test_a_scenario_file_saved_with_a_byte_order_mark_or_in_utf16_reads_as_utf8(tmp_path):
    # as Windows Notepad saves them; the CLI read such files as "Invalid statement (at line 1)" before
    text = "[quilt]\nthickness_m = 0.02  # 2 cm\n"
    plain, bom, u16 = tmp_path / "plain.toml", tmp_path / "bom.toml", tmp_path / "u16.toml"
    plain.write_text(text, encoding="utf-8")
    bom.write_bytes(b"\xef\xbb\xbf" + text.encode())
    u16.write_text(text, encoding="utf-16")  # with its byte-order mark
    want = scenario_io.load(plain).to_dict()
    assert want["quilt"]["thickness_m"] == 0.02
    assert scenario_io.load(bom).to_dict() == want
    assert scenario_io.load(u16).to_dict() == want


def test_a_deeply_nested_scenario_file_is_one_line_not_a_recursion_error(tmp_path):
    p = tmp_path / "deep.toml"
    p.write_text("a = " + "[" * 20000 + "]" * 20000 + "\n")
    with pytest.raises(ScenarioError) as info:
        scenario_io.load(p)
    assert str(info.value).startswith(f"{p}: is nested too deeply")
    assert "\n" not in str(info.value)
