"""The browser tests' harness: a ``quiltroll serve`` on a temporary runs folder, headless Chromium
through Playwright, and waits that end on what a page shows (robust on a loaded machine, issue
24). Test modules import the fixtures (``browser``, ``server``, ``runs_dir``, ``page``) and the
helpers from here; each module gets its own server.

Without NiceGUI, Playwright or a Chromium binary the tests skip and say which is missing; with
``QUILTROLL_REQUIRE_BROWSER=1`` (CI, ``.ci/run``) they fail instead. ``QUILTROLL_SCREENSHOTS=DIR``
saves a screenshot of each page into DIR (docs/img/web/).
"""

from __future__ import annotations

import os
import re
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

REQUIRE = os.environ.get("QUILTROLL_REQUIRE_BROWSER") == "1"


def _missing(reason: str):
    if REQUIRE:
        pytest.fail(f"{reason} (QUILTROLL_REQUIRE_BROWSER=1)")
    pytest.skip(reason)


def _chromium() -> str | None:
    for c in (os.environ.get("QUILTROLL_CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium"),
              shutil.which("chromium-browser"), shutil.which("google-chrome")):
        if c and os.path.exists(c):
            return c
    return None


try:
    import nicegui  # noqa: F401
    from playwright.sync_api import expect, sync_playwright  # noqa: F401 -- conftest launches with it
except ImportError as exc:  # pragma: no cover - the test extra installs both
    _IMPORT_ERROR = f"browser tests need nicegui and playwright (pip install -e '.[test]'): {exc}"
else:
    _IMPORT_ERROR = None
    # a page's checks wait as long as its actions (30 s, _open), not Playwright's 5 s: a loaded
    # machine took longer to draw a plot
    expect.set_options(timeout=30_000)

ROOF_ONLY = {"greenhouse.apron_m": "0", "quilt.length_m": "2.0", "quilt.thickness_m": "2"}
"""The form's changes for the quick scenario: Table 2 case 4's roof-only quilt, 2 cm thick (the
form shows the thickness in cm)."""

ROOF_ONLY_TOML = """[greenhouse]
apron_m = 0.0
[quilt]
length_m = 2.0
thickness_m = 0.02
grid = "reduced"
"""
DURATION_S = "3"

JOB_LIMIT_S = 900.0
"""How long a test waits for a job to start, report or end [s]. Its jobs take 2-30 s of wall time
on a free 2-core machine; with a `quiltroll run` beside the tests they took several times that,
past the fixed 60-120 s waits these tests had (issue 24). A wait ends as soon as the job's card
says so, so the limit costs nothing on a fast machine."""

ENDED = r"^(finished|cancelled|failed)"
"""A job's state line once it has ended, whichever way (the test then checks which)."""

RELOADED = ("the page reloaded while the test waited for its job, losing what it showed (the editor's "
            "values): NiceGUI reloads a page whose connection missed the server's ping, which a loaded "
            "machine does at NiceGUI's default reconnect_timeout of 3 s (ping timeout 2 s)")

SERVER_LIMIT_S = 300.0
"""How long a test waits for ``quiltroll serve`` to answer [s] (a few seconds on a free machine)."""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start_server(runs: Path) -> tuple[subprocess.Popen, str]:
    port = _free_port()
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    env.pop("PYTEST_CURRENT_TEST", None)  # NiceGUI takes a server under pytest for its own test harness
    proc = subprocess.Popen([sys.executable, "-m", "quiltroll", "serve", "--port", str(port), "--runs", str(runs)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, text=True)
    url = f"http://127.0.0.1:{port}/"
    deadline = time.time() + SERVER_LIMIT_S
    while time.time() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"quiltroll serve exited: {proc.stdout.read()}")
        try:
            urllib.request.urlopen(url, timeout=2).read()
            return proc, url
        except (urllib.error.URLError, ConnectionError, TimeoutError):
            time.sleep(0.3)
    proc.terminate()
    raise RuntimeError(f"quiltroll serve did not answer within {SERVER_LIMIT_S:.0f} s")


def _stop_server(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()


CONSOLE_ERRORS: dict[int, list[str]] = {}
"""Each open page's ``console.error`` messages (by ``id(page)``): the ``page`` fixture fails its test
on any (issue 29)."""


def _open(browser, url: str, on_page=None):
    """A new browser context and its page at ``url`` (1400 x 1000, 30 s timeouts); the page's
    console errors and uncaught exceptions are kept in :data:`CONSOLE_ERRORS`. ``on_page(page)``
    runs before the page loads (to listen to its websocket from the start)."""
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    pg = ctx.new_page()
    if on_page is not None:
        on_page(pg)
    errors = CONSOLE_ERRORS.setdefault(id(pg), [])
    pg.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    pg.on("pageerror", lambda exc: errors.append(f"uncaught: {exc}"))
    pg.set_default_timeout(30_000)
    pg.goto(url)
    # the page's inputs reach the server only once NiceGUI's socket has shaken hands: a value
    # typed before that was lost under load (the editor then opened on the template's width)
    pg.wait_for_function("window.did_handshake === true")
    pg.evaluate("window.quiltrollTestPage = true")  # gone if the page reloads (_until)
    return ctx, pg


def console_errors(pg) -> list[str]:
    """The console errors ``pg`` logged so far."""
    return list(CONSOLE_ERRORS.get(id(pg), []))


def _shot(pg, name: str) -> None:
    folder = os.environ.get("QUILTROLL_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        pg.wait_for_timeout(800)  # plots finish drawing
        pg.screenshot(path=str(Path(folder) / f"{name}.png"), full_page=True)


def _field(pg, name: str):
    return pg.locator(f'[data-testid="{name}"]')


def _message(pg, name: str):
    """The line under a field: its allowed range, or the error in its place."""
    return pg.locator(f'label.q-field:has([data-testid="{name}"]) .q-field__messages')


def _fill(pg, name: str, text: str) -> None:
    _field(pg, name).fill(text)
    expect(_field(pg, name)).to_have_value(text)


def _choose(pg, name: str, option: str) -> None:
    _field(pg, name).click()
    pg.get_by_role("option", name=option, exact=True).click()
    expect(_field(pg, name)).to_have_value(option)


def _quick_scenario(pg) -> None:
    for name, text in ROOF_ONLY.items():
        _fill(pg, name, text)
    _choose(pg, "quilt.grid", "reduced")
    expect(pg.get_by_test_id("scenario-error")).to_have_text("")


def _start(pg, duration: str):
    _fill(pg, "duration", duration)
    return _new_job(pg, lambda: pg.get_by_test_id("start").click())


def _new_job(pg, press):
    """Press what starts a job (``press()``) and return the job's card, by the name the page says it
    queued (``last-job``): the jobs of earlier tests on the same server stay listed, so "the last
    card" may be one of theirs until the new card is drawn."""
    said = pg.get_by_test_id("last-job")
    before = said.get_attribute("data-job")
    press()
    expect(said).not_to_have_attribute("data-job", before or "")
    job_id = said.get_attribute("data-job")  # the job's own id: an animation's card has its run's name
    return pg.locator(f'.q-card[data-jobid="{job_id}"]')


def _until(pg, job, part: str, pattern: str, absent: bool = False):
    """Wait until the text of ``part`` (``job-state``, ``job-progress``) of the card ``job`` matches
    ``pattern`` (with ``absent``: no longer matches), polling the job's own state as its card shows
    it, for at most :data:`JOB_LIMIT_S`; ``job`` back. A page reloaded meanwhile fails at once
    (:data:`RELOADED`)."""
    from playwright.sync_api import Error

    deadline = time.monotonic() + JOB_LIMIT_S
    text = None
    while time.monotonic() < deadline:
        try:
            if not pg.evaluate("window.quiltrollTestPage === true"):
                pytest.fail(RELOADED)
            text = job.get_by_test_id(part).inner_text(timeout=5_000)
            if bool(re.search(pattern, text)) != absent:
                return job
        except Error:  # the page navigating, or too slow to answer: look again
            pass
        time.sleep(0.5)
    pytest.fail(f"{part} {'still' if absent else 'not yet'} {pattern!r} after {JOB_LIMIT_S:.0f} s: {text!r}")


