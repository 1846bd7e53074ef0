"""The Runs tab in a browser (issue 29, items 3 and 4): jobs named by a label (its default from
the form), the newest job on top, the past run folders' cards after a restart, and cancel that
shows at once (a running job "stopping...", a queued one cancelled while the job ahead runs).

The harness (server, browser, waits) is :mod:`webtools`; the runs are the quick roof-only 1:5
quilt on the reduced grid, a few simulated seconds, except the job that must be caught running
(the default grid, as in ``test_web.py``'s cancel test).
"""

from __future__ import annotations

import json
import re
import time

import pytest

from quiltroll import cli
from webtools import (ENDED, JOB_LIMIT_S, ROOF_ONLY_TOML, _choose, _field, _fill, _IMPORT_ERROR, _missing, _new_job, _open,
                      _quick_scenario, _start, _start_server, _stop_server, _until, expect)


def _name(card) -> str:
    return card.get_attribute("data-testid").removeprefix("job-")


def _state(card) -> str:
    return card.get_by_test_id("job-state").inner_text(timeout=5_000)


def test_a_job_is_named_by_its_label_and_the_newest_is_on_top(page, runs_dir):
    label = _field(page, "job-label")
    # the default: the template last loaded, the quilt's length, thickness and grid, the duration
    # (the paper's 1:5 preset: 3 m long, 1.5 cm thick, 70 x 10 fragments on the automatic grid)
    expect(label).to_have_value("paper 1:5, 3 m, 1.5 cm, 70x10, until wound")
    _choose(page, "template", "liaoshen_60x8")  # its preset: 8.3 m long, 3 cm thick, 166 x 10, reduced
    expect(label).to_have_value("liaoshen_60x8, 8.3 m, 3 cm, 166x10 reduced, until wound")
    _choose(page, "template", "paper 1:5 (default)")
    _quick_scenario(page)  # 2 m, 2 cm, reduced grid
    _fill(page, "duration", "1")
    expect(label).to_have_value("paper 1:5, 2 m, 2 cm, 70x10 reduced, 1 s")
    first = _until(page, _start(page, "1"), "job-state", ENDED)  # its default label
    expect(first.get_by_test_id("job-state")).to_have_text("finished (stopped: duration)")
    expect(first).to_contain_text(f"paper 1:5, 2 m, 2 cm, 70x10 reduced, 1 s: {_name(first)}")
    # a label of one's own: on the card, in the folder's web.json, in the pickers, in the legend
    page.get_by_test_id("tab-scenario").click()
    _fill(page, "job-label", "thick quilt")
    second = _until(page, _start(page, "1"), "job-state", ENDED)
    expect(second.get_by_test_id("job-state")).to_have_text("finished (stopped: duration)")
    expect(second).to_contain_text(f"thick quilt: {_name(second)}")
    assert json.loads((runs_dir / _name(second) / "web.json").read_text())["label"] == "thick quilt"
    page.get_by_test_id("tab-scenario").click()
    expect(label).to_have_value("thick quilt")  # an edited label stays for the next job
    third = _until(page, _start(page, "1"), "job-state", ENDED)
    expect(third.get_by_test_id("job-state")).to_have_text("finished (stopped: duration)")
    # newest on top: the three cards of this test, down the Runs tab, third, second, first
    tops = [c.bounding_box()["y"] for c in (third, second, first)]
    assert tops == sorted(tops) and len(set(tops)) == 3, tops
    names = [_name(c) for c in (third, second, first)]
    # the pickers newest first, by label
    page.get_by_test_id("tab-results").click()
    page.get_by_test_id("refresh").click()
    page.get_by_test_id("run-picker").click()
    opts = page.get_by_role("option").all_inner_texts()
    page.keyboard.press("Escape")
    at = [next(i for i, o in enumerate(opts) if o.endswith(n)) for n in names]
    assert at == sorted(at), opts
    assert opts[at[1]] == f"thick quilt (run, done) · {names[1]}"
    # the overlay of the two "thick quilt" runs: their legend names kept apart by the folder's tag
    page.get_by_test_id("overlay-picker").click()
    for n in names[:2]:
        page.get_by_role("option", name=f"thick quilt · {n[-6:]}", exact=True).click()
    page.keyboard.press("Escape")
    page.get_by_test_id("overlay").click()
    plot = page.locator("[data-testid=overlay-plot].js-plotly-plot")
    expect(plot).to_be_visible()
    legend = plot.evaluate("e => e.data.map(d => d.name)")
    assert sorted(legend) == sorted(f"thick quilt [{n[-6:]}]: {w}" for n in names[:2] for w in ("torque", "theory"))


def _watch(pg, card, until: str, also=None) -> list[tuple[str, str | None]]:
    """The distinct state texts of ``card`` (with ``also``'s state at each) as the page shows
    them, polled until ``card``'s matches ``until``."""
    seen: list[tuple[str, str | None]] = []
    deadline = time.monotonic() + JOB_LIMIT_S
    while time.monotonic() < deadline:
        if not pg.evaluate("window.quiltrollTestPage === true"):
            pytest.fail("the page reloaded")
        now = (_state(card), None if also is None else _state(also))
        if not seen or seen[-1] != now:
            seen.append(now)
        if re.search(until, now[0]):
            return seen
        time.sleep(0.1)
    pytest.fail(f"not {until!r} after {JOB_LIMIT_S:.0f} s: {seen}")


def test_cancel_shows_at_once(page):
    # the default grid: caught running (120 s simulated last 25-50 s); the second waits behind it
    ahead = _start(page, "120")
    _until(page, ahead, "job-progress", "simulated 0.0 s", absent=True)
    page.get_by_test_id("tab-scenario").click()
    behind = _start(page, "1")
    expect(behind.get_by_test_id("job-state")).to_have_text("waiting in the queue")
    # a queued job cancelled: cancelled while the job ahead is still running (it did not wait for it)
    behind.get_by_test_id("job-cancel").click()
    seen = _watch(page, behind, ENDED, also=ahead)
    assert seen[-1] == ("cancelled before it started", "running"), seen
    expect(behind.get_by_test_id("job-cancel")).to_be_hidden()
    expect(behind.get_by_test_id("job-show")).to_be_hidden()  # it has no results
    # a running job cancelled: "stopping..." while it writes its results, then cancelled with them
    ahead.get_by_test_id("job-cancel").click()
    states = [s for s, _ in _watch(page, ahead, ENDED)]
    assert states[0] in ("running", "stopping...") and states[-1].startswith("cancelled (results so far kept)")
    assert "stopping..." in states, states
    assert states.index("stopping...") == len(states) - 2, states  # stopping, then ended: nothing else
    expect(ahead.get_by_test_id("job-cancel")).to_be_hidden()
    # the queued one stayed cancelled once the pool got to it
    expect(behind.get_by_test_id("job-state")).to_have_text("cancelled before it started")


def test_runs_tab_rebuilt_from_the_folders_after_a_restart(browser, tmp_path):
    if _IMPORT_ERROR:
        _missing(_IMPORT_ERROR)
    runs = tmp_path / "runs"
    sc = tmp_path / "cli.toml"
    sc.write_text(ROOF_ONLY_TOML)  # 2 m long, 2 cm thick, reduced grid
    assert cli.main(["run", str(sc), "--out", str(runs / "cli-run"), "--duration", "1", "--quiet"]) == 0
    proc, url = _start_server(runs)
    try:
        ctx, pg = _open(browser, url)
        pg.get_by_test_id("tab-scenario").click()  # the editor (the first tab sizes a greenhouse)
        _quick_scenario(pg)  # its default label (as in the test above)
        web = _until(pg, _start(pg, "1"), "job-state", ENDED)
        expect(web.get_by_test_id("job-state")).to_have_text("finished (stopped: duration)")
        web_name = _name(web)
        ctx.close()
    finally:
        _stop_server(proc)
    proc, url = _start_server(runs)
    try:
        ctx, pg = _open(browser, url)
        pg.get_by_test_id("tab-runs").click()
        past = pg.locator('.q-card[data-testid^="past-"]')
        expect(past).to_have_count(2)
        # newest first: the web job, then the CLI's run; each with its label, kind and final state
        assert past.evaluate_all("cs => cs.map(c => c.dataset.testid)") == [f"past-{web_name}", "past-cli-run"]
        assert past.nth(0).bounding_box()["y"] < past.nth(1).bounding_box()["y"]
        expect(past.nth(0).get_by_test_id("past-title")).to_have_text(f"paper 1:5, 2 m, 2 cm, 70x10 reduced, 1 s: "
                                                                      f"{web_name}")
        expect(past.nth(0).get_by_test_id("past-kind")).to_have_text("run")
        expect(past.nth(0).get_by_test_id("job-state")).to_have_text("finished (stopped: duration)")
        # the CLI's folder: a label from its scenario (the quilt's length, thickness, grid), its stop reason
        expect(past.nth(1).get_by_test_id("past-title")).to_have_text("2 m, 2 cm, 70x10 reduced: cli-run")
        expect(past.nth(1).get_by_test_id("job-state")).to_have_text("stopped: duration")
        expect(past.locator('[data-testid="job-cancel"]')).to_have_count(0)
        past.nth(1).get_by_test_id("job-show").click()
        expect(pg.get_by_test_id("tab-results")).to_have_attribute("aria-selected", "true")
        expect(pg.get_by_test_id("result-title")).to_have_text(re.compile(r"^run cli-run: "))
        # a job of this server: its own card, and after a reload still only that one (not a past card too)
        pg.get_by_test_id("tab-scenario").click()
        _quick_scenario(pg)
        new = _until(pg, _start(pg, "1"), "job-state", ENDED)
        new_name = _name(new)
        pg.reload()
        pg.get_by_test_id("tab-runs").click()
        expect(pg.locator(f'.q-card[data-testid="job-{new_name}"]')).to_have_count(1)
        expect(pg.locator(f'.q-card[data-testid="past-{new_name}"]')).to_have_count(0)
        expect(past).to_have_count(2)
        # the live jobs first, then the past folders, down the tab
        tops = [pg.locator(f'.q-card[data-testid="{t}"]').bounding_box()["y"]
                for t in (f"job-{new_name}", f"past-{web_name}", "past-cli-run")]
        assert tops == sorted(tops) and len(set(tops)) == 3, tops
        ctx.close()
    finally:
        _stop_server(proc)


def test_a_double_click_queues_one_job_and_the_button_comes_back(page):
    # issue 40 item 5: a double click on start queued two identical jobs
    _quick_scenario(page)
    _fill(page, "duration", "1")
    cards = page.locator(".q-card[data-jobid]")
    page.get_by_test_id("tab-runs").click()  # a tab's panel is in the page only while it is shown
    expect(page.get_by_text("Every tab's jobs share one process pool")).to_be_visible()
    before = cards.count()
    page.get_by_test_id("tab-scenario").click()
    _until(page, _new_job(page, lambda: page.get_by_test_id("start").dblclick()), "job-state", ENDED)
    # by the time the first job has ended, a second press's event would long have queued its job
    assert cards.count() == before + 1
    page.get_by_test_id("tab-scenario").click()
    expect(page.get_by_test_id("start")).to_be_enabled()
