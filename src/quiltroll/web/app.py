"""The web app's page: editor, runs (start, live progress, cancel), results; and :func:`serve`
(``quiltroll serve``), which adds the routes of :mod:`quiltroll.web.routes`."""

from __future__ import annotations

from pathlib import Path

from nicegui import app, background_tasks, ui

from quiltroll.errors import ScenarioError
from quiltroll.web import editor as editor_mod
from quiltroll.web import jobs, labels, results, routes, runs, safety
from quiltroll.web import start as start_page
from quiltroll.web.cards import JobCard, PastCard, one_job_a_press

STATE: dict = {"queue": None, "runs_dir": None}
"""The server's one job queue and runs folder (shared by every tab: one queue for all)."""


def _page() -> None:
    queue: jobs.JobQueue = STATE["queue"]
    runs_dir: Path = STATE["runs_dir"]
    ui.page_title("quiltroll")
    with ui.header().classes("items-center"):
        ui.label("quiltroll — insulation-quilt rolling machine").classes("text-h6")
    with ui.tabs() as tabs:
        t_size = ui.tab("Size a greenhouse").props("data-testid=tab-size")
        t_edit = ui.tab("Scenario").props("data-testid=tab-scenario")
        t_runs = ui.tab("Runs").props("data-testid=tab-runs")
        t_res = ui.tab("Results").props("data-testid=tab-results")
    cards: dict[str, JobCard] = {}
    last_job = ui.label("").classes("text-sm").props("data-testid=last-job data-job=''")

    def queued(job: jobs.Job) -> None:
        """Say which job this tab queued last (its card is on the Runs tab)."""
        last_job.set_text(f"queued: {job.label} ({jobs.KINDS.get(job.kind, job.kind)} {job.name}; Runs tab)")
        last_job.props(f"data-job={job.id}")

    def show_result(name: str) -> None:
        refresh_list()
        if picker.value == name:
            render_one(name)  # the same run again (e.g. now with its animation): no change event
        else:
            picker.value = name
        tabs.set_value(t_res)

    def edit(d: dict, template: str) -> None:  # the first page's scenario in the full editor
        ed.load_house(d, template)
        tabs.set_value(t_edit)

    with ui.tab_panels(tabs, value=t_size).classes("w-full"):
        with ui.tab_panel(t_size):
            start_page.StartPage(queue, runs_dir, edit, queued).build()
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
                label = ui.input("label (what the job is called)").props("data-testid=job-label").classes("w-96")
                start = ui.button("start", icon="play_arrow").props("data-testid=start")
            ed.build()
            start.set_enabled(ed.valid)
            said = {"label": ""}  # the default the label box last showed: replaced while not edited

            def default_label() -> str:
                try:
                    d = safety.parse_duration(duration.value)
                except ScenarioError:
                    d = None
                opts = {"grid": grid.value} if kind.value == "table2" else (
                    {"rows": [r.strip() for r in (rows.value or "").split(",")]} if kind.value == "convergence" else {})
                return labels.default_label(ed.template, ed.values, kind.value, d, opts, list(ed.conditions))

            def update_label() -> None:
                new = default_label()
                if label.value in ("", said["label"]):
                    label.set_value(new)
                said["label"] = new

            def on_change() -> None:
                start.set_enabled(ed.valid)
                update_label()

            ed.on_change = on_change
            for w in (kind, duration, rows, grid):
                w.on_value_change(lambda _: update_label())
            update_label()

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
                    job = queue.submit(kind.value, ed.toml_text(), csv, d, options,
                                       label=(label.value or "").strip() or default_label())
                except ScenarioError as exc:
                    duration.error = str(exc) if exc.field == "--duration" else None
                    rows.error = str(exc) if exc.field == "--rows" else None
                    ui.notify(str(exc), type="negative", multi_line=True)
                    return
                except Exception as exc:  # noqa: BLE001 -- e.g. a job kind no form offers: one line, no traceback
                    ui.notify(safety.message(exc), type="negative", multi_line=True)
                    return
                duration.error = None
                rows.error = None
                ui.notify(f"{jobs.KINDS[job.kind]} {job.name} queued")
                queued(job)
                tabs.set_value(t_runs)

            one_job_a_press(start, on_start)
        with ui.tab_panel(t_runs):
            ui.label("Every tab's jobs share one process pool: a run, or a study's next case, waits until a "
                     "worker is free.").classes("text-sm")
            # this server's jobs, newest on top: each new card is appended and the column shows them
            # the other way up, so no card (with its live plot) is ever moved
            job_box = ui.column().classes("w-full").style("flex-direction: column-reverse")
            past_box = ui.column().classes("w-full")  # then the run folders of earlier servers and the CLI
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
        infos = runs.listing(runs_dir)  # newest first
        opts = {r.name: runs.picker_text(r) for r in infos}
        picker.set_options(opts, value=picker.value if picker.value in opts else None)
        pick2.set_options({r.name: runs.overlay_text(r) for r in infos if r.kind == "run"},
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
            job = queue.animate(name)
        except ScenarioError as exc:
            ui.notify(str(exc), type="negative")
            return
        ui.notify(f"animation of {name} queued")
        queued(job)
        tabs.set_value(t_runs)

    def render_overlay() -> None:
        result_box.clear()
        with result_box:
            try:
                results.overlay(runs_dir, list(pick2.value or []))
            except Exception as exc:  # noqa: BLE001
                ui.label(f"cannot overlay: {safety.message(exc)}").classes("text-negative")

    def tick() -> None:
        for job in list(queue.jobs.values()):  # in the order queued (job_box shows the last on top)
            card = cards.get(job.id)
            if card is None:
                with job_box:
                    cards[job.id] = card = JobCard(job, show_result, queue.cancel)
            else:
                card.update()
            if card.was_active and not job.active:
                card.was_active = False
                refresh_list()

    def past_runs() -> None:
        """A card for each run folder that is not a job of this server (they have theirs), newest first."""
        mine = {j.name for j in queue.jobs.values() if j.kind != "animation"}
        with past_box:
            for info in runs.listing(runs_dir):
                if info.name not in mine:
                    PastCard(info, show_result)

    refresh_list()
    tick()
    past_runs()
    ui.timer(0.5, tick)


def _poll_once(q) -> None:
    """Apply the pool's messages to the jobs of ``q`` (a :class:`jobs.JobQueue`); if reading them
    fails (the pool's manager is gone), every active job's card says so, failed, and the server
    log gets one line, rather than the cards freezing where they were."""
    try:
        q.poll()
    except Exception as exc:  # noqa: BLE001 -- any error but an empty queue (JobQueue.poll)
        lost = [j for j in q.jobs.values() if j.active]
        for job in lost:
            job.status, job.message = "failed", (f"its progress can no longer be read ({type(exc).__name__}: "
                                                 f"{exc}); restart quiltroll serve")
        if lost:
            print(f"quiltroll serve: the job pool's progress cannot be read ({type(exc).__name__}: {exc}); "
                  f"{len(lost)} job(s) marked failed", flush=True)


async def _poll_forever() -> None:
    import asyncio

    while True:
        q = STATE["queue"]
        if q is not None:
            _poll_once(q)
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
    routes.RUNS_DIR["path"] = STATE["runs_dir"]
    app.add_api_route("/download/{name}.zip", routes.download, methods=["GET"])
    app.add_api_route("/media/{name}/{file}", routes.media, methods=["GET"])
    app.add_middleware(routes.UploadLimit)
    ui.page("/")(_page)
    print(f"quiltroll web app on http://{host}:{port} (runs in {STATE['runs_dir']}, {workers} worker(s)); "
          f"Ctrl-C stops it", flush=True)
    # reconnect_timeout: NiceGUI's default 3 s (a 2 s ping) dropped the page of a browser on a
    # loaded machine, which then reloaded and lost its job cards and edits (measured in the
    # browser tests beside a quiltroll run)
    ui.run(host=host, port=port, reload=False, show=False, title="quiltroll", favicon="🌀",
           uvicorn_logging_level="warning", reconnect_timeout=30.0)
