"""The first page in Chromium: a greenhouse in five numbers to a sizing answer, at once on the
semi-analytic roll and then by simulation, side by side; errors on their inputs; the full editor
one click away. The harness is :mod:`webtools`."""

from __future__ import annotations

import json
import re

from quiltroll import cli, presets
from webtools import JOB_LIMIT_S, _shot, expect


def _wait_state(pg, testid: str, pattern: str) -> None:
    expect(pg.get_by_test_id(testid)).to_have_text(re.compile(pattern), timeout=JOB_LIMIT_S * 1e3)


def test_the_first_page_says_what_the_tool_does_and_sizes_a_60m_house(home, tmp_path, capsys):
    intro = home.get_by_test_id("intro")
    for word in ("motor and gearbox", "run", "convergence study", "Table 2", "sizing"):
        expect(intro).to_contain_text(word)
    expect(home.get_by_test_id("house-template")).to_have_value("liaoshen_60x8")
    expect(home.get_by_test_id("house-length_m")).to_have_value("60")
    expect(home.get_by_test_id("house-thickness_m")).to_have_value("3")  # cm
    _shot(home, "first_page")
    # the simulation takes hours at full scale: not asked for unless ticked (issue 40 item 5)
    expect(home.get_by_test_id("house-confirm")).to_contain_text("hours on 2 cores")
    assert home.get_by_test_id("house-confirm").get_attribute("aria-checked") == "false"
    home.get_by_test_id("house-confirm").click()
    expect(home.get_by_test_id("house-confirm")).to_have_attribute("aria-checked", "true")
    home.get_by_test_id("house-size").click()
    # at once: the semi-analytic roll's answer, the very paragraph `quiltroll size --quick` writes
    _wait_state(home, "quick-state", r"semi-analytic: finished")
    out = tmp_path / "quick"
    assert cli.main(["size", presets.templates()["liaoshen_60x8"], "--quick", "--out", str(out)]) == 0
    capsys.readouterr()
    info = json.loads((out / "sizing.json").read_text())
    answer = info["answer"].replace("`", "")  # as markdown shows it: `quiltroll size` set as code
    expect(home.get_by_test_id("quick-answer")).to_have_text(answer)
    rows = home.get_by_test_id("quick-table").locator("tbody tr")
    expect(rows).to_have_count(len(info["rows"]))
    best = min(info["rows"], key=lambda r: r["cost"] if r["feasible"] else float("inf"))
    expect(home.get_by_test_id("quick-table")).to_contain_text(best["motor_governing"])  # the governing case
    # issue 40 item 6: a reloaded page shows the house and its answer again (it cleared them)
    sim_job = home.get_by_test_id("last-job").get_attribute("data-job")  # the page's own record goes with it
    home.get_by_test_id("house-length_m").fill("61")  # typed, not sized: the reload shows the house sized
    home.reload()
    home.wait_for_function("window.did_handshake === true")
    home.evaluate("window.quiltrollTestPage = true")
    expect(home.get_by_test_id("quick-answer")).to_have_text(answer)
    expect(home.get_by_test_id("house-length_m")).to_have_value("60")
    # issue 40 item 6: at 800 px the table of designs is whole (it was cut after "tube" in half the page)
    home.set_viewport_size({"width": 800, "height": 1000})
    js = ("() => { const m = document.querySelector('[data-testid=quick-table] .q-table__middle'); "
          "return m.scrollWidth <= m.clientWidth; }")
    home.wait_for_function(js)
    home.set_viewport_size({"width": 1400, "height": 1000})
    # the simulation waits its turn or runs, reporting its cases; cancelled, it shows what it has
    _wait_state(home, "sim-state", r"simulated: (waiting in the queue|running)")
    _shot(home, "first_page_answer")
    home.get_by_test_id("tab-runs").click()
    card = home.locator(f'.q-card[data-jobid="{sim_job}"]')
    card.get_by_test_id("job-cancel").click()
    home.get_by_test_id("tab-size").click()
    _wait_state(home, "sim-state", r"simulated: cancelled")
    expect(home.get_by_test_id("quick-answer")).to_have_text(answer)  # still there, beside it
    # issue 40 item 1: the cancelled sizing says so first, and gives no design as the answer
    expect(home.get_by_test_id("sim-answer")).to_contain_text("Not an answer: this sizing was stopped before it finished")
    expect(home.get_by_test_id("sim-answer")).not_to_contain_text("For this greenhouse")


def test_an_input_out_of_range_is_shown_on_that_input(home):
    before = home.get_by_test_id("quick-state").inner_text()  # the server's last sizing, if any (reloads keep it)
    home.get_by_test_id("house-thickness_m").fill("0.1")
    home.get_by_test_id("house-size").click()
    msg = "quilt thickness: must be at least 0.5 and at most 50 cm; got 0.1 cm"
    expect(home.get_by_test_id("house-error")).to_have_text(f"cannot size: {msg}")
    expect(home.locator('label.q-field:has([data-testid="house-thickness_m"]) .q-field__messages')).to_have_text(msg)
    home.get_by_test_id("house-thickness_m").fill("3")
    home.get_by_test_id("house-length_m").fill("sixty")
    home.get_by_test_id("house-size").click()
    expect(home.locator('label.q-field:has([data-testid="house-length_m"]) .q-field__messages')).to_contain_text(
        "greenhouse length (along the ridge): must be a number")
    expect(home.locator('label.q-field:has([data-testid="house-thickness_m"]) .q-field__messages')).not_to_contain_text(
        "must")
    expect(home.get_by_test_id("quick-state")).to_have_text(before)  # nothing was queued


def test_the_full_editor_opens_on_the_house(home):
    home.get_by_test_id("house-length_m").fill("90")
    home.get_by_test_id("house-edit").click()
    expect(home.get_by_test_id("quilt.width_m")).to_have_value(re.compile(r"^90(\.0)?$"))
    expect(home.get_by_test_id("greenhouse.length_m")).to_have_value(re.compile(r"^90(\.0)?$"))
    # issue 40 item 6: the editor names the house's template, not the paper's default, and a 2 kg/m^2
    # quilt 3 cm thick as 66.6667 kg/m^3, not 66.66666666666667
    expect(home.get_by_test_id("template")).to_have_value("liaoshen_60x8")
    home.get_by_test_id("tab-size").click()
    home.get_by_test_id("house-areal_density_kg_m2").fill("2")
    home.get_by_test_id("house-edit").click()
    expect(home.get_by_test_id("quilt.density_kg_m3")).to_have_value("66.6667")
    expect(home.get_by_test_id("greenhouse.length_m")).to_have_value(re.compile(r"^90(\.0)?$"))  # kept
