"""A run's pictures use the model the run built: one build per run, with its report or in a study
(the report and the studies built the whole model again only to render, issue 24)."""

import sys

import pytest

from quiltroll import engine, report, scenario_io, studies
from quiltroll.model import build


@pytest.fixture
def builds(monkeypatch):
    """The scenarios handed to the model builder in this process, wherever it is called from
    (every quiltroll module holding :func:`quiltroll.model.build` gets a counting one)."""
    calls = []

    def counting(sc, *args, **kwargs):
        calls.append(sc)
        return build(sc, *args, **kwargs)

    for mod in list(sys.modules.values()):
        if getattr(mod, "__name__", "").startswith("quiltroll") and getattr(mod, "build", None) is build:
            monkeypatch.setattr(mod, "build", counting)
    return calls


def _small():
    return scenario_io.default().replace(quilt={"columns": 1, "rows": 10, "grid": "reduced"})


def test_a_run_and_its_report_build_the_model_once(tmp_path, builds):
    sc = _small()
    run = engine.Run(sc, duration_s=0.3, keep_states=0.1)
    run.advance()
    res = run.result()
    report.run_report(tmp_path, sc, res, run.st.b)
    assert len(builds) == 1
    assert (tmp_path / "sideview.png").exists() and "![side view](sideview.png)" in (tmp_path / "report.md").read_text()


def test_a_study_builds_each_case_once_serially_and_not_again_in_the_caller_on_a_pool(tmp_path, builds):
    sc = _small()
    st = studies.convergence(tmp_path / "serial", sc, rows=(10, 12), timesteps=("auto",), gradings=("uniform",),
                             jobs=1, duration_s=0.3)
    assert len(st.results) == 2
    assert sorted(b.quilt.rows for b in builds) == [10, 12]  # one build per case
    assert (tmp_path / "serial" / "uniform_rows012_dtauto" / "sideview.png").exists()
    builds.clear()
    st = studies.table2(tmp_path / "pool", sc, jobs=2, duration_s=0.3)
    # the three distinct cases were built in the pool's workers, their models came back with the
    # results: the caller builds none to draw them
    assert len(st.results) == 4 and builds == []
    assert (tmp_path / "pool" / "case4_t1.5cm_L200cm" / "sideview.png").exists()
