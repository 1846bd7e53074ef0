"""Studies: Table 2 presets, serial vs parallel identity, the table2 and convergence studies."""

import numpy as np
import pytest

from quiltroll import presets, studies
from quiltroll.presets.table2 import STUDIES, TABLE2


def test_table2_presets_equal_the_paper():
    # Table 2: thickness/cm, length/cm
    expected = [(1.5, 300), (2.0, 300), (1.5, 300), (1.5, 200)]
    base = presets.default()
    got = []
    for overlay in TABLE2.values():
        q = base.replace(**overlay).quilt
        got.append((round(q.thickness_m * 100, 6), round(q.length_m * 100, 6)))
    assert got == expected
    assert STUDIES["thickness"] == ("case1_t1.5cm_L300cm", "case2_t2.0cm_L300cm")
    assert STUDIES["length"] == ("case3_t1.5cm_L300cm", "case4_t1.5cm_L200cm")


def _tiny(**quilt):
    return presets.default().replace(quilt={"columns": 1, **quilt})


def test_runner_serial_equals_parallel_equals_dask():
    # the same sweep serially, on a 2-worker process pool and on a local Dask cluster (2 worker
    # processes, started here): bit-identical channels
    distributed = pytest.importorskip("distributed")
    scs = {"a": _tiny(), "b": _tiny(thickness_m=0.02), "c": _tiny(length_m=2.0)}
    serial = studies.run_many(scs, jobs=1, duration_s=3.0)
    parallel = studies.run_many(scs, jobs=2, duration_s=3.0)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        dask = studies.run_many(scs, duration_s=3.0, scheduler=cluster.scheduler_address)
    for name in scs:
        for ch, v in serial[name].channels.items():
            np.testing.assert_array_equal(v, parallel[name].channels[ch], err_msg=f"{name}:{ch}")
            np.testing.assert_array_equal(v, dask[name].channels[ch], err_msg=f"dask {name}:{ch}")


def test_unreachable_scheduler_is_a_clear_error():
    pytest.importorskip("distributed")
    from quiltroll.errors import ScenarioError

    with pytest.raises(ScenarioError, match="--scheduler"):
        studies.run_many({"a": _tiny()}, duration_s=0.1, scheduler="tcp://127.0.0.1:9")


def test_runner_runs_identical_scenarios_once():
    res = studies.run_many({"x": _tiny(), "y": _tiny()}, jobs=1, duration_s=1.0)
    assert res["x"] is res["y"]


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
    # cases 1 and 3 are the same condition: same numbers
    t = st.table.set_index("case")
    assert t.loc["case1_t1.5cm_L300cm", "peak_Nm"] == t.loc["case3_t1.5cm_L300cm", "peak_Nm"]


def test_convergence_study_compares_gradings(tmp_path):
    base = _tiny()
    st = studies.convergence(tmp_path, base, rows=(30, 40), timesteps=("auto",), gradings=("uniform", "roll"),
                             jobs=2, duration_s=2.0)
    t = st.table.set_index("case")
    assert len(t) == 4 and set(t["grading"]) == {"uniform", "roll"}
    # uniform rows are the quilt length over the count (hand); graded rows are shorter at the
    # shaft than at the ridge, and not longer than the uniform ones everywhere
    length_cm = base.quilt.length_m * 100
    uni = t.loc["uniform_rows040_dtauto"]
    assert uni["fragment_min_cm"] == pytest.approx(length_cm / 40) == pytest.approx(uni["fragment_max_cm"])
    roll = t.loc["roll_rows040_dtauto"]
    assert roll["fragment_min_cm"] < length_cm / 40 < roll["fragment_max_cm"]
    # the coarsest case of each grading has nothing coarser to change from
    assert np.isnan(t.loc["roll_rows030_dtauto", "mean_Nm_change"])
    text = st.report_path.read_text()
    assert "uniform rows: the last refinement" in text and "roll rows: the last refinement" in text
    assert (tmp_path / "convergence.png").exists()


def test_a_failed_snapshot_is_reported_not_swallowed(tmp_path, monkeypatch):
    # regression: _save_case caught every exception of the renderer and passed silently
    from quiltroll import engine, render

    sc = _tiny()
    res = engine.simulate(sc, duration_s=0.5, keep_states=0.1)

    def no_gl(*args, **kwargs):
        raise RuntimeError("no OpenGL context")

    monkeypatch.setattr(render, "snapshots", no_gl)
    with pytest.warns(UserWarning, match="case: no rendered snapshot .RuntimeError: no OpenGL context"):
        studies._save_case(tmp_path, "case", sc, res)
    assert (tmp_path / "case" / "sideview.png").exists()  # the side view stands in
