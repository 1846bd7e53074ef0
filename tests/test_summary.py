"""The typed run summary (issue 27): summary.json is its to_dict, and reading that back gives the
same summary, for the single and the double layout."""

import json

import pytest

from quiltroll import engine, runfolder, scenario_io
from quiltroll.summary import DoubleFigures, RunSummary


@pytest.mark.parametrize("layout", ["single", "double"])
def test_summary_json_reads_back_to_the_same_summary(tmp_path, layout):
    over = {"quilt": {"length_m": 2.0, "rows": 8}, "greenhouse": {"apron_m": 0.0}}
    if layout == "double":
        over |= {"machine": {"layout": "double", "shaft_segments": 2}, "quilt": {"length_m": 2.0, "rows": 8,
                                                                                 "columns": 2}}
    sc = scenario_io.load(None, over)
    res = engine.simulate(sc, duration_s=1.0)
    runfolder.write(tmp_path, sc, res, snapshots=None)
    data = json.loads((tmp_path / "summary.json").read_text())
    back = RunSummary.from_dict(data)
    assert back == res.summary and back.extra == {}
    assert (back.double is not None) == (layout == "double")
    if layout == "double":  # its figures stand at the top level of the file, as before the type
        assert isinstance(back.double, DoubleFigures) and data["min_safety_factor"] == back.double.min_safety_factor
    assert "release" not in data and "energy" not in data  # absent, not null, where a run has none


def test_an_unknown_key_is_kept_apart_not_lost():
    base = engine.simulate(scenario_io.load(None, {"quilt": {"length_m": 2.0, "rows": 8},
                                                  "greenhouse": {"apron_m": 0.0}}), duration_s=0.2).summary
    data = base.to_dict() | {"from_a_later_version": 1}
    back = RunSummary.from_dict(data)
    assert back.extra == {"from_a_later_version": 1} and back.to_dict() == data
