"""Studies: Table 2 presets, serial vs parallel identity, a shared pool, progress, the table2 and
convergence studies."""

import threading

import numpy as np
import pandas as pd
import pytest

from quiltroll import scenario_io, studies, sweep
from quiltroll.drive import RAMP_S
from quiltroll.pool import CasePool
from quiltroll.presets.table2 import STUDIES, TABLE2


def test_table2_presets_equal_the_paper():
    # Table 2: thickness/cm, length/cm
    expected = [(1.5, 300), (2.0, 300), (1.5, 300), (1.5, 200)]
    base = scenario_io.default()
    got = []
    for overlay in TABLE2.values():
        q = base.replace(**overlay).quilt
        got.append((round(q.thickness_m * 100, 6), round(q.length_m * 100, 6)))
    assert got == expected
    assert STUDIES["thickness"] == ("case1_t1.5cm_L300cm", "case2_t2.0cm_L300cm")
    assert STUDIES["length"] == ("case3_t1.5cm_L300cm", "case4_t1.5cm_L200cm")


def _tiny(**quilt):
    return scenario_io.default().replace(quilt={"columns": 1, **quilt})


def test_runner_serial_equals_parallel_equals_dask():
    # the same sweep serially, on a 2-worker process pool and on a local Dask cluster (2 worker
    # processes, started here): bit-identical channels
    distributed = pytest.importorskip("distributed")
    scs = {"a": _tiny(), "b": _tiny(thickness_m=0.02), "c": _tiny(length_m=2.0)}
    serial = sweep.run_many(scs, jobs=1, duration_s=3.0)
    parallel = sweep.run_many(scs, jobs=2, duration_s=3.0)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask = sweep.run_many(scs, duration_s=3.0, scheduler=cluster.scheduler_address)
    for name in scs:
        for ch, v in serial[name].channels.items():
            np.testing.assert_array_equal(v, parallel[name].channels[ch], err_msg=f"{name}:{ch}")
            np.testing.assert_array_equal(v, dask[name].channels[ch], err_msg=f"dask {name}:{ch}")


def test_unreachable_scheduler_is_a_clear_error():
    pytest.importorskip("distributed")
    from quiltroll.errors import ScenarioError

    with pytest.raises(ScenarioError, match="--scheduler"):
        sweep.run_many({"a": _tiny()}, duration_s=0.1, scheduler="tcp://127.0.0.1:9")


def test_runner_runs_identical_scenarios_once():
    res = sweep.run_many({"x": _tiny(), "y": _tiny()}, jobs=1, duration_s=1.0)
    assert res["x"] is res["y"]


@pytest.mark.parametrize("jobs", [1, 2])
def test_runner_reports_each_case_as_it_ends(jobs):
    # a study's progress: one call per distinct scenario, counting up, with the names sharing it
    calls = []
    scs = {"x": _tiny(), "y": _tiny(), "z": _tiny(thickness_m=0.02)}
    res = sweep.run_many(scs, jobs=jobs, duration_s=0.5, on_done=lambda *a: calls.append(a))
    assert [(c[2], c[3]) for c in calls] == [(1, 2), (2, 2)]
    assert sorted(tuple(c[0]) for c in calls) == [("x", "y"), ("z",)]
    for names, r, _, _ in calls:
        assert all(res[n] is r or res[n].channels["t_s"].tolist() == r.channels["t_s"].tolist() for n in names)


def _same_channels(a, b):
    assert a.keys() == b.keys()
    for name in a:
        for ch, v in a[name].channels.items():
            np.testing.assert_array_equal(v, b[name].channels[ch], err_msg=f"{name}:{ch}")


def test_two_callers_share_a_pool_and_get_the_serial_results():
    # two callers (two web jobs) in two threads put their cases into one 2-worker pool at once
    first = {"a": _tiny(), "b": _tiny(thickness_m=0.02)}
    second = {"c": _tiny(length_m=2.0), "d": _tiny(thickness_m=0.01)}
    got = {}
    with CasePool(2) as pool:
        threads = [threading.Thread(target=lambda k, scs: got.update({k: sweep.run_many(scs, duration_s=1.0,
                                                                                           pool=pool)}),
                                    args=(k, scs)) for k, scs in (("first", first), ("second", second))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    _same_channels(got["first"], sweep.run_many(first, jobs=1, duration_s=1.0))
    _same_channels(got["second"], sweep.run_many(second, jobs=1, duration_s=1.0))


def test_a_stop_on_a_shared_pool_stops_only_that_caller_and_its_queued_case_never_starts():
    other_running = threading.Event()
    other = {}
    with CasePool(1) as pool:
        t = threading.Thread(target=lambda: other.update(sweep.run_many(
            {"b": _tiny()}, duration_s=10.0, pool=pool, progress=lambda p: other_running.set())))
        t.start()
        assert other_running.wait(60)
        # this caller's case waits behind the other's (about 1 s wall) in the one worker; its stop
        # request turns true at the second look (the first is before the case is handed to the pool)
        looks = iter([False])
        stopped = sweep.run_many({"a": _tiny(thickness_m=0.02)}, duration_s=2.0, pool=pool,
                                   should_stop=lambda: next(looks, True))
        t.join()
    assert stopped == {}, {n: r.summary.stop_reason for n, r in stopped.items()}  # not even interrupted
    assert other["b"].summary.stop_reason == "duration" and other["b"].summary.sim_s == pytest.approx(10.0)


@pytest.mark.parametrize("jobs", [1, 2])
def test_progress_reports_time_and_torque_so_far(jobs):
    scs = {"x": _tiny(), "z": _tiny(thickness_m=0.02)}
    reports = []
    res = sweep.run_many(scs, jobs=jobs, duration_s=1.0, progress=reports.append)
    for case, name in enumerate(scs, start=1):
        mine = [p for p in reports if p.names == [name]]
        assert len(mine) >= 3 and all(p.case == case and p.n_cases == 2 and p.total_s == 1.0 for p in mine)
        t = [p.t_s for p in mine]
        assert t == sorted(t) and t[0] < t[-1] == pytest.approx(1.0)
        peaks = [p.peak_Nm for p in mine if p.peak_Nm is not None]  # None during the speed ramp
        assert len(peaks) >= 1 and peaks == sorted(peaks)  # the largest so far never falls
        ch = res[name].channels
        tq = ch["torque_Nm"]
        # the last report has seen every record: its peak is that of the records after the speed
        # ramp and the record that ends it (the start-up transient apart, as in the summary)
        after_ramp = ch["t_s"] > RAMP_S + scs[name].numerics.record_interval_s + 1e-9
        assert mine[-1].torque_Nm == tq[-1] and mine[-1].peak_Nm == tq[after_ramp].max()
        assert mine[-1].peak_Nm == res[name].summary.max_torque_Nm
        # each report's torque is the record at its time
        for p in mine:
            i = int(np.searchsorted(res[name].channels["t_s"], p.t_s - 1e-9))
            assert p.torque_Nm == tq[i], p


def test_table2_study_writes_cases_figures_table_and_report(tmp_path):
    st = studies.table2(tmp_path, _tiny(), jobs=2, duration_s=4.0)
    assert list(st.table["case"]) == list(TABLE2)
    for name in TABLE2:
        assert (tmp_path / name / "timeseries.csv").exists() and (tmp_path / f"fig9_{name}.png").exists()
    assert (tmp_path / "fig9_overlay.png").exists() and (tmp_path / "table2.csv").exists()
    text = st.report_path.read_text()
    assert "![overlay](fig9_overlay.png)" in text and "mujoco" in text and "[quilt]" in text
    # each case's side view and rendered end state are embedded
    assert "(case4_t1.5cm_L200cm/sideview.png)" in text and "case4_t1.5cm_L200cm/snapshots/snap_side_" in text
    # six findings: two studies x (raw peak, smoothed peak, theory peak)
    assert len(st.findings) == 6 and all(isinstance(f["holds"], bool) for f in st.findings)
    # cases 1 and 3 are the same condition: the study ran it once (the report says so), and case
    # 3's scenario run alone, outside the study and its pool, gives the table's case-1 and case-3
    # figures exactly (MuJoCo is deterministic); the thicker case 2 differs
    from quiltroll import engine

    assert st.results["case1_t1.5cm_L300cm"] is st.results["case3_t1.5cm_L300cm"]
    assert "Cases 1 and 3 are the same condition and ran once" in text
    alone = engine.simulate(_tiny().replace(**TABLE2["case3_t1.5cm_L300cm"]), duration_s=4.0).summary.to_dict()
    t = st.table.set_index("case")
    for case in ("case1_t1.5cm_L300cm", "case3_t1.5cm_L300cm"):
        assert t.loc[case, "peak_Nm"] == alone["max_torque_Nm"]
        assert t.loc[case, "mean_Nm"] == alone["mean_torque_Nm"]
        assert t.loc[case, "t_peak_s"] == alone["t_at_max_s"]
    assert t.loc["case2_t2.0cm_L300cm", "mean_Nm"] != alone["mean_torque_Nm"]


def test_convergence_study_compares_gradings(tmp_path):
    """Each case's change is against the next coarser case of its own grading, and its deviation
    from the finest against the finest of its own: both equal the ratios of the two runs' own
    summaries and records (the results, not the table); the coarsest case has nothing to change
    from, and the report quotes the largest change of the last refinement."""
    import re

    base = _tiny()
    st = studies.convergence(tmp_path, base, rows=(30, 40), timesteps=("auto",), gradings=("uniform", "roll"),
                             jobs=2, duration_s=2.0)
    t = st.table.set_index("case")
    assert len(t) == 4 and set(t["grading"]) == {"uniform", "roll"}
    # uniform rows: 300 cm / 40 = 7.5 cm each (hand); graded rows are shorter at the shaft than at
    # the ridge, so the shortest is below and the longest above the uniform 7.5 cm
    uni = t.loc["uniform_rows040_dtauto"]
    assert uni["fragment_min_cm"] == pytest.approx(7.5) and uni["fragment_max_cm"] == pytest.approx(7.5)
    roll = t.loc["roll_rows040_dtauto"]
    assert roll["fragment_min_cm"] < 7.5 < roll["fragment_max_cm"]
    worst = {}
    for g in ("uniform", "roll"):
        coarse, fine = t.loc[f"{g}_rows030_dtauto"], t.loc[f"{g}_rows040_dtauto"]
        assert (coarse["rows"], fine["rows"]) == (30, 40)
        for col in ("peak_Nm", "peak_1s_Nm", "smoothed_peak_Nm", "mean_Nm"):
            assert np.isnan(coarse[f"{col}_change"])
        r_c, r_f = st.results[f"{g}_rows030_dtauto"], st.results[f"{g}_rows040_dtauto"]
        # the 1 s peak from the records: the largest centred mean over 1 s of records
        n = round(1.0 / float(np.diff(r_c.channels["t_s"][:2])[0]))
        one_s = {k: float(pd.Series(r.channels["torque_Nm"]).rolling(n, center=True, min_periods=1).mean().max())
                 for k, r in (("c", r_c), ("f", r_f))}
        for col, f_val, c_val in (("mean_Nm", r_f.summary.mean_torque_Nm, r_c.summary.mean_torque_Nm),
                                  ("peak_Nm", r_f.summary.max_torque_Nm, r_c.summary.max_torque_Nm),
                                  ("peak_1s_Nm", one_s["f"], one_s["c"])):
            assert fine[f"{col}_change"] == pytest.approx(f_val / c_val - 1, rel=1e-9)
            assert coarse[f"{col}_vs_finest"] == pytest.approx(c_val / f_val - 1, rel=1e-9)
            assert fine[f"{col}_vs_finest"] == 0.0
        worst[g] = max(abs(fine[f"{c}_change"]) for c in ("peak_Nm", "peak_1s_Nm", "mean_Nm"))
    text = st.report_path.read_text()
    for g, w in worst.items():
        quoted = re.search(rf"{g} rows: the last refinement changed peak, 1 s peak and mean by at most ([0-9.]+)%", text)
        assert quoted and float(quoted.group(1)) == pytest.approx(100 * w, abs=0.051), g
    assert (tmp_path / "convergence.png").exists()


def test_convergence_compares_cases_by_the_step_asked_for_not_the_step_used(tmp_path):
    """With bushings (columns > 1) the automatic step differs per row count in its last digits; the
    cases asked for the same step ("auto") are still one series: the finer case's change is the
    ratio of the two runs' own summaries, not NaN, and the report quotes the last refinement."""
    base = scenario_io.default().replace(quilt={"row_grading": "uniform"})
    st = studies.convergence(tmp_path, base, rows=(10, 15), timesteps=("auto",), gradings=("uniform",),
                             columns=8, jobs=1, duration_s=1.0)
    s_c = st.results["uniform_rows010_dtauto"].summary.to_dict()
    s_f = st.results["uniform_rows015_dtauto"].summary.to_dict()
    assert s_c["dt_s"] != s_f["dt_s"]  # the case in point: one step asked for, two used
    t = st.table.set_index("case")
    fine = t.loc["uniform_rows015_dtauto"]
    assert fine["mean_Nm_change"] == pytest.approx(s_f["mean_torque_Nm"] / s_c["mean_torque_Nm"] - 1, rel=1e-12)
    assert fine["peak_Nm_change"] == pytest.approx(s_f["max_torque_Nm"] / s_c["max_torque_Nm"] - 1, rel=1e-12)
    assert np.isfinite(fine["peak_1s_Nm_change"]) and np.isnan(t.loc["uniform_rows010_dtauto", "mean_Nm_change"])
    assert "uniform rows: the last refinement changed peak, 1 s peak and mean by at most" in st.report_path.read_text()
    assert list(t["timestep_s"]) == ["auto", "auto"] and list(t["rows"]) == [10, 15]
    assert fine["dt_ms"] == s_f["dt_s"] * 1e3  # the step used stays in the table


def test_table2_report_states_the_scenarios_drive_speed(tmp_path):
    # regression: the report said "At 16.8 deg/s ..." whatever the drive's speed. At 24 deg/s the
    # shaft turns 24 x 15 / 360 = 1.0 revolution in the paper's 15 s (hand), winding about
    # 0.033 m x 6.2 rad + 0.015 m x 6.2^2 / (4 pi) = 0.25 m of the 0.41 m lying on the apron: the
    # roll is on flat ground (slope 0)
    base = _tiny().replace(drive={"speed_deg_s": 24.0})
    text = studies.table2(tmp_path, base, should_stop=lambda: True).report_path.read_text()
    assert "At 24 deg/s the shaft has turned 1.0 revolutions after 15 s" in text
    assert "16.8 deg/s" not in text
    assert "on a slope of 0 deg" in text


def test_a_failed_snapshot_is_reported_not_swallowed(tmp_path, monkeypatch):
    # regression: _save_case caught every exception of the renderer and passed silently
    from quiltroll import engine, render

    sc = _tiny()
    res = engine.simulate(sc, duration_s=0.5, keep_states=0.1)

    def no_gl(*args, **kwargs):
        raise RuntimeError("no OpenGL context")

    monkeypatch.setattr(render, "snapshots", no_gl)
    with pytest.warns(UserWarning, match="case: no snapshots .RuntimeError: no OpenGL context"):
        studies._save_case(tmp_path, "case", sc, res)
    assert (tmp_path / "case" / "sideview.png").exists()  # the side view stands in


def test_studies_stopped_before_any_case_report_that_none_ran(tmp_path):
    # a study's cases can wait in a shared pool behind another caller's and be stopped there
    import pandas as pd

    st = studies.convergence(tmp_path / "c", _tiny(), rows=(20, 30), timesteps=("auto",), gradings=("uniform",),
                             should_stop=lambda: True)
    assert st.results == {} and st.not_run == ["uniform_rows020_dtauto", "uniform_rows030_dtauto"]
    assert "not run: uniform_rows020_dtauto, uniform_rows030_dtauto" in st.report_path.read_text()
    t2 = studies.table2(tmp_path / "t", _tiny(), should_stop=lambda: True)
    assert t2.results == {} and t2.not_run == list(TABLE2)
    assert len(pd.read_csv(tmp_path / "t" / "table2.csv")) == 0  # a table with its header, no rows


def test_convergence_figure_draws_one_line_per_step_asked_for():
    """Two automatic-step cases whose steps differ in the third digit (bushings) are one line of the
    figure, not two one-point lines (they were grouped by the step used)."""
    import pandas as pd

    from quiltroll import plots

    rows = [{"grading": "uniform", "rows": n, "timestep_s": "auto", "dt_ms": dt, "peak_Nm": 1.0, "peak_1s_Nm": 1.0,
             "mean_Nm": 1.0, "mean_ratio": 1.0, "theory_peak_Nm": 1.0, "stop": "wound"}
            for n, dt in ((10, 1.03), (20, 1.02))]
    fig = plots.convergence_figure(pd.DataFrame(rows))
    means = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("mean")]
    assert len(means) == 1 and len(means[0].get_xdata()) == 2
