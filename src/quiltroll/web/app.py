"""The web app's page and routes: editor, runs (start, live progress, cancel), results; the
zip download; :func:`serve` (``quiltroll serve``)."""

from __future__ import annotations

from pathlib import Path

from nicegui import app, background_tasks, ui
from starlette.requests import Request
from starlette.responses import FileResponse, PlainTextResponse, Response

from quiltroll.errors import ScenarioError
from quiltroll.web import editor as editor_mod
from quiltroll.web import figures, jobs, results, runs, safety

STATE: dict = {"queue": None, "runs_dir": None}
"""The server's one job queue and runs folder (shared by every tab: one queue for all)."""

STATUS_WORDS = {"queued": "waiting in the queue", "running": "running", "done": "finished",
                "cancelled": "cancelled (results so far kept)", "failed": "failed"}


def _eta(job: jobs.Job) -> str:
    eta = job.eta_s
    return "-" if eta is None else f"{eta:.0f} s"


class JobCard:
    """One job's card: state, simulated time, torque so far, ETA, live plot, cancel."""

    def __init__(self, job: jobs.Job, on_show):
        self.job = job
        self.n_points = -1
        with ui.card().classes("w-full").props(f"data-testid=job-{job.name}") as self.card:
            with ui.row().classes("items-center gap-4 w-full"):
                ui.label(f"{job.label}: {job.name}").classes("text-bold")
                self.state = ui.label("").props("data-testid=job-state")
                ui.space()
                self.cancel = ui.button("cancel", icon="stop", color="negative",
                                        on_click=lambda: STATE["queue"].cancel(job.id)).props("data-testid=job-cancel")
                self.show = ui.button("show results", on_click=lambda: on_show(job.name)).props(
                    "data-testid=job-show")
            self.bar = ui.linear_progress(value=0.0, show_value=False).props("instant-feedback")
            self.text = ui.label("").props("data-testid=job-progress")
            self.plot = ui.plotly(figures.live([], [])).classes("w-full") if job.kind == "run" else None
        self.update()

    def update(self) -> None:
        j = self.job
        self.state.set_text(STATUS_WORDS.get(j.status, j.status) + (f" ({j.message})" if j.message else ""))
        self.cancel.set_visibility(j.active)
        self.show.set_visibility(not j.active and j.status != "failed")
        if j.kind == "run":
            total = f"{j.total_s:.1f}" if j.total_s else "?"
            tq = f"{j.torque_points[-1]:.2f} N m" if j.torque_points else "-"
            self.text.set_text(f"simulated {j.t_s:.1f} s of {total} s; torque now {tq}; wall {j.elapsed_s:.0f} s; "
                               f"ETA {_eta(j)}")
            self.bar.set_value(min(j.t_s / j.total_s, 1.0) if j.total_s else 0.0)
            if self.plot is not None and len(j.t_points) != self.n_points:
                self.n_points = len(j.t_points)
                self.plot.update_figure(figures.live(j.t_points, j.torque_points))
        else:
            what = ("" if j.kind == "animation" else
                    " (a study's cases run one after the other; no per-case progress is reported)")
            self.text.set_text(f"wall {j.elapsed_s:.0f} s{what}")
            if j.status == "running":
                self.bar.props("indeterminate")
            else:
                self.bar.props(remove="indeterminate")


def _page() -> None:
    queue: jobs.JobQueue = STATE["queue"]
    runs_dir: Path = STATE["runs_dir"]
    ui.page_title("quiltroll")
    with ui.header().classes("items-center"):
        ui.label("quiltroll — insulation-quilt rolling machine").classes("text-h6")
    with ui.tabs() as tabs:
        t_edit = ui.tab("Scenario").props("data-testid=tab-scenario")
        t_runs = ui.tab("Runs").props("data-testid=tab-runs")
        t_res = ui.tab("Results").props("data-testid=tab-results")
    cards: dict[str, JobCard] = {}

    def show_result(name: str) -> None:
        refresh_list()
        if picker.value == name:
            render_one(name)  # the same run again (e.g. now with its animation): no change event
        else:
            picker.value = name
        tabs.set_value(t_res)

    with ui.tab_panels(tabs, value=t_edit).classes("w-full"):
        with ui.tab_panel(t_edit):
            ed = editor_mod.Editor()
            ui.context.client.on_delete(ed.close)  # the tab's uploaded roof CSV goes with the tab
            with ui.row().classes("items-end gap-4"):
                kind = ui.select({k: v for k, v in jobs.KINDS.items()}, value="run", label="job").props(
                    "data-testid=job-kind").classes("w-48")
                duration = ui.input("duration [s] (blank: until wound)", value="").props(
                    "data-testid=duration").classes("w-64")
                rows = ui.input("convergence rows", value="35,70,140").props("data-testid=conv-rows")
                rows.bind_visibility_from(kind, "value", value="convergence")
                grid = ui.select(["reduced", "full"], value="reduced", label="Table 2 grid")
                grid.bind_visibility_from(kind, "value", value="table2")
                start = ui.button("start", icon="play_arrow").props("data-testid=start")
            ed.build()
            start.set_enabled(ed.valid)
            ed.on_change = lambda: start.set_enabled(ed.valid)

            def on_start() -> None:
                ed.validate()
                if not ed.valid:  # the button is disabled then; a stale click still cannot start
                    ui.notify(f"cannot run: {ed.first_error}", type="negative", multi_line=True)
                    return
                try:
                    ed.scenario()
                    d = safety.parse_duration(duration.value)
                    options = {"rows": list(safety.parse_rows(rows.value))} if kind.value == "convergence" else (
                        {"grid": grid.value} if kind.value == "table2" else {})
                    csv = ed.csv_path if ed.values["greenhouse"]["profile"] == "points" else None
                    job = queue.submit(kind.value, ed.toml_text(), csv, d, options)
                except ScenarioError as exc:
                    duration.error = str(exc) if exc.field == "--duration" else None
                    ui.notify(str(exc), type="negative", multi_line=True)
                    return
                except Exception as exc:  # noqa: BLE001 -- e.g. a job kind no form offers: one line, no traceback
                    ui.notify(safety.message(exc), type="negative", multi_line=True)
                    return
                duration.error = None
                ui.notify(f"{jobs.KINDS[job.kind]} {job.name} queued")
                tabs.set_value(t_runs)

            start.on_click(on_start)
        with ui.tab_panel(t_runs):
            ui.label("Every tab's jobs share one queue: a job waits until a worker is free.").classes("text-sm")
            job_box = ui.column().classes("w-full")
        with ui.tab_panel(t_res):
            with ui.row().classes("items-end gap-4"):
                picker = ui.select({}, label="run folder", on_change=lambda e: render_one(e.value)).props(
                    "data-testid=run-picker").classes("w-[36rem]")
                ui.button("refresh", icon="refresh", on_click=lambda: refresh_list()).props("data-testid=refresh")
            with ui.row().classes("items-end gap-4"):
                pick2 = ui.select({}, label="overlay runs", multiple=True).props(
                    "data-testid=overlay-picker use-chips").classes("w-[36rem]")
                ui.button("overlay", on_click=lambda: render_overlay()).props("data-testid=overlay")
            result_box = ui.column().classes("w-full")

    def refresh_list() -> None:
        infos = runs.listing(runs_dir)
        opts = {r.name: f"{r.name} ({r.kind}{', ' + r.status if r.status else ''})" for r in infos}
        picker.set_options(opts, value=picker.value if picker.value in opts else None)
        pick2.set_options({r.name: r.name for r in infos if r.kind == "run"},
                          value=[v for v in (pick2.value or []) if v in opts])

    def render_one(name: str | None) -> None:
        result_box.clear()
        if not name:
            return
        with result_box:
            try:
                results.show(runs_dir, name, on_animate=animate)
            except Exception as exc:  # noqa: BLE001 -- a broken folder: say what, never a traceback
                ui.label(f"cannot show {name}: {safety.message(exc)}").classes("text-negative")

    def animate(name: str) -> None:
        try:
            queue.animate(name)
        except ScenarioError as exc:
            ui.notify(str(exc), type="negative")
            return
        ui.notify(f"animation of {name} queued")
        tabs.set_value(t_runs)

    def render_overlay() -> None:
        result_box.clear()
        with result_box:
            try:
                results.overlay(runs_dir, list(pick2.value or []))
            except Exception as exc:  # noqa: BLE001
                ui.label(f"cannot overlay: {safety.message(exc)}").classes("text-negative")

    def tick() -> None:
        for job in list(queue.jobs.values()):
            card = cards.get(job.id)
            if card is None:
                with job_box:
                    cards[job.id] = JobCard(job, show_result)
            else:
                was_active = card.cancel.visible
                card.update()
                if was_active and not job.active:
                    refresh_list()

    refresh_list()
    ui.timer(0.5, tick)


async def _download(request: Request) -> Response:
    """``/download/NAME.zip``: the run folder NAME (a name under --runs, nothing else) as a zip."""
    name = request.path_params.get("name", "")
    try:
        folder = safety.run_folder(STATE["runs_dir"], name)
        if not folder.is_dir():
            return PlainTextResponse(f"run: no run folder named {name!r}\n", status_code=404)
        data = runs.zip_bytes(folder)
    except ScenarioError as exc:
        return PlainTextResponse(f"{exc}\n", status_code=400)
    except Exception as exc:  # noqa: BLE001 -- one line, never a traceback
        return PlainTextResponse(f"{safety.message(exc)}\n", status_code=500)
    return Response(data, media_type="application/zip",
                    headers={"Content-Disposition": f'attachment; filename="{folder.name}.zip"'})


class UploadLimit:
    """ASGI middleware: an upload request longer than the largest accepted file (or of no stated
    length) is answered 413 / 411 in one line before its body is read (NiceGUI's uploader limits
    only what the browser sends)."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] == "http":
            headers = dict(scope.get("headers") or [])
            length = headers.get(b"content-length")
            why = safety.upload_request_refusal(scope.get("method", ""), scope.get("path", ""),
                                                None if length is None else length.decode("latin-1"))
            if why is not None:
                code = 411 if "Content-Length" in why else 413
                await PlainTextResponse(f"{why}\n", status_code=code)(scope, receive, send)
                return
        await self.app(scope, receive, send)


async def _media(request: Request) -> Response:
    """``/media/NAME/FILE``: a picture the web app made in run folder NAME (only those names)."""
    name, file = request.path_params.get("name", ""), request.path_params.get("file", "")
    try:
        folder = safety.run_folder(STATE["runs_dir"], name)
    except ScenarioError as exc:
        return PlainTextResponse(f"{exc}\n", status_code=400)
    if file != jobs.ANIMATION or not (folder / file).is_file():
        return PlainTextResponse(f"media: no {file!r} in run {name!r}\n", status_code=404)
    return FileResponse(folder / file, media_type="image/gif")


async def _poll_forever() -> None:
    import asyncio

    while True:
        q = STATE["queue"]
        if q is not None:
            q.poll()
        await asyncio.sleep(0.2)


def serve(host: str, port: int, runs_dir: str | Path, workers: int = 1) -> None:
    """Start the web app on ``host:port`` with run folders under ``runs_dir`` (blocks)."""
    STATE["runs_dir"] = Path(runs_dir).resolve()
    STATE["runs_dir"].mkdir(parents=True, exist_ok=True)

    def startup() -> None:
        STATE["queue"] = jobs.JobQueue(STATE["runs_dir"], workers)
        background_tasks.create(_poll_forever(), name="quiltroll job poll")

    def shutdown() -> None:
        if STATE["queue"] is not None:
            STATE["queue"].shutdown()

    app.on_startup(startup)
    app.on_shutdown(shutdown)
    app.add_api_route("/download/{name}.zip", _download, methods=["GET"])
    app.add_api_route("/media/{name}/{file}", _media, methods=["GET"])
    app.add_middleware(UploadLimit)
    ui.page("/")(_page)
    print(f"quiltroll web app on http://{host}:{port} (runs in {STATE['runs_dir']}, {workers} worker(s)); "
          f"Ctrl-C stops it", flush=True)
    ui.run(host=host, port=port, reload=False, show=False, title="quiltroll", favicon="🌀",
           uvicorn_logging_level="warning")
