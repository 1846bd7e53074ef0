"""The Results page reads a run folder's files by the rule ``/media`` serves them by (issue 40 item
2): a file is read only if its resolved path stays inside the run folder. Links to a secret
outside are planted for every picture kind the page shows (a run's side view and snapshots, a
sizing's torque figures, a study's Fig. 9 overlay and convergence plot) and for a run's
summary; none of the secret's bytes may reach the page.
"""

from __future__ import annotations

import base64
import json
import re
import shutil

from quiltroll import cli
from webtools import ROOF_ONLY_TOML, _IMPORT_ERROR, _missing, _open, _start_server, _stop_server, expect

SECRET = b"\x89PNG\r\n\x1a\n" + b"SECRET-BYTES-OUTSIDE-THE-RUN-FOLDER " * 40


def _show(pg, name: str):
    pg.get_by_test_id("tab-results").click()
    pg.get_by_test_id("refresh").click()
    pg.get_by_test_id("run-picker").click()
    pg.get_by_role("option", name=re.compile(re.escape(name) + "$")).click()
    pg.keyboard.press("Escape")
    expect(pg.get_by_test_id("result-label")).to_be_visible()


def _link(path, target) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.unlink(missing_ok=True)
    path.symlink_to(target)


def test_no_file_that_links_out_of_a_run_folder_reaches_the_results_page(browser, tmp_path):
    if _IMPORT_ERROR:
        _missing(_IMPORT_ERROR)
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "secret.png").write_bytes(SECRET)
    (outside / "secret.json").write_text(json.dumps({"stop_reason": "SECRET-JSON-OUTSIDE", "warnings": []}))
    runs = tmp_path / "runs"
    sc = tmp_path / "r.toml"
    sc.write_text(ROOF_ONLY_TOML)
    assert cli.main(["run", str(sc), "--out", str(runs / "run-links"), "--duration", "1", "--quiet",
                     "--no-grid-error"]) == 0
    run = runs / "run-links"
    _link(run / "sideview.png", outside / "secret.png")
    _link(run / "snapshots" / "t_001.png", outside / "secret.png")
    shutil.copytree(run, runs / "run-summary", symlinks=True)
    _link(runs / "run-summary" / "summary.json", outside / "secret.json")
    (tmp_path / "s.toml").write_text("[quilt]\nlength_m = 1.0\nrows = 20\ngrid = \"reduced\"\n[greenhouse]\n"
                                     "apron_m = 0.0\n")
    assert cli.main(["size", str(tmp_path / "s.toml"), "--quick", "--conditions", "dry", "--out",
                     str(runs / "size-links")]) == 0
    _link(runs / "size-links" / "torque_dry.png", outside / "secret.png")
    study = runs / "study-links"
    study.mkdir()
    (study / "convergence.csv").write_text("rows,peak_1s_Nm\n35,17.0\n70,16.5\n")
    _link(study / "fig9_overlay.png", outside / "secret.png")
    _link(study / "convergence.png", outside / "secret.png")
    proc, url = _start_server(runs)
    secret64 = base64.b64encode(SECRET).decode()
    frames: list[str] = []  # everything the server sent the page over its websocket

    def listen(pg):
        pg.on("websocket", lambda ws: ws.on("framereceived", lambda f: frames.append(
            f if isinstance(f, str) else f.decode("latin-1"))))

    def leaked() -> bool:
        sent = "".join(frames) + pg.content()
        return secret64[:200] in sent or "SECRET-BYTES" in sent or "SECRET-JSON" in sent

    try:
        ctx, pg = _open(browser, url, on_page=listen)
        # each view's element drawn in the same update as its pictures (NiceGUI sends one server
        # call's elements together)
        for name, before, refused in (
                ("run-links", pg.get_by_text("side view and snapshots"), ("sideview.png", "t_001.png")),
                ("size-links", pg.get_by_test_id("sizing-conditions"), ("torque_dry.png",)),
                ("study-links", pg.get_by_test_id("study-table"), ("fig9_overlay.png", "convergence.png"))):
            _show(pg, name)
            expect(before).to_be_attached()
            assert frames and not leaked(), name  # none of its bytes reached the page
            if name == "run-links":  # issue 40 item 6: the summary's values wrap, none clipped at 1400 px
                width = pg.evaluate("() => { const m = document.querySelector("
                                    "'[data-testid=run-summary] .q-table__middle'); return [m.scrollWidth, m.clientWidth]; }")
                assert width[0] <= width[1], width
            for pic in refused:  # and each link named as not shown
                expect(pg.get_by_text(f"{pic}: not shown (not a file inside the run folder)")).to_be_visible()
        _show(pg, "run-summary")
        expect(pg.get_by_test_id("result-refused")).to_contain_text("summary.json is not a file inside the run folder")
        assert not leaked()
        ctx.close()
    finally:
        _stop_server(proc)
