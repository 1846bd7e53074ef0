"""The web app's parts without a browser: what the browser may send (safety), the editor's fields,
the run folders, and the job queue over its process pool (no NiceGUI needed)."""

from __future__ import annotations

import io
import json
import re
import time
import zipfile
from importlib import resources

import pytest

from quiltroll import presets, scenario, scenario_io
from quiltroll.errors import ScenarioError
from quiltroll.web import fields, jobs, runs, safety

# --- path confinement ----------------------------------------------------------------------


def test_run_folder_stays_directly_under_the_runs_folder(tmp_path):
    assert safety.run_folder(tmp_path, "20261217-070000-run-abc123") == (tmp_path / "20261217-070000-run-abc123").resolve()
    for name in ("..", ".", "../x", "a/b", "/etc", "", " a", "a b", "x" * 101, "a\nb", "~root", 12):
        with pytest.raises(ScenarioError, match="^run: must be a run folder's name"):
            safety.run_folder(tmp_path, name)


def test_a_link_out_of_the_runs_folder_is_refused(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    root = tmp_path / "runs"
    root.mkdir()
    (root / "escape").symlink_to(outside)
    with pytest.raises(ScenarioError, match="directly under the runs folder"):
        safety.run_folder(root, "escape")
    assert [r.name for r in runs.listing(root)] == []  # and not listed


# --- uploads -------------------------------------------------------------------------------


def test_upload_size_limits():
    assert safety.check_size(b"x" * 10, 10, "f") == b"x" * 10
    with pytest.raises(ScenarioError, match="^f: must be at most 0 kB; got 0 kB"):
        safety.check_size(b"x" * 11, 10, "f")
    with pytest.raises(ScenarioError, match="^f: is empty"):
        safety.check_size(b"", 10, "f")
    with pytest.raises(ScenarioError, match="must be at most 64 kB"):
        safety.read_toml_upload(b"#" * (safety.MAX_TOML_BYTES + 1))


def test_toml_upload_is_parsed_and_names_no_server_file():
    got = safety.read_toml_upload(b'[quilt]\nthickness_m = 0.02\n[greenhouse]\nprofile_csv = "/etc/passwd"\n'
                                  b'[conditions.soaked]\nkind = "wet"\nwater_uptake = 1.5\n')
    assert got == ({"quilt": {"thickness_m": 0.02}, "greenhouse": {}},
                   {"soaked": {"kind": "wet", "water_uptake": 1.5}})
    with pytest.raises(ScenarioError, match="^conditions.soaked.water_uptake: must be in"):
        safety.read_toml_upload(b'[conditions.soaked]\nkind = "wet"\nwater_uptake = -1\n')
    with pytest.raises(ScenarioError, match="^scenario upload: malformed TOML: "):
        safety.read_toml_upload(b"[quilt\n")
    with pytest.raises(ScenarioError, match="^scenario upload: is not a text file"):
        safety.read_toml_upload(b"\xff\xfe\x00")


def test_csv_upload_checked_as_the_cli_checks_it_without_naming_server_paths(tmp_path):
    good = b"y_m,z_m\n0,0\n1,0.9\n2,1.5\n"
    path = safety.read_csv_upload(good, tmp_path, "profile.csv")
    assert path.read_bytes() == good
    cases = {b"a,b\n1,2\n": "needs a header with columns y_m,z_m",
             b"y_m,z_m\n0,0\n1,x\n": "has a non-numeric value",
             b"y_m,z_m\n0,0\n1,1\n2,1.2\n3,2.5\n": "roof must be convex",
             b"y_m,z_m\n0,0\n": "needs at least 2 (y_m, z_m) points"}
    for data, words in cases.items():
        with pytest.raises(ScenarioError) as info:
            safety.read_csv_upload(data, tmp_path / "s", "profile.csv")
        msg = str(info.value)
        assert msg.startswith("greenhouse.profile_csv: ") and words in msg
        assert str(tmp_path) not in msg
        assert not (tmp_path / "s" / "profile.csv").exists()
    with pytest.raises(ScenarioError, match="must be at most 1024 kB"):
        safety.read_csv_upload(b"y_m,z_m\n" + b"0" * safety.MAX_CSV_BYTES, tmp_path, "p.csv")


def test_run_panel_inputs():
    assert safety.parse_duration("") is None and safety.parse_duration(" 2.5 ") == 2.5
    for bad in ("0", "-1", "nan", "inf"):
        with pytest.raises(ScenarioError, match=re.escape("--duration: must be in (0, 100000.0]; got ")):
            safety.parse_duration(bad)
    with pytest.raises(ScenarioError, match="^--duration: must be a number; got 'x'"):
        safety.parse_duration("x")
    assert safety.parse_rows("35,70") == (35, 70)
    with pytest.raises(ScenarioError, match="^--rows: "):
        safety.parse_rows("35,x")


def test_error_message_is_one_line():
    assert safety.message(ValueError("a\nb")) == "ValueError: a\\nb"
    assert safety.message(ScenarioError("quilt.rows", "must be 1")) == "quilt.rows: must be 1"


# --- editor fields -------------------------------------------------------------------------


def test_every_scenario_field_once_in_toml_order():
    names = [s.name for s in fields.specs()]
    d = scenario_io.load().to_dict()
    assert names == [f"{sec}.{k}" for sec, vals in d.items() for k in vals]


def test_field_message_is_the_cli_message(tmp_path):
    # the editor's check and the CLI's loader refuse the same values of each kind, naming the same
    # field: the same one line for a wrong type or choice; a number out of range gets the range in
    # the form's words and display unit (written out by hand here)
    in_words = {("quilt", "thickness_m"): "quilt.thickness_m: must be at least 0.5 and at most 50 cm; got 0.1 cm",
                ("numerics", "timestep_s"): 'numerics.timestep_s: must be > 0 and at most 50 ms or "auto"; got -1000 ms'}
    for sec, key, value, toml_value in (("quilt", "thickness_m", 0.001, "0.001"),
                                        ("quilt", "rows", 2.5, "2.5"),
                                        ("quilt", "rows", "many", '"many"'),
                                        ("quilt", "grid", "half", '"half"'),
                                        ("control", "enabled", 1, "1"),
                                        ("numerics", "timestep_s", -1, "-1")):
        f = tmp_path / "s.toml"
        f.write_text(f"[{sec}]\n{key} = {toml_value}\n")
        with pytest.raises(ScenarioError) as info:
            scenario_io.load(f)
        assert info.value.field == f"{sec}.{key}"
        spec = next(s for s in fields.specs() if s.name == f"{sec}.{key}")
        assert fields.check(spec, value) == in_words.get((sec, key), str(info.value))


def test_typed_text_is_read_as_toml_would_give_it():
    assert fields.parse_text("0.02") == 0.02 and isinstance(fields.parse_text("35"), int)
    assert fields.parse_text("auto") == "auto" and fields.parse_text('"auto"') == "auto"
    spec = next(s for s in fields.specs() if s.name == "quilt.thickness_m")
    assert fields.check(spec, fields.parse_text("abc")) == "quilt.thickness_m: must be a number; got 'abc'"
    assert fields.check(spec, fields.parse_text(fields.to_text(0.015))) is None


_BOUND = r"(-?[0-9.]+(?:e-?[0-9]+)?)"


def _inside_and_outside(allowed: str) -> tuple[list[float], list[float]]:
    """Values the range in words (``> 0 and at most 50 cm``: ``>``/``<`` open, ``at least``/``at
    most`` closed) says are allowed, and values it says are not, in the display unit, read from
    the text alone."""
    integer = allowed.startswith("an integer, ")
    lo = re.search(rf"(?:^|, )(>|at least) {_BOUND}", allowed)
    hi = re.search(rf"(<|at most) {_BOUND}", allowed)
    step = 1.0 if integer else None

    def nudge(x, up):
        return x + (1 if up else -1) * (step or max(abs(x) * 1e-6, 1e-9))

    inside, outside = [], []
    if lo:
        v = float(lo.group(2))
        (inside if lo.group(1) == "at least" else outside).append(v)
        outside.append(nudge(v, False))
        if not hi or nudge(v, True) < float(hi.group(2)):
            inside.append(nudge(v, True))
    if hi:
        v = float(hi.group(2))
        (inside if hi.group(1) == "at most" else outside).append(v)
        outside.append(nudge(v, True))
    return inside, outside


def test_each_fields_allowed_text_is_what_the_loader_accepts():
    """The form's range in words, read as a person reads it in the display unit and typed back
    (:func:`fields.from_text`), agrees with the loader: every value the text admits at its bounds
    is accepted by ``scenario.check_field`` and every value it excludes is refused; choice fields
    name exactly the values accepted; notes come from the preset's own comment beside each key."""
    preset = resources.files(presets).joinpath("paper_1to5.toml").read_text()
    checked = 0
    for spec in fields.specs():
        if spec.kind in ("float", "int"):
            inside, outside = _inside_and_outside(spec.allowed)
            assert inside and outside, spec.name
            for v in inside:
                scenario.check_field(spec.section, spec.key, fields.from_text(repr(int(v) if spec.kind == "int" else v), spec))
            for v in outside:
                with pytest.raises(ScenarioError):
                    scenario.check_field(spec.section, spec.key,
                                         fields.from_text(repr(int(v) if spec.kind == "int" else v), spec))
            checked += len(inside) + len(outside)
            assert spec.unit == "-" or spec.allowed.removesuffix(' or "auto"').endswith(f" {spec.unit}"), spec.name
        elif spec.kind == "choice":
            named = re.findall(r"'([^']*)'", spec.allowed)
            for v in named:
                scenario.check_field(spec.section, spec.key, v)
            with pytest.raises(ScenarioError):
                scenario.check_field(spec.section, spec.key, "".join(named) + "x")
        if spec.note:  # the note's first word stands on the key's own line, in its section of the preset
            section = preset.split(f"[{spec.section}]")[1].split("\n[")[0]
            line = next(x for x in section.splitlines() if re.match(rf"\s*{spec.key}\s*=", x))
            assert spec.note.split()[0] in line.partition("#")[2], spec.name
    assert checked > 150


def test_templates_resolve():
    assert fields.template_names()[0] == fields.PAPER
    for name in fields.template_names():
        scenario.from_dict(fields.template_dict(name))
    with pytest.raises(ScenarioError, match="^template: must be one of"):
        fields.template_dict("/etc/passwd")


# --- run folders ---------------------------------------------------------------------------


def test_listing_kinds_and_zip(tmp_path):
    run = tmp_path / "a-run"
    run.mkdir()
    (run / "timeseries.csv").write_text("t_s\n0\n")
    (run / "summary.json").write_text(json.dumps({"stop_reason": "wound"}))
    (run / "snapshots").mkdir()
    (run / "snapshots" / "s.png").write_bytes(b"png")
    (run / "link").symlink_to("/etc/hostname")
    (tmp_path / "b-size").mkdir()
    (tmp_path / "b-size" / "sizing.json").write_text("{}")
    (tmp_path / "c-empty").mkdir()
    (tmp_path / "bad name").mkdir()
    kinds = {r.name: (r.kind, r.status) for r in runs.listing(tmp_path)}
    assert kinds == {"a-run": ("run", "wound"), "b-size": ("size", ""), "c-empty": ("incomplete", "")}
    with zipfile.ZipFile(io.BytesIO(runs.zip_bytes(run))) as zf:
        assert sorted(zf.namelist()) == ["a-run/snapshots/s.png", "a-run/summary.json", "a-run/timeseries.csv"]


# --- the job queue -------------------------------------------------------------------------

QUICK = '[greenhouse]\napron_m = 0.0\n[quilt]\nlength_m = 2.0\ngrid = "reduced"\n'


def _wait(q, job, timeout=600):  # seconds on a starved machine; about 2 s on a free one
    deadline = time.time() + timeout
    while job.active and time.time() < deadline:
        q.poll()
        time.sleep(0.1)
    q.poll()
    assert not job.active, f"job still {job.status} after {timeout} s"


@pytest.fixture
def queue(tmp_path):
    """A job queue over a one-worker pool, and the quick scenario's TOML."""
    sc = tmp_path / "quick.toml"
    sc.write_text(QUICK)
    q = jobs.JobQueue(tmp_path / "runs", workers=1)
    try:
        yield q, scenario_io.load(sc).dumps()
    finally:
        q.shutdown()


def test_job_queue_runs_reports_progress_and_takes_a_queued_job_off(tmp_path, queue):
    q, toml = queue
    first = q.submit("run", toml, duration_s=2.0)
    queued = q.submit("run", toml, duration_s=1.0)  # waits for the one worker (another tab's job)
    second = q.submit("run", toml, duration_s=2.0)
    q.cancel(second.id)
    _wait(q, first)
    _wait(q, queued)
    _wait(q, second)
    assert queued.status == "done" and queued.started >= first.ended - 0.5  # one after the other
    assert first.status == "done" and first.message == "stopped: duration"
    assert first.t_s == pytest.approx(2.0) and first.total_s == pytest.approx(2.0)
    s = json.loads((tmp_path / "runs" / first.name / "summary.json").read_text())
    assert len(first.torque_points) == len(first.t_points) == 200  # every record, 10 ms apart
    # every record came: their largest torque is the run's, of the start-up transient or the roll-up
    assert max(first.torque_points) == pytest.approx(max(s["max_torque_Nm"], s["startup_max_torque_Nm"]))
    assert second.status == "cancelled"
    assert runs.kind_of(tmp_path / "runs" / second.name) == "incomplete"
    assert json.loads((tmp_path / "runs" / second.name / jobs.META).read_text())["status"] == "cancelled"


def test_job_queue_runs_a_convergence_study_in_turns_with_a_run_and_reports_torque_and_eta(tmp_path, queue):
    q, toml = queue
    seen = []
    job = q.submit("convergence", toml, duration_s=1.0, options={"rows": [20, 30]})
    run = None
    deadline = time.time() + 600
    while job.active and time.time() < deadline:
        q.poll()
        seen.append((job.status, job.torque_Nm, job.peak_Nm, job.eta_s))
        if run is None and job.status == "running":  # another tab's run, into the same one-worker pool
            run = q.submit("run", toml, duration_s=0.5)
        time.sleep(0.05)
    _wait(q, job)
    _wait(q, run)
    assert job.status == "done", job.message
    folder = tmp_path / "runs" / job.name
    assert runs.kind_of(folder) == "convergence"
    table = (folder / "convergence.csv").read_text().splitlines()
    assert len(table) == 1 + 4  # uniform and roll gradings x 20 and 30 rows
    assert job.case == 4 and job.t_s == pytest.approx(1.0) and job.total_s == pytest.approx(1.0)  # the last case
    assert job.cases_done == job.n_cases == 4 and job.fraction == 1.0
    # while it ran: torque so far and an ETA
    assert any(st == "running" and tq is not None and pk is not None and eta is not None and eta > 0
               for st, tq, pk, eta in seen)
    # the last report of the last case saw all its records: the torque at its end, the peak of
    # its summary (the roll-up after the speed ramp)
    last = folder / job.case_name
    assert job.torque_Nm == pytest.approx(runs.timeseries(last)["torque_Nm"].iloc[-1])
    assert job.peak_Nm == json.loads((last / "summary.json").read_text())["max_torque_Nm"]
    # the run waited for a case of the study, not for the whole study
    assert run.status == "done" and job.started < run.started and run.ended < job.ended


def test_cancel_of_a_study_stops_only_its_cases(tmp_path, queue):
    q, toml = queue
    study = q.submit("convergence", toml, duration_s=30.0, options={"rows": [20, 30]})
    deadline = time.time() + 600
    while study.case == 0 and time.time() < deadline:  # its first case is running
        time.sleep(0.05)
    run = q.submit("run", toml, duration_s=1.0)  # another tab's, waiting behind that case
    q.cancel(study.id)
    _wait(q, study)
    _wait(q, run)
    assert study.status == "cancelled"
    assert study.message == ("cut short: uniform_rows020_dtauto; not run: uniform_rows030_dtauto, "
                             "roll_rows020_dtauto, roll_rows030_dtauto")
    s = json.loads((tmp_path / "runs" / study.name / "uniform_rows020_dtauto" / "summary.json").read_text())
    assert s["stop_reason"] == "interrupted" and 0.0 < s["sim_s"] < 30.0
    assert run.status == "done" and run.message == "stopped: duration"


def test_a_dead_progress_queue_is_raised_not_swallowed(tmp_path):
    # regression: poll() caught every exception while reading the runs' messages, so a manager
    # that had died froze every job's card without a word; only an empty queue is nothing to do
    q = jobs.JobQueue(tmp_path / "runs", workers=1)
    manager = q.pool._manager._process
    try:
        q.poll()  # the empty queue: returns
        manager.kill()  # the manager dies, as when the OS kills it
        manager.join()
        with pytest.raises((EOFError, OSError)):  # a proxy to a dead manager: broken pipe
            q.poll()
        # the server's poll then marks every active job failed, saying why, and goes on
        from quiltroll.web import app

        q.jobs["j1"] = jobs.Job(id="j1", kind="run", name="r", label="r", status="running")
        q.jobs["j2"] = jobs.Job(id="j2", kind="run", name="s", label="s", status="done")
        app._poll_once(q)
        assert q.jobs["j1"].status == "failed" and "can no longer be read" in q.jobs["j1"].message
        assert q.jobs["j2"].status == "done"
    finally:
        q.pool._executor.shutdown()


def test_serve_options_are_refused_in_one_line(tmp_path, capsys):
    from quiltroll import cli

    def code(argv):  # argparse's refusals exit, the others return
        try:
            return cli.main(argv)
        except SystemExit as exc:
            return exc.code

    a_file = tmp_path / "f"
    a_file.write_text("")
    for argv, words in ((["serve", "--port", "x"], "--port: must be an integer in [1, 65535]; got 'x'"),
                        (["serve", "--port", "70000"], "--port: must be an integer in [1, 65535]"),
                        (["serve", "--jobs", "0"], "--jobs: must be an integer >= 1"),
                        (["serve", "--runs", str(a_file)], f"--runs: must be a folder (new or existing); {a_file} is a file")):
        assert code(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("quiltroll: error: ") and words in err and err.count("\n") == 1


def test_upload_requests_refused_by_length():
    big = str(safety.MAX_UPLOAD_REQUEST_BYTES + 1)
    assert safety.upload_request_refusal("POST", "/_nicegui/client/a/upload/3", big).startswith(
        "upload: must be at most")
    assert safety.upload_request_refusal("POST", "/_nicegui/client/a/upload/3", None) == "upload: needs a Content-Length"
    assert safety.upload_request_refusal("POST", "/_nicegui/client/a/upload/3", "1000") is None
    assert safety.upload_request_refusal("GET", "/download/x.zip", None) is None


def test_a_short_runs_torque_axis_fits_its_data_not_the_whole_roll_ups_theory():
    # 3 s of a full-scale roll-up (a few hundred N m) beside the ideal path's theory over the whole
    # roll-up (up to 3000 N m): the axis held 0..3000 and squashed the run to a line at the bottom
    from quiltroll.web import figures

    ts = {"t_s": [0.0, 1.0, 2.0, 3.0], "torque_Nm": [0.0, 180.0, 260.0, 240.0],
          "theory_torque_Nm": [150.0, 200.0, 230.0, 250.0], "slope_deg": [40.0] * 4, "rolled_length_m": [0.0] * 4}
    theory = {"t_s": [0.0, 100.0, 300.0], "theory_torque_Nm": [150.0, 3000.0, 1000.0]}
    layout = figures.torque(ts, theory)["layout"]
    lo, hi = layout["yaxis"]["range"]
    assert lo <= 0.0 and 260.0 <= hi < 300.0  # the data with 5 % of its span (260 N m) to spare
    assert layout["xaxis"]["range"] == [0.0, 3.0]


def test_a_run_done_is_whole_on_its_bar():
    # issue 40 item 6: a run that wound its quilt at 80 s of the 120 s its total allows (1.5 x the
    # theory's time) stopped its bar at 80 / 120 = 67 %
    job = jobs.Job("1", "run", "r", "r", status="running", t_s=80.0, total_s=120.0)
    assert job.fraction == pytest.approx(80.0 / 120.0)
    job.status = "done"
    assert job.fraction == 1.0
    job.status = "cancelled"  # a cancelled run shows how far it got
    assert job.fraction == pytest.approx(80.0 / 120.0)
