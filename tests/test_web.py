"""``quiltroll serve`` driven by Playwright in headless Chromium: editor, runs, results, safety.

Each test starts from a fresh page of one server (module fixture) on a temporary runs folder. The
runs are tiny: the roof-only 1:5 quilt on the reduced grid, a few simulated seconds (about a
second of wall time each). The harness (server, browser, waits) is :mod:`webtools`.
"""

from __future__ import annotations

import json
import re
import urllib.error
import urllib.request
import zipfile
from pathlib import Path

import pytest

from quiltroll import cli
from webtools import (DURATION_S, ENDED, JOB_LIMIT_S, ROOF_ONLY_TOML, _choose, _field, _fill, _IMPORT_ERROR,
                      _message, _missing, _new_job, _open, _quick_scenario, _shot, _start, _start_server,
                      _stop_server, _until, expect)

def _cli_run(tmp_path: Path, toml: str, duration: str) -> tuple[Path, dict]:
    sc = tmp_path / "cli.toml"
    sc.write_text(toml)
    out = tmp_path / "cli-run"
    assert cli.main(["run", str(sc), "--out", str(out), "--duration", duration, "--quiet"]) == 0
    return out, json.loads((out / "summary.json").read_text())


def test_template_fields_units_and_help(page):
    # every field of the TOML is there, grouped by section, in words with its display unit (the
    # thickness in cm: 0.015 m is 1.5) and allowed range
    expect(_field(page, "quilt.thickness_m")).to_have_value("1.5")
    expect(page.get_by_test_id("section-quilt").get_by_text("quilt thickness [cm]", exact=True)).to_be_visible()
    # the help: the TOML key, the range and the preset's note beside the key, on hover
    _field(page, "quilt.thickness_m").hover()
    expect(page.locator(".q-tooltip")).to_have_text(
        "TOML quilt.thickness_m [m]; allowed: at least 0.5 and at most 50 cm. Table 2, case 1: thickness 1.5 cm")
    page.mouse.move(0, 0)
    expect(_message(page, "quilt.thickness_m")).to_have_text("at least 0.5 and at most 50 cm")
    expect(_message(page, "quilt.rows")).to_have_text('an integer, at least 2 and at most 2000 or "auto"')
    for sec in ("greenhouse", "quilt", "shaft", "drive", "machine", "motor", "frame", "control", "contact",
                "numerics", "theory"):
        expect(page.get_by_test_id(f"section-{sec}")).to_be_visible()
    _shot(page, "editor")
    # a full-scale template fills the form; the paper 1:5 brings the preset back
    _choose(page, "template", "liaoshen_60x8")
    expect(_field(page, "quilt.width_m")).to_have_value("60.0")
    expect(_field(page, "quilt.rows")).to_have_value("166")
    _choose(page, "template", "paper 1:5 (default)")
    expect(_field(page, "quilt.width_m")).to_have_value("3.0")


def test_invalid_value_shows_the_cli_message_and_blocks_the_run(page, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[quilt]\nthickness_m = 0.001\n")
    assert cli.main(["run", str(bad), "--out", str(tmp_path / "x")]) == 2
    cli_message = capsys.readouterr().err.strip().removeprefix("quiltroll: error: ")
    assert cli_message.startswith("quilt.thickness_m: ")
    # the form refuses the same 1 mm, naming the same field, its range in the form's cm
    form_message = "quilt.thickness_m: must be at least 0.5 and at most 50 cm; got 0.1 cm"
    _fill(page, "quilt.thickness_m", "0.1")
    expect(_message(page, "quilt.thickness_m")).to_have_text(form_message)
    expect(page.get_by_test_id("scenario-error")).to_have_text(f"cannot run: {form_message}")
    expect(page.get_by_test_id("start")).to_be_disabled()
    _shot(page, "invalid")
    # a whole-scenario check (quilt longer than roof plus apron) lands on its field too
    _fill(page, "quilt.thickness_m", "1.5")
    _fill(page, "quilt.length_m", "9")
    expect(_message(page, "quilt.length_m")).to_contain_text("quilt.length_m: must be in (0, ")
    _fill(page, "quilt.length_m", "3.0")
    expect(page.get_by_test_id("start")).to_be_enabled()
    # the run panel's duration, refused as `quiltroll run --duration -1` refuses it; nothing starts
    with pytest.raises(SystemExit):
        cli.main(["run", "--duration", "-1"])
    cli_duration = capsys.readouterr().err.strip().removeprefix("quiltroll: error: ").split(" (see ")[0]
    _fill(page, "duration", "-1")
    page.get_by_test_id("start").click()
    expect(_message(page, "duration")).to_have_text(cli_duration)
    expect(page.get_by_test_id("tab-scenario")).to_have_attribute("aria-selected", "true")


def test_run_progress_plot_summary_equal_the_cli_and_zip(page, tmp_path, runs_dir):
    _quick_scenario(page)
    job = _until(page, _start(page, DURATION_S), "job-state", ENDED)
    folder = runs_dir / job.get_attribute("data-testid").removeprefix("job-")
    expect(job.get_by_test_id("job-state")).to_have_text("finished (stopped: duration)")
    # progress: the simulated time reached and the torque at the end
    expect(job.get_by_test_id("job-progress")).to_contain_text(f"simulated {float(DURATION_S):.1f} s of "
                                                              f"{float(DURATION_S):.1f} s; torque now ")
    expect(job.locator(".js-plotly-plot")).to_be_visible()
    _shot(page, "runs")
    job.get_by_test_id("job-show").click()
    table = page.get_by_test_id("run-summary")
    expect(table).to_be_visible()
    expect(page.locator("[data-testid=torque-plot].js-plotly-plot")).to_be_visible()
    cli_dir, s = _cli_run(tmp_path, ROOF_ONLY_TOML, DURATION_S)
    assert s["max_torque_Nm"] > 1.0  # a loaded roll-up, not an empty run
    # the summary as the run's report.md gives it, row for row, each number rounded to what it
    # carries: at most 3 decimals, no float noise
    shown = [r.locator("td").all_inner_texts() for r in table.locator("tbody tr").all()]
    md = (folder / "report.md").read_text()
    assert len(shown) >= 8
    for quantity, value in shown:
        assert f"| {quantity} | {value} |" in md
        assert not re.search(r"\d\.\d{4,}", value), value
    # the plot carries simulation, theory on the state, theory on the ideal path, slope, rolled length
    n_traces = page.locator("[data-testid=torque-plot].js-plotly-plot").evaluate("e => e.data.length")
    assert n_traces == 5
    _shot(page, "results")
    with page.expect_download() as dl:
        page.get_by_test_id("zip-link").click()
    path = tmp_path / "run.zip"
    dl.value.save_as(path)
    with zipfile.ZipFile(path) as zf:
        names = zf.namelist()
        top = names[0].split("/")[0]
        for f in ("summary.json", "timeseries.csv", "scenario.toml", "torque.png", "report.md", "input.toml"):
            assert f"{top}/{f}" in names
        # the same records as the CLI's run, to the last digit
        assert zf.read(f"{top}/timeseries.csv") == (cli_dir / "timeseries.csv").read_bytes()
    # the side-view animation: a queued job, then shown with the run
    anim = _new_job(page, lambda: page.get_by_test_id("animate").click())  # not its run's card
    anim = _until(page, anim, "job-state", r"^(finished$|cancelled|failed)")
    expect(anim.get_by_test_id("job-state")).to_have_text("finished")
    anim.get_by_test_id("job-show").click()
    img = page.get_by_test_id("animation")
    expect(img).to_be_visible()
    src = img.locator("img").get_attribute("src")  # served from the run folder by name: /media/NAME/FILE
    _shot(page, "animation")
    with urllib.request.urlopen(page.url.split("#")[0].rstrip("/") + src, timeout=10) as r:
        gif = r.read()
    assert gif[:6] in (b"GIF87a", b"GIF89a") and len(gif) > 1000


def test_cancel_keeps_partial_results(page):
    # the default grid: slow enough to be caught running (0.2-0.4 s wall per simulated s since issue
    # 26's planar quilt, so 120 s simulated last 25-50 s; 30 s lasted 18-120 s before it)
    job = _start(page, "120")
    progress = job.get_by_test_id("job-progress")
    _until(page, job, "job-state", "^running")
    _until(page, job, "job-progress", "simulated 0.0 s", absent=True)
    expect(job.get_by_test_id("job-state")).to_have_text("running")
    assert "of 120.0 s" in progress.inner_text() and "ETA" in progress.inner_text()
    _shot(page, "running")
    job.get_by_test_id("job-cancel").click()
    _until(page, job, "job-state", ENDED)
    expect(job.get_by_test_id("job-state")).to_contain_text("cancelled")
    job.get_by_test_id("job-show").click()
    summary = page.get_by_test_id("run-summary")
    expect(summary.locator("tr", has_text="stop")).to_contain_text("interrupted")
    simulated = summary.locator("tr", has_text="simulated").locator("td").last.inner_text()
    sim = float(re.match(r"(\d+\.\d) s in ", simulated).group(1))
    assert 0.0 < sim < 120.0
    expect(page.locator("[data-testid=torque-plot].js-plotly-plot")).to_be_visible()


def test_upload_roof_csv_and_toml_round_trip(page, tmp_path):
    import numpy as np

    # a convex roof of measured points: a quarter-ish arc through (0, 0) and (2, 1.5)
    y = np.linspace(0.0, 2.0, 21)
    z = 1.5 * np.sin(0.5 * np.pi * y / 2.0)
    good = tmp_path / "roof.csv"
    good.write_text("y_m,z_m\n" + "".join(f"{a:.4f},{b:.4f}\n" for a, b in zip(y, z)))
    bad = tmp_path / "bad.csv"
    bad.write_text("y_m,z_m\n0,0\n1,1\n2,1.2\n3,2.5\n")  # slope rises again: not convex
    _choose(page, "greenhouse.profile", "points")
    expect(page.get_by_test_id("csv-error")).to_have_text(
        'greenhouse.profile_csv: is required when profile = "points"')
    expect(page.get_by_test_id("start")).to_be_disabled()
    page.get_by_test_id("csv-upload").locator("input[type=file]").set_input_files(str(bad))
    expect(page.get_by_test_id("csv-error")).to_contain_text("greenhouse.profile_csv: roof must be convex")
    expect(page.get_by_test_id("csv-state")).to_have_text("profile_csv: none uploaded")
    page.get_by_test_id("csv-upload").locator("input[type=file]").set_input_files(str(good))
    expect(page.get_by_test_id("csv-state")).to_have_text("profile_csv: uploaded, 21 points")
    expect(page.get_by_test_id("csv-error")).to_have_text("")
    expect(page.get_by_test_id("start")).to_be_enabled()
    _shot(page, "roof_csv")
    # a run on the uploaded roof: the CSV travels into the run folder beside its scenario
    _choose(page, "quilt.grid", "reduced")
    job = _until(page, _start(page, "1"), "job-state", ENDED)
    expect(job.get_by_test_id("job-state")).to_have_text("finished (stopped: duration)")
    page.get_by_test_id("tab-scenario").click()
    # the TOML downloaded names the upload by its plain name (no server path), and loads back
    _fill(page, "quilt.thickness_m", "1.8")  # cm
    with page.expect_download() as dl:
        page.get_by_test_id("toml-download").click()
    got = tmp_path / "got.toml"
    dl.value.save_as(got)
    import tomllib

    data = tomllib.loads(got.read_text())
    assert data["greenhouse"]["profile"] == "points" and data["greenhouse"]["profile_csv"] == "profile.csv"
    assert data["quilt"]["thickness_m"] == 0.018
    up = tmp_path / "up.toml"
    up.write_text('[quilt]\nthickness_m = 0.025\n[greenhouse]\nprofile_csv = "/etc/passwd"\n')
    page.get_by_test_id("toml-upload").locator("input[type=file]").set_input_files(str(up))
    expect(_field(page, "quilt.thickness_m")).to_have_value("2.5")  # 0.025 m in cm
    expect(_field(page, "greenhouse.profile")).to_have_value("arc")  # the upload overlays the paper default
    junk = tmp_path / "junk.toml"
    junk.write_text("[quilt\nthickness_m = ")
    page.get_by_test_id("toml-upload").locator("input[type=file]").set_input_files(str(junk))
    expect(page.get_by_test_id("toml-error")).to_contain_text("scenario upload: malformed TOML")


def test_an_upload_the_browser_refuses_says_why(page, tmp_path):
    # issue 40 item 8: a 30-byte .txt on the TOML uploader said "must be at most 64 kB"
    txt = tmp_path / "notes.txt"
    txt.write_text("thickness_m = 0.02 # 30 bytes\n")
    page.get_by_test_id("toml-upload").locator("input[type=file]").set_input_files(str(txt))
    expect(page.get_by_test_id("toml-error")).to_have_text("scenario upload: must be a .toml file")
    big = tmp_path / "big.toml"
    big.write_text("#" * (65 * 1024))
    page.get_by_test_id("toml-upload").locator("input[type=file]").set_input_files(str(big))
    expect(page.get_by_test_id("toml-error")).to_have_text("scenario upload: must be at most 64 kB")
    page.get_by_test_id("csv-upload").locator("input[type=file]").set_input_files(str(txt))
    expect(page.get_by_test_id("csv-error")).to_have_text("greenhouse.profile_csv: must be a .csv file")


def test_past_runs_listed_after_a_restart_and_overlaid(browser, tmp_path):
    if _IMPORT_ERROR:
        _missing(_IMPORT_ERROR)
    runs = tmp_path / "runs"
    for name, thick in (("cli-thin", 0.015), ("cli-thick", 0.02)):
        sc = tmp_path / f"{name}.toml"
        sc.write_text(ROOF_ONLY_TOML.replace("thickness_m = 0.02", f"thickness_m = {thick}"))
        assert cli.main(["run", str(sc), "--out", str(runs / name), "--duration", "2", "--quiet"]) == 0
    proc, url = _start_server(runs)
    try:
        ctx, pg = _open(browser, url)
        pg.get_by_test_id("tab-results").click()
        # each labelled from its scenario.toml (the quilt's length, thickness and grid: 2 m, 1.5 or
        # 2 cm, the paper's 70 x 10 fragments on the reduced grid), kind and stop, and named
        thin, thick = "2 m, 1.5 cm, 70x10 reduced", "2 m, 2 cm, 70x10 reduced"
        pg.get_by_test_id("run-picker").click()
        expect(pg.get_by_role("option", name=f"{thin} (run, duration) · cli-thin")).to_be_visible()
        expect(pg.get_by_role("option", name=f"{thick} (run, duration) · cli-thick")).to_be_visible()
        pg.keyboard.press("Escape")
        pg.get_by_test_id("overlay-picker").click()
        pg.get_by_role("option", name=f"{thin} · cli-thin", exact=True).click()
        pg.get_by_role("option", name=f"{thick} · cli-thick", exact=True).click()
        pg.keyboard.press("Escape")
        pg.get_by_test_id("overlay").click()
        plot = pg.locator("[data-testid=overlay-plot].js-plotly-plot")
        expect(plot).to_be_visible()
        assert plot.evaluate("e => e.data.map(d => d.name)") == [
            f"{thin}: torque", f"{thin}: theory", f"{thick}: torque", f"{thick}: theory"]
        _shot(pg, "overlay")
        ctx.close()
    finally:
        _stop_server(proc)


@pytest.mark.parametrize("path, status, text", [
    ("download/%2e%2e.zip", 400, "run: must be a run folder's name"),
    ("download/no-such-run.zip", 404, "run: no run folder named 'no-such-run'"),
    ("download/a%20b.zip", 400, "run: must be a run folder's name"),
])
def test_malformed_requests_get_one_line_not_a_traceback(server, path, status, text):
    with pytest.raises(urllib.error.HTTPError) as info:
        urllib.request.urlopen(server + path, timeout=10)
    body = info.value.read().decode()
    assert info.value.code == status
    assert body.startswith(text) and body.count("\n") == 1 and "Traceback" not in body


def test_sizing_shows_the_answer_and_table_of_quiltroll_size(page, tmp_path, capsys):
    # the scenario and its own operating condition come in an uploaded TOML, as `quiltroll size` reads them
    sc = tmp_path / "size.toml"
    sc.write_text(ROOF_ONLY_TOML + '[conditions.soaked]\nkind = "wet"\nwater_uptake = 1.5\n')
    page.get_by_test_id("toml-upload").locator("input[type=file]").set_input_files(str(sc))
    expect(page.get_by_test_id("conditions")).to_have_text("sizing conditions from the uploaded TOML: soaked")
    expect(_field(page, "quilt.grid")).to_have_value("reduced")
    _choose(page, "job-kind", "sizing")
    job = _until(page, _start(page, "2"), "job-state", ENDED)
    expect(job.get_by_test_id("job-state")).to_have_text("finished")
    job.get_by_test_id("job-show").click()
    out = tmp_path / "size"
    assert cli.main(["size", str(sc), "--out", str(out), "--duration", "2", "--jobs", "1"]) == 0
    capsys.readouterr()
    info = json.loads((out / "sizing.json").read_text())
    expect(page.get_by_test_id("sizing-answer")).to_have_text(info["answer"])
    table = page.get_by_test_id("sizing-table")
    expect(table.locator("tbody tr")).to_have_count(len(info["rows"]))  # one design per layout
    assert len(info["rows"]) == 3
    first = info["rows"][0]
    expect(table.locator("tbody tr").first).to_contain_text(first["layout"])
    expect(table.locator("tbody tr").first).to_contain_text(first["tube"])
    conds = page.get_by_test_id("sizing-conditions")
    expect(conds.locator("tbody tr")).to_have_count(1)
    expect(conds.locator("tbody tr").first).to_contain_text("soaked")
    _shot(page, "sizing")


def test_table2_study_lists_its_cases(page):
    _choose(page, "quilt.grid", "reduced")
    _choose(page, "job-kind", "Table 2 study")
    job = _start(page, "1")
    progress = job.get_by_test_id("job-progress")
    # while it runs: the case, its torque so far and an ETA from the pace
    _until(page, job, "job-progress", r"torque now -?\d+\.\d\d N m, peak -?\d+\.\d\d N m; .*ETA \d+(\.\d)? (s|min|h)")
    _shot(page, "study_running")
    _until(page, job, "job-state", ENDED)
    expect(job.get_by_test_id("job-state")).to_have_text("finished")
    # its cases one after the other in the one worker (1 and 3 run once: 3 cases)
    expect(progress).to_contain_text("case 3 of 3 (case4_t1.5cm_L200cm): simulated 1.0 s of 1.0 s")
    expect(progress).to_contain_text("3 of 3 cases done")
    shown_peak = float(re.search(r"peak (-?\d+\.\d\d) N m", progress.inner_text()).group(1))
    job.get_by_test_id("job-show").click()
    rows = page.get_by_test_id("study-table").locator("tbody tr")
    expect(rows).to_have_count(4)  # the four cases of Table 2 (1 and 3, one condition, ran once)
    expect(page.get_by_test_id("study-table")).to_contain_text("case2_t2.0cm_L300cm")
    # the peak the progress showed last is the last case's peak in the study's table
    header = page.get_by_test_id("study-table").locator("thead th").all_inner_texts()
    cells = rows.filter(has_text="case4_t1.5cm_L200cm").locator("td").all_inner_texts()
    assert shown_peak == pytest.approx(float(cells[header.index("peak_Nm")]), abs=0.005)


def test_an_oversized_upload_is_refused_before_it_is_read(server):
    # whatever the browser's uploader allows, the server reads no upload over the largest file: the
    # answer comes on the headers alone, before any of the 2 MB announced is sent
    import http.client
    from urllib.parse import urlsplit

    u = urlsplit(server)
    conn = http.client.HTTPConnection(u.hostname, u.port, timeout=10)
    conn.putrequest("POST", "/_nicegui/client/x/upload/1")
    conn.putheader("Content-Type", "application/octet-stream")
    conn.putheader("Content-Length", str(2 * 1024 * 1024))
    conn.endheaders()
    r = conn.getresponse()
    body = r.read().decode()
    conn.close()
    assert r.status == 413
    assert body == "upload: must be at most 1088 kB; got 2048 kB\n"


def test_ctrl_c_on_the_server_stops_a_running_job_which_keeps_its_results(browser, tmp_path):
    import signal

    if _IMPORT_ERROR:
        _missing(_IMPORT_ERROR)
    runs = tmp_path / "runs"
    proc, url = _start_server(runs)
    try:
        ctx, pg = _open(browser, url)
        pg.get_by_test_id("tab-scenario").click()
        job = _start(pg, "30")  # the default grid, as in the cancel test
        _until(pg, job, "job-progress", "simulated 0.0 s", absent=True)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=JOB_LIMIT_S) == 130  # after the job has written its results
        ctx.close()
    finally:
        if proc.poll() is None:
            _stop_server(proc)
    (folder,) = runs.iterdir()
    s = json.loads((folder / "summary.json").read_text())
    assert s["stop_reason"] == "interrupted" and 0.0 < s["sim_s"] < 30.0
    assert json.loads((folder / "web.json").read_text())["status"] == "cancelled"
