"""Outputs are written whole or not at all (issue 12): a write that fails midway leaves the old
file and no partial one; a run folder reads as incomplete until its summary.json is written."""

import json

import pytest

from quiltroll import atomic


def test_a_failed_write_keeps_the_old_file_and_leaves_no_partial(tmp_path):
    target = tmp_path / "timeseries.csv"
    target.write_text("old, complete\n")
    with pytest.raises(RuntimeError):
        with atomic.replacing(target) as tmp:
            tmp.write_text("new, half")
            raise RuntimeError("killed while writing")
    assert target.read_text() == "old, complete\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["timeseries.csv"]
    with atomic.replacing(target) as tmp:
        assert tmp.suffix == ".csv" and tmp.parent == tmp_path  # same folder: rename is atomic
        tmp.write_text("new, complete\n")
    assert target.read_text() == "new, complete\n"


def test_summary_is_removed_first_and_written_last(tmp_path):
    from quiltroll import engine, scenario_io

    (tmp_path / "summary.json").write_text("{}")
    atomic.begin(tmp_path)
    assert not (tmp_path / "summary.json").exists()  # the old run's summary no longer vouches
    res = engine.simulate(scenario_io.default().replace(quilt={"columns": 1}), duration_s=0.2)
    res.save(tmp_path, summary=False)
    assert not (tmp_path / "summary.json").exists()
    res.save_summary(tmp_path)
    written = {p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir()}
    assert written["summary.json"] >= max(written.values())
    assert json.loads((tmp_path / "summary.json").read_text())["stop_reason"] == "duration"
