"""The grid error of a run's answer (:mod:`quiltroll.grid_error`): the companion on half the rows
and the estimate it gives, checked against a finer grid whose figures are known."""

import json

import pytest

from quiltroll import cli, engine, grid_error, scenario_io


def _case4(rows):
    """Table 2 case 4 (2 m quilt on the roof), reduced, graded rows."""
    return scenario_io.default().replace(quilt={"length_m": 2.0, "grid": "reduced", "row_grading": "roll", "rows": rows},
                                     greenhouse={"apron_m": 0.0})


def test_companion_halves_the_rows_and_keeps_the_rest():
    sc = _case4(41)
    coarse = grid_error.companion(sc)
    assert coarse.n_rows == 20
    assert coarse.replace(quilt={"rows": 41}).dumps() == sc.dumps()
    assert grid_error.companion(_case4(3)) is None


@pytest.fixture(scope="module")
def three_grids():
    """The same 25 s of case 4 on 20, 40 and 80 graded rows (about 25 s of wall time)."""
    return {n: engine.simulate(_case4(n), duration_s=25.0).summary for n in (20, 40, 80)}


def test_estimate_brackets_the_change_to_a_finer_grid(three_grids):
    """The error estimated for 40 rows from its companion (20 rows) is at least the change that
    doubling to 80 rows makes, for the 1 s peak and the mean: the figures the answer reports.

    On the round felt quilt (issue 26) the coarse grids converge fast and not monotonically: the
    first 25 s of case 4 on 20, 40, 80 and 160 rows gave 1 s peaks of 11.46, 8.50, 8.75 and 8.83 N m
    and means of 7.33, 6.46, 6.44 and 6.45 N m, so the estimate at 40 rows (2.95 and 0.86 N m) is
    a wide bracket of the next change (0.25 and 0.03 N m); on the rigid fragments before it was
    within 5x."""
    fine, finer = three_grids[40], three_grids[80]
    assert grid_error.companion(_case4(40)).n_rows == 20
    e = grid_error.estimate(fine, three_grids[20], 40, 20)
    for key in ("peak_1s_Nm", "mean_torque_Nm"):
        true_change = abs(getattr(finer, key) - getattr(fine, key))
        assert true_change > 0.0, key  # refining moves it: the bracket is tested
        assert e["estimate"][key] >= true_change, key
    assert e["difference"]["mean_torque_Nm"] == pytest.approx(fine.mean_torque_Nm - three_grids[20].mean_torque_Nm)


def test_quiltroll_run_reports_the_grid_error(tmp_path, capsys):
    """``quiltroll run`` runs the companion beside the run and reports its estimate in the console
    line, summary.json and report.md; ``--no-grid-error`` skips it."""
    scen = tmp_path / "s.toml"
    scen.write_text('[quilt]\nlength_m = 2.0\ngrid = "reduced"\nrows = 16\n[greenhouse]\napron_m = 0.0\n')
    assert cli.main(["run", str(scen), "--out", str(tmp_path / "a"), "--duration", "4", "--quiet"]) == 0
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    ge = s["grid_error"]
    assert ge["available"] and ge["rows"] == 16 and ge["companion_rows"] == 8
    alone = engine.simulate(_case4(8), duration_s=4.0).summary.to_dict()
    assert ge["coarse"]["peak_1s_Nm"] == alone["peak_1s_Nm"]  # the companion is that run, in its worker
    assert ge["estimate"]["peak_1s_Nm"] == pytest.approx(abs(s["peak_1s_Nm"] - alone["peak_1s_Nm"]))
    out = capsys.readouterr().err
    assert f"+- {ge['estimate']['peak_1s_Nm']:.1f} N m (grid)" in out
    assert "grid: 16 rows graded to the roll, reduced (one column of full width)" in out
    assert "+-" in (tmp_path / "a" / "report.md").read_text()
    assert cli.main(["run", str(scen), "--out", str(tmp_path / "b"), "--duration", "4", "--quiet",
                     "--no-grid-error"]) == 0
    assert "grid_error" not in json.loads((tmp_path / "b" / "summary.json").read_text())
